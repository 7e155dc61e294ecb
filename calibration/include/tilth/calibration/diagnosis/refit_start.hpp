#pragma once
// Where `--add` starts its refit.
//
// The first choice is the score test's one-step estimate of the effect with the re-tuned
// parameters left at the baseline's θ̂ (add_effect.hpp). When the effect is partly mimicked by
// re-tuning (ν < 1), that start counts part of the miss twice: the baseline's θ̂ has already
// absorbed what re-tuning could, and the one-step γ̂ adds the effect on top. Measured on the
// analytic data of EffectsRanked.AcrossStrengthsAndNoiseDraws: for strong rolling resistance and
// capillary cohesion the one-step start's objective is about twice the baseline's (the bulk density
// went up to absorb the effect), the joint step's well below it. On the DEM a run at the one-step
// start can also fail (no steady state): its point then carries the failure marker, and the start
// is worse than the baseline for that reason (seen on the planted rolling_baseline_probed job).
//
// So the one-step start is evaluated first (with a run store, a point the local optimisers
// evaluate first anyway and then find in the store; otherwise one extra evaluation).
// Only when it is worse than the baseline itself is the joint linearised step tried as well: the
// effect at γ̂ and the re-tuned parameters at θ̂ + Δθ, Δθ = J⁺(r − Zγ̂), the least-squares
// re-tuning that goes with γ̂ in the score test's own linearisation. The refit starts from the
// better of the two. Never from the baseline itself (the effect at neutral), even when that is
// better still: a clamped law is flat there on one side (c = max(0, c0 + c1 v) at c0 = c1 = 0),
// and a local optimiser started on it does not move (seen on the stand-in reproduction). A start
// that is not worse than the baseline is kept as it was, so a refit that worked before runs
// exactly as before.
#include <string>

#include "tilth/calibration/diagnosis/diagnosis.hpp"
#include "tilth/calibration/executors.hpp"
#include "tilth/calibration/fit/fit_result.hpp"
#include "tilth/calibration/fit/job.hpp"
#include "tilth/calibration/models/evaluate.hpp"

namespace tilth::calibration {

struct RefitStart {
  // "one_step" or "joint_step"; the reproduction pipeline sets "design_restart" when it keeps a
  // refit restarted from a space-filling design instead (pipeline.cpp).
  std::string chosen = "one_step";
  ParameterMap values;              // start of every free parameter of the refit
  double objective_one_step = 0.0;
  double objective_joint_step = 0.0;  // NaN when not tried
  double objective_baseline = 0.0;    // the baseline fit's objective (the effect at neutral)
  std::size_t one_step_failed_runs = 0;  // runs at the one-step start that failed
  Predictions one_step_predictions;      // the model there, point for point (secant_prediction.hpp)
  std::string finding;                // empty when the one-step start was kept
};

// `refit` is the refit job with its starts at the one-step point; `diagnosis` the effect's own
// diagnosis (its rows, J and the candidate's Z and γ̂). Evaluates one point, two when the first is
// worse than the baseline.
RefitStart choose_refit_start(const Job& refit, const FitResult& baseline, const Diagnosis& diagnosis,
                              const Candidate& candidate, Executor& executor);

}  // namespace tilth::calibration
