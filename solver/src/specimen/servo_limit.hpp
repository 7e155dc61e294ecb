#pragma once
// The largest stress a stress servo may be asked to hold on a specimen of linear contacts.
// A stress σ asks each contact for an overlap δ/r ≈ 8σ/(π E_c) (square-ish packing). Above half the
// radius the linear spring no longer stands for a contact at all (balls pass through each other),
// so the run would be meaningless. The limit is deliberately loose: the paper's own final parameters
// (E_c = 0.55e6 Pa) at its triaxial confinement of 79352 Pa already ask for δ/r ≈ 0.37.
// Shared by the shear box (normal stress) and the triaxial test (confinement).
#include <sstream>
#include <stdexcept>
#include <string>

#include "tilth/solver/types.hpp"

namespace tilth::solver::detail {

inline constexpr double kMaxServoOverlapRatio = 0.5;

inline double overlap_ratio_for_stress(double stress, double E_c) { return 8.0 * stress / (kPi * E_c); }

// Throws std::invalid_argument "<field>: the servo cannot hold ..." when `stress` is above the limit.
inline void check_servo_can_hold(const std::string& field, double stress, double E_c) {
  const double limit = kMaxServoOverlapRatio * kPi * E_c / 8.0;
  if (stress <= limit) return;
  std::ostringstream m;
  m << field << ": the servo cannot hold " << stress << " Pa with E_c = " << E_c
    << " Pa: contacts would overlap by about " << 100.0 * overlap_ratio_for_stress(stress, E_c)
    << "% of the radius, more than " << 100.0 * kMaxServoOverlapRatio << "% (limit " << limit << " Pa)";
  throw std::invalid_argument(m.str());
}

}  // namespace tilth::solver::detail
