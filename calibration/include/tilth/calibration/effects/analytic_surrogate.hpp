#pragma once
// "analytic.draft_effects": the analytic draft model (analytic.draft, PHYSICS.md §6) with every
// registered effect's analytic surrogate applied. It exists to test the diagnosis statistics
// quickly; its effect terms are physically motivated stand-ins, not the DEM implementations.
//
// Same parameters, scenario fields and observables as analytic.draft (models/analytic.hpp), plus
// the effect parameters. For each registered effect whose parameters in the request differ from
// neutral, its Effect::analytic_surrogate modifies the draft-model inputs and/or adds draft; an
// active effect without a surrogate makes the run fail (ok=false) with the reason.
#include "tilth/calibration/simulation.hpp"

namespace tilth::calibration {

SimulationResult run_analytic_draft_effects(const SimulationRequest& req, int threads);
// Registers "analytic.draft_effects" (also registers the built-in effects it needs).
void register_effect_simulators();

}  // namespace tilth::calibration
