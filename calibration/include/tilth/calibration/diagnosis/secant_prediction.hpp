#pragma once
// The drop an added effect should bring, predicted again once one run far from neutral is known.
//
// Why: the score test's signature Z is a difference at a small step from the neutral value, and its
// predicted drop is what a straight line through that step explains. A law that is far from
// straight over the range the data ask for is misjudged. Measured on the weak capillary DEM set
// (docs/measurements.md, planted DEM diagnoses): the bridge force saturates once a bridge forms, the
// straight line from w = 0.005 predicted a drop of 56 and the refit reached 132 (ratio 2.4).
//
// `--add` runs the model at the one-step start anyway (refit_start.hpp): the effect at its one-step
// estimate γ̂, the re-tuned parameters at θ̂, on the fit's own seeds. That run's change of the
// tested rows, ΔR = W(f(θ̂, γ̂) − f̂), is the secant of the law from neutral to γ̂. The signature is
// corrected to pass through it by the least change that does (Broyden's rank-one update, in the
// metric of each parameter's bound width so that parameters in different units weigh alike):
//     Z' = Z + (ΔR − Zγ̂) wᵀ,   w = Dγ̂ / (γ̂ᵀDγ̂),  D = diag(1/(upper − lower)²),
// so Z'γ̂ = ΔR, and Z' equals Z in every direction D-orthogonal to γ̂. The score test on Z' (same
// rows, projector, σ² and restriction as the candidate's own) gives the secant's predicted drop:
// still a prediction (a linear model of the response, fitted over the step, with the re-tuning
// optimised), not a drop the run reached. With one parameter the update replaces Z by ΔR/γ̂.
//
// A row on which the run failed (a cut without a steady state) keeps the small step's signature;
// the count and the first failure are reported. Not available (with the reason) when γ̂ is
// neutral, the run failed on every tested row, or the shapes do not match.
#include <string>
#include <vector>

#include "tilth/calibration/diagnosis/diagnosis.hpp"
#include "tilth/calibration/fit/fit_result.hpp"
#include "tilth/calibration/models/evaluate.hpp"

namespace tilth::calibration {

struct SecantPrediction {
  bool available = false;
  double predicted_drop = 0.0;  // on the diagnosis's tested rows, like ScoreTest::predicted_drop
  double delta_bic = 0.0;       // the score test's ΔBIC on the secant's signature
  std::string reason;           // why it is not available
  Eigen::Index rows_kept = 0;   // rows whose run failed, left at the small step's signature
  std::string first_failure;    // the first failed point and its error ("" when none failed)
};

// `diagnosis` is the one the candidate came from (its rows, σ², options); `at_one_step` the model's
// predictions at the candidate's one-step start, point for point with `baseline.points`.
SecantPrediction secant_prediction(const Diagnosis& diagnosis, const Candidate& candidate, const FitResult& baseline,
                                   const Predictions& at_one_step);

// What becomes of a row marked in `row_failed`: it keeps the small step's signature (`--add`: the
// prediction is on every tested row, like the score test's), or it is left out with its residual
// (the trial steps: the prediction is on the rows the trials were compared on, like their SS).
enum class FailedRows { keep_small_step, leave_out };

// The same from the effect's change of the tested rows itself, ΔR (one entry per row of
// diagnosis.rows). The trial steps (trial_step.hpp) give it the trial's change less the re-tuning's
// linearised share JΔθ. (The drop and ΔBIC do not depend on that share, which the projector
// orthogonal to J removes; the confounding ν does.) The run is one chaotic draw on the DEM, taken as
// exact, as its realised SS is: no sensitivity noise enters this test.
SecantPrediction secant_prediction_from_change(const Diagnosis& diagnosis, const Candidate& candidate,
                                               Eigen::VectorXd dR, const std::vector<bool>& row_failed,
                                               const std::string& first_failure = "",
                                               FailedRows failed_rows = FailedRows::keep_small_step);

}  // namespace tilth::calibration
