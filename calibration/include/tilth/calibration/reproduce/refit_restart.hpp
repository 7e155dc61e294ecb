#pragma once
// The reproduction's second chance for a refit that stopped short (pipeline.cpp, step 4).
//
// The refit starts where refit_start.hpp chose. At a clamped law (c = max(0, ·)) a start on the
// flat side leaves a local optimiser nothing to follow, so the refit ends near the baseline. When
// the refit reaches less than half the drop the score test predicted, it is run once more from a
// space-filling design over the bounds (CALIBRATION.md §2), and the better of the two is kept.
#include <functional>

#include "tilth/calibration/diagnosis/add_effect.hpp"

namespace tilth::calibration {

// Half the predicted drop: below it the refit counts as stopped short.
inline constexpr double kRestartBelowDropRatio = 0.5;

// The refit job of `added` with its optimiser (and every stage's) made a global design of 4
// points per free parameter followed by BOBYQA. A job that budgets its evaluations keeps its
// budget: design + the local method's allowance, not the global default of 8p + 60(p + 1).
Job design_restart_job(const AddEffectResult& added);

// When `added` stopped short, runs `refit` on design_restart_job(added) and, if that refit ends
// at a lower χ², adopts it (adopt_refit: nothing of the discarded refit is left) with
// start.chosen = "design_restart" and a finding that says so. Returns whether a restart ran.
bool restart_short_refit(AddEffectResult& added, const FitResult& baseline, const DiagnosisOptions& options,
                         const std::function<FitResult(const Job&)>& refit,
                         const std::function<void(const std::string&)>& say = {});

}  // namespace tilth::calibration
