#pragma once
// The tutorial's fifth effect (docs/effects.md, "Adding a fifth effect"): the registration
// functions of its two files, and what the user's two registration lines do
// (solver/src/effects/builtin_parts.cpp, calibration/src/effects/builtin.cpp), here one call.
#include "tilth/calibration/builtin_simulators.hpp"
#include "tilth/calibration/effects/effect.hpp"
#include "tilth/calibration/effects/analytic_surrogate.hpp"
#include "tilth/solver/effect_parts.hpp"

namespace tilth::solver {
void register_rate_bond_strength_part();  // rate_bond_strength_part.cpp
}

namespace tilth::calibration {
void register_rate_bond_strength_effect();  // rate_bond_strength_effect.cpp

// The shipped simulators and effects, then the fifth effect's part and effect (idempotent).
inline void register_fifth_effect() {
  register_builtin_simulators();
  register_effect_simulators();
  if (!tilth::solver::find_effect_part("rate_bond_strength")) tilth::solver::register_rate_bond_strength_part();
  if (!has_effect("rate_bond_strength")) register_rate_bond_strength_effect();
}
}  // namespace tilth::calibration
