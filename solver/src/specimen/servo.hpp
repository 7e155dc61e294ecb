#pragma once
// Stress servo for a wall (PFC's servo): velocity proportional to the stress error,
// v = α A (σ_target − σ) / (k N_c Δt) with α = 0.5 (half the error corrected per step for a wall
// touching N_c contacts of stiffness k), capped at v_max. Shared by the shear box and triaxial.
#include <algorithm>
#include <cmath>

#include "tilth/solver/system.hpp"

namespace tilth::solver::detail {

struct Servo {
  std::size_t wall = 0;
  Vec3 inward = Vec3::Zero();  // direction in which the wall moves to raise the stress
  double target = 0.0;         // Pa
  double v_max = 0.1;          // m/s
  double alpha = 0.5;
  double k = 1.0;              // wall contact stiffness used in the gain [N/m]

  // Stress the balls exert on the wall (compression positive) for a wall of the given area.
  double stress(const System& s, double area) const { return -s.walls[wall].force.dot(inward) / area; }
  void update(System& s, double area) const {
    const double sigma = stress(s, area);
    const double nc = std::max<double>(1.0, static_cast<double>(s.walls[wall].contacts));
    double v = alpha * area * (target - sigma) / (k * nc * s.dt());
    v = std::clamp(v, -v_max, v_max);
    const Vec3 keep = s.walls[wall].velocity - s.walls[wall].velocity.dot(inward) * inward;
    s.walls[wall].velocity = keep + v * inward;
  }
};

}  // namespace tilth::solver::detail
