#include "tilth/solver/pair_list.hpp"

#include <stdexcept>

#include "list_capacity.hpp"

namespace tilth::solver {

int PairList::add_field(const std::string& name, int width, bool odd) {
  if (width <= 0) throw std::invalid_argument("pair field '" + name + "': width must be > 0");
  for (const auto& f : fields_)
    if (f.name == name) {
      if (f.width != width) throw std::invalid_argument("pair field '" + name + "' re-registered with another width");
      return f.offset;
    }
  const std::size_t n = size();
  std::vector<double> grown(n * static_cast<std::size_t>(stride_ + width), 0.0);
  for (std::size_t p = 0; p < n; ++p)
    for (int k = 0; k < stride_; ++k) grown[p * (stride_ + width) + k] = extra[p * stride_ + k];
  extra.swap(grown);
  fields_.push_back({name, stride_, width, odd});
  stride_ += width;
  return fields_.back().offset;
}

const PairField* PairList::field(const std::string& name) const {
  for (const auto& f : fields_)
    if (f.name == name) return &f;
  return nullptr;
}

void PairList::resize(std::size_t n) {
  if (n > a.capacity()) {  // see list_capacity.hpp
    const std::size_t cap = detail::with_headroom(n);
    detail::reserve_all(cap, a, b, fs, fn, flags);
    extra.reserve(cap * static_cast<std::size_t>(stride_));
  }
  a.resize(n);
  b.resize(n);
  fs.resize(n, Vec3::Zero());
  fn.resize(n, 0.0);
  flags.resize(n, 0);
  extra.resize(n * static_cast<std::size_t>(stride_), 0.0);
}

}  // namespace tilth::solver
