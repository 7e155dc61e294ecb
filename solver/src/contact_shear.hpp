#pragma once
// The incremental shear spring of the linear contact law (PHYSICS §1), shared by ball–ball
// (pair_forces.cpp) and ball–wall (wall_forces.cpp) contacts so the two cannot drift apart.
// Internal to the solver; inline so each caller's loop compiles as before (bit-identical).
#include <cmath>

#include "tilth/solver/types.hpp"

namespace tilth::solver::detail {

// Last step's shear spring force carried into this step's tangent plane (magnitude kept) while
// the contact persists, zero for a new contact; then the increment -ks vt dt.
inline Vec3 advance_shear_spring(Vec3 fs, bool was_touching, const Vec3& nrm, const Vec3& vt, double ks, double dt) {
  if (was_touching) {
    const double fsn = fs.dot(nrm);
    if (fsn != 0.0) {
      const double m0 = fs.squaredNorm();
      fs -= fsn * nrm;
      const double m1 = fs.squaredNorm();
      if (m1 > 0.0) fs *= std::sqrt(m0 / m1);
    }
  } else {
    fs.setZero();
  }
  fs -= (ks * dt) * vt;
  return fs;
}

// Coulomb limit |fs| <= mu max(fn, 0): scales fs back onto the limit and returns true (sliding:
// the shear dashpot is then inactive), or leaves it and returns false.
inline bool coulomb_limit(Vec3& fs, double mu, double fn) {
  const double fmax = mu * (fn > 0.0 ? fn : 0.0);
  const double fs2 = fs.squaredNorm();
  if (fs2 > fmax * fmax) {
    fs *= fmax / std::sqrt(fs2);
    return true;
  }
  return false;
}

}  // namespace tilth::solver::detail
