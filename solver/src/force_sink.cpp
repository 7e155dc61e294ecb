#include "tilth/solver/force_sink.hpp"

namespace tilth::solver {
void ForceSink::resize(int threads, std::size_t balls) {
  f_.resize(static_cast<std::size_t>(threads));
  t_.resize(static_cast<std::size_t>(threads));
  for (auto& v : f_) v.assign(balls, Vec3::Zero());
  for (auto& v : t_) v.assign(balls, Vec3::Zero());
}
}  // namespace tilth::solver
