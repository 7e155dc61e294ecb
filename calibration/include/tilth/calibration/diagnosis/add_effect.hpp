#pragma once
// `tilth diagnose DIR --add EFFECT`: refit with the effect's parameters freed and compare.
//
// The refit is ONE joint stage over all data sets, freeing every parameter that was free in any
// stage of the original fit (started at θ̂) plus the effect's parameters (started at the score
// test's one-step estimate clamped into their bounds; refit_start.hpp says when another start is
// taken), with the job's optimiser and seed. The
// comparison reports the error before and after (weighted SS and RMS whitened residual over the
// fit's points), the actual drop in weighted SS against the predicted one (both on the same tested
// rows as the diagnosis, so series aggregation is applied to both alike), and the new parameters
// with their 95% intervals.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tilth/calibration/diagnosis/diagnosis.hpp"
#include "tilth/calibration/diagnosis/refit_start.hpp"
#include "tilth/calibration/diagnosis/stretched.hpp"

namespace tilth::calibration {

struct ErrorSummary {
  int n = 0;                 // fit points that succeeded
  double weighted_ss = 0.0;  // Σ r² over them
  double rms = 0.0;          // sqrt(weighted_ss / n)
  double chi2_p_value = 1.0; // from the fit
};

struct AddEffectResult {
  std::string effect;
  ErrorSummary before, after;
  double rows_ss_before = 0.0, rows_ss_after = 0.0;  // on the diagnosis' tested rows
  int rows_n = 0;        // how many tested rows at the baseline
  int rows_n_after = 0;  // ... after the refit (fewer if a refit point failed)
  // The tested rows weigh differently from the fit's points when series are aggregated or a data
  // set's scatter was probed ("scatter_probes": its rows at the measured scatter, not the stated
  // σ); the findings then give both, since the drop is on the tested rows.
  bool rows_weigh_differently() const {
    return std::abs(rows_ss_before - before.weighted_ss) > 1e-9 * std::max(1.0, before.weighted_ss) ||
           rows_n != before.n;
  }
  double rows_rms_before() const { return rows_n > 0 ? std::sqrt(rows_ss_before / rows_n) : 0.0; }
  double rows_rms_after() const { return rows_n_after > 0 ? std::sqrt(rows_ss_after / rows_n_after) : 0.0; }
  bool sigma_known = true;  // the data's σ is absolute (else only relative: SS scaled by χ²)
  double predicted_drop = 0.0, actual_drop = 0.0;     // rows_ss_before − rows_ss_after
  double drop_ratio = 0.0;                            // actual / predicted (0 when predicted is 0)
  // The score test again with its signature put through the one-step start's run
  // (secant_prediction.hpp): what a straight line from neutral through that run predicts. NaN, with
  // secant_note saying why, when it is not available.
  double predicted_drop_secant = std::nan("");
  double drop_ratio_secant = std::nan("");            // actual / predicted_drop_secant
  std::string secant_note;
  // The refit ended with a larger weighted SS than the baseline. The model is nested (the effect
  // at neutral IS the baseline), so the optimiser failed, not the effect; the findings say so and
  // the refitted values are not a fit.
  bool refit_worse_than_baseline() const { return actual_drop < 0.0; }
  Candidate candidate;                                // score test and one-step start
  RefitStart start;                                   // where the refit started, and why
  std::vector<FittedParameter> effect_parameters;     // after the refit, with intervals
  // The freed parameters that ended on a bound of their range (stretched.hpp), and, when the
  // caller named one (note_alternative), the diagnosis's significant runner-up to try instead.
  std::vector<StretchedParameter> stretched;
  std::string alternative;
  std::vector<FittedParameter> before_parameters;     // the original free parameters before...
  std::vector<FittedParameter> after_parameters;      // ...and after the refit
  Job job;                                            // the refit job
  FitResult fit;                                      // the refit result
  std::size_t simulations = 0;                        // diagnosis runs + refit runs
  // Generic covariate tests on the refit's residuals: what is still missing with the effect on.
  std::vector<GenericTest> generic_after;
  std::vector<std::string> findings;
};

// `effect` is a registered effect or a held-parameter candidate "held:<parameter>"
// (held_parameters.hpp: its one parameter freed in the job's stated range, from the one-step
// estimate clamped into it, the job's prior kept). Throws std::invalid_argument for an unknown
// effect, one whose parameters are already free in the fit, or a parameter that is not held with a
// range; std::runtime_error when its sensitivity runs fail (with the reason).
AddEffectResult add_effect(const Job& job, const FitResult& fit, const std::string& effect, Executor& executor,
                           const DiagnosisOptions& options = {});

// Makes `refit` (run from `job`) the result's refit and derives everything from it again: errors
// before and after, the drop on the tested rows, the effect's parameters, the generic tests after,
// the findings (with r.start's). add_effect ends with it; a caller that refits again (the
// reproduction's space-filling restart) calls it with the refit it keeps, so nothing of the
// discarded refit is left in the result.
void adopt_refit(AddEffectResult& r, Job job, FitResult refit, const FitResult& baseline,
                 const DiagnosisOptions& options = {});

// When the refit is stretched to its limit and `diagnosis` (the full one of the baseline) has a
// significant runner-up, names it as the alternative (AddEffectResult::alternative, a finding).
void note_alternative(AddEffectResult& r, const Diagnosis& diagnosis);

// Several effects each added and refitted from the same baseline, compared on what the refits
// actually reached rather than on the score test's local prediction: the score test linearises at
// the neutral value, and an effect that saturates (a capillary bridge force hardly depends on the
// water content once the bridge forms) or bends can explain more, or less, once refitted than its
// signature promised. BIC of each refit on the diagnosis's tested rows, relative to the baseline:
// SS_after − SS_before + q ln n with σ known, n ln(SS_after/SS_before) + q ln n when σ is only
// relative; q the effect's parameter count. A refit that ended worse than the baseline is listed
// but never best; a refit stretched to its limit gives first place to one that is not, when the
// two are a near tie (stretched.hpp, kNearTieBic), and the finding says so.
struct AddedComparison {
  std::vector<std::size_t> order;  // indices into the results, best first
  std::vector<double> delta_bic;   // per result (input order)
  std::string finding;             // which is best, by how much, against which
  std::string markdown;            // a table of all
};
AddedComparison compare_added_effects(const std::vector<AddEffectResult>& results);

// The "before_after" block (format "tilth.before_after/1"), in the report writer's layout
// (report_writer.hpp): effect, labels, before/after = the two fit.json objects, predicted_drop,
// actual_drop; plus error_before/error_after {n, weighted_ss, rms_whitened_residual,
// chi2_p_value}, drop {predicted, actual, ratio, rows_weighted_ss_before/after, rows_n, rows_n_after, rows_rms_before/after}, refit_worse_than_baseline, one_step,
// score_test, effect_parameters [{name, unit, value, start, se, interval, identified, at_bound,
// stretched_to_limit}], stretched_to_limit [{name, bound, value, limit}], alternative,
// parameters [{name, before, after}], points [per-point predictions before and after],
// generic_tests_after, findings, simulations.
nlohmann::json before_after_json(const AddEffectResult& r, const FitResult& before);
std::string before_after_markdown(const AddEffectResult& r);
// "add_<effect>", the ':' of a held-parameter candidate as '_' (add_held_porosity).
std::string add_directory_name(const std::string& effect);
// DIR/add_<effect>/ (job.json, fit.json, report.json of the refit),
// DIR/add_<effect>/before_after.{json,md}, and a copy DIR/before_after.json (merged into the
// directory's report by write_reports_from_directory). Returns the sub-directory.
std::string write_add_effect(const std::string& dir, const AddEffectResult& r, const FitResult& before);

}  // namespace tilth::calibration
