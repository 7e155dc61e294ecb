#pragma once
// Ball state as structure-of-arrays: one std::vector per quantity, indexed by the ball's current
// slot. Slots are permuted by the periodic spatial re-sort; `id` is the stable identity callers use
// (System::index_of(id) maps back to a slot).
#include <cstdint>
#include <vector>

#include "tilth/solver/types.hpp"

namespace tilth::solver {

struct Balls {
  std::vector<Vec3> x;        // position [m]
  std::vector<Vec3> v;        // velocity [m/s]
  std::vector<Vec3> w;        // angular velocity [rad/s]
  std::vector<Vec3> f;        // force of the last evaluation (incl. gravity) [N]
  std::vector<Vec3> t;        // torque of the last evaluation [N m]
  std::vector<double> r;      // radius [m]
  std::vector<double> m;      // mass [kg]
  std::vector<double> inv_m;  // 1/m; 0 = translation fixed (clamped ball)
  std::vector<double> inv_I;  // 1/I with I = 2/5 m r^2; 0 = rotation locked
  std::vector<std::uint32_t> id;  // stable identity, unique, assigned by add()

  std::size_t size() const { return x.size(); }
  // Appends a solid sphere; throws std::invalid_argument for non-positive radius or density.
  std::size_t add(const Vec3& position, double radius, double density, const Vec3& velocity = Vec3::Zero());
  void fix_translation(std::size_t i) { inv_m[i] = 0.0; }
  void lock_rotation(std::size_t i) { inv_I[i] = 0.0; }
  // Changes a radius keeping the density (radius growth during specimen generation).
  void set_radius(std::size_t i, double radius);
  double density(std::size_t i) const;
  // Reorders every array by `order` (new slot k takes old slot order[k]).
  void permute(const std::vector<std::uint32_t>& order);
  std::uint32_t next_id = 0;
};

}  // namespace tilth::solver
