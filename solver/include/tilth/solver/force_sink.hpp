#pragma once
// Per-thread force/torque accumulators. Every force loop runs with a static OpenMP schedule and
// adds into the buffer of its own thread; the buffers are then summed per ball in thread order.
// So a run is bit-identical for the same thread count, and differs only by round-off otherwise.
// No atomics, no locks, no heap in kernels.
#include <vector>

#include "tilth/solver/types.hpp"

namespace tilth::solver {

class ForceSink {
 public:
  void resize(int threads, std::size_t balls);
  int threads() const { return static_cast<int>(f_.size()); }
  void add_force(int tid, std::size_t i, const Vec3& f) { f_[tid][i] += f; }
  void add_torque(int tid, std::size_t i, const Vec3& t) { t_[tid][i] += t; }
  void add(int tid, std::size_t i, const Vec3& f, const Vec3& t) {
    f_[tid][i] += f;
    t_[tid][i] += t;
  }
  // Raw buffers of one thread (hoist out of hot loops).
  Vec3* forces(int tid) { return f_[static_cast<std::size_t>(tid)].data(); }
  Vec3* torques(int tid) { return t_[static_cast<std::size_t>(tid)].data(); }
  // Sum over threads (in order) for ball i, then zero the buffers for the next evaluation.
  void take(std::size_t i, Vec3& f, Vec3& t) {
    f = f_[0][i];
    t = t_[0][i];
    f_[0][i].setZero();
    t_[0][i].setZero();
    for (std::size_t k = 1; k < f_.size(); ++k) {
      f += f_[k][i];
      t += t_[k][i];
      f_[k][i].setZero();
      t_[k][i].setZero();
    }
  }

 private:
  std::vector<std::vector<Vec3>> f_, t_;
};

}  // namespace tilth::solver
