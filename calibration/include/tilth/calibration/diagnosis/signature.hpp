#pragma once
// A candidate effect's signature: the finite-difference sensitivities of every fitted point to the
// effect's parameters at (θ̂, neutral), with the noise each difference carries, and the rule that
// enlarges a step whose difference does not rise above that noise.
//
// Why the step is enlarged: on a chaotic simulator (the DEM) a run scatters by a few per cent
// whatever the step, so the noise of a one-sided difference (f(θ+h) − f(θ))/h falls as 1/h while
// its signal does not. A registered step small enough to be "local" can leave the difference all
// noise: measured on planted rolling-resistance data (docs/measurements.md), the step 0.01
// put the planted effect behind the damping line, and the step 0.05 ranked it first. The score
// test is invariant to the scale of a column of Z, so a longer secant costs only linearity, and
// only where the first difference was uninformative anyway. Deterministic models report no noise
// and are never re-stepped.
#include <cstddef>
#include <set>
#include <string>
#include <vector>

#include "tilth/calibration/diagnosis/eigen.hpp"
#include "tilth/calibration/diagnosis/score_test.hpp"
#include "tilth/calibration/diagnosis/tested_rows.hpp"
#include "tilth/calibration/effects/effect.hpp"
#include "tilth/calibration/fit/fit_result.hpp"
#include "tilth/calibration/models/evaluate.hpp"

namespace tilth::calibration {

// Decision rule, fixed a priori (never tuned on test data): a one-sided column is measured again
// when its whitened energy ‖Z_j‖² is below kMinSignalToNoise × its expected noise energy Σ_k V_k,jj
// (the difference's amplitude is less than twice its noise's: at most 3/4 of what it shows could
// be scatter), at kStepGrowth × the step (noise energy down 25-fold), limited by the bound. That is
// the second and last run of the parameter: issue 6's budget is 2 runs per parameter, and a
// central difference has spent it already, so central columns are never re-stepped.
inline constexpr double kMinSignalToNoise = 4.0;
inline constexpr double kStepGrowth = 5.0;

// The side a parameter's first difference measures: 0 central, +1 forward, −1 backward.
int side_of(StepRule rule);

// One finite-difference run: parameter `parameter` of candidate `candidate` at neutral + sign·step.
struct SensitivityRun {
  std::size_t candidate = 0, parameter = 0;
  int sign = +1;
  double step = 0.0;
  const Predictions* prediction = nullptr;
};

struct Signature {
  Eigen::MatrixXd D;                   // difference quotients, fit points × parameters (0 where `without`)
  std::vector<Eigen::MatrixXd> noise;  // per fit point: q×q covariance of its row of D
  std::vector<double> steps;           // the step each column used (the last run of it)
  std::vector<int> sides;              // per column: 0 central, +1 forward, −1 backward (the run used)
  std::set<std::size_t> without;       // tested points where one of the used runs failed
  std::string first_failure;
  bool any_noise = false;
};

// The signature of `candidate` from its runs. A later run of the same column and sign replaces an
// earlier one (the enlarged step). `reference` is the run at θ on the sensitivity seeds (nullptr
// when none: the fit's own prediction stands in); `run_error` rules supply each run's error.
Signature measure_signature(const Effect& effect, std::size_t candidate, const std::vector<SensitivityRun>& runs,
                            const Predictions* reference, const FitResult& fit, const std::set<std::size_t>& tested);

// Columns of a measured signature whose one-sided difference is within its noise (rule above).
struct WeakColumn {
  std::size_t parameter = 0;
  double signal_to_noise = 0.0;  // ‖Z_j‖² / Σ_k V_k,jj
  double step = 0.0, enlarged_step = 0.0;
};
std::vector<WeakColumn> weak_columns(const Effect& effect, const Signature& s, const TestedRows& rows);

// Backward-first columns (StepRule::BackwardFirst) measured backward only, whose one-step estimate
// in the unrestricted score test of this signature points above neutral: the side the straight
// line did not see. Their second run is neutral + h (the budget's second run of the parameter).
std::vector<std::size_t> other_side_columns(const Effect& effect, const Signature& s, const TestedRows& rows,
                                            const ResidualProjector& M, const ScoreTestOptions& so);

// The γ (from neutral) a candidate's score test admits: each parameter within its bounds, a
// backward-first parameter on the side its difference measured, and the effect's own domain
// (Effect::domain) over the covariate ranges of the tested rows.
Restriction admissible_region(const Effect& effect, const Signature& s, const TestedRows& rows);

}  // namespace tilth::calibration
