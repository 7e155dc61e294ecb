#pragma once
// The effect blocks a DEM simulator hands to the solver: every registered effect that names a
// solver part (Effect::solver_part) acting in the scenario gets its part's block, with the
// request's values of the effect's parameters and constants under the part's own names. No
// effect is named here: adding one to the registries is enough for every DEM simulator.
#include <string>

#include "tilth/calibration/simulation.hpp"
#include "tilth/solver/effect_parts.hpp"

namespace tilth::calibration::detail {

// `scenario_kind` is the solver's ("soil_bin", "shear_box", "triaxial"); `sim` names the
// simulator in errors. A value outside the part's bounds is an error naming the effect parameter.
solver::EffectBlocks dem_effect_blocks(const SimulationRequest& req, const std::string& sim, const std::string& scenario_kind);

// True when `name` is a parameter or constant of a registered effect.
bool is_effect_input(const std::string& name);

}  // namespace tilth::calibration::detail
