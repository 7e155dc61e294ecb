#pragma once
// Where the model fails and which registered effect is missing (CALIBRATION.md §4).
//
//   FitDirectory d = read_fit_directory(dir);
//   Diagnosis dg = diagnose(d.job, d.fit, executor);           // one parallel batch (two when a step is re-measured)
//   write_diagnosis(dir, dg);                                  // DIR/diagnosis.json, .md
//
// For every registered effect that is off in the fit (its parameters absent, or fixed at neutral),
// and every parameter the job holds with a stated range (held_parameters.hpp), the sensitivities Z_k = ∂f/∂γ at (θ̂, neutral) come from finite differences of the job's model:
// central where neutral is interior to the bounds, one-sided into the box where it sits on a bound
// or the effect declares a kink there (EffectParameter::step_rule). The perturbed runs of ALL
// candidates go to the executor in ONE batch with the job's seed (common random numbers); the
// unperturbed predictions are the fit's own, so a candidate costs q_k (one-sided) to 2 q_k
// (central) model evaluations; a one-sided difference that stays within its noise is measured once
// more at a longer step, in a second batch (signature.hpp). Then the score test ranks them.
//
// Decision rules, fixed a priori (never tuned on test data):
//  - significance: Bonferroni-adjusted p < alpha (= 0.01), the family being every candidate
//    tested (registered effects and held parameters, held_parameters.hpp); raw p is reported too. Generic covariate tests form a second family.
//  - confounded: ν < nu_threshold (= 0.01): re-tuning mimics ≥ 99% of the effect's signature;
//    such a candidate is reported, not ranked.
//  - ranking: by predicted ΔBIC (−LM + q ln n), most negative first; then a significant candidate
//    that encompasses the first (explains a significant part beyond it at alpha, while the first
//    explains nothing significant beyond it: the J test, Davidson & MacKinnon 1981) moves to first,
//    and so does one that outweighs it (each explains a significant part beyond the other, this
//    one's the more significant; encompassing.hpp).
//  - σ² = 1 (Σ stated by the data); rᵀr/n when the job's uncertainty.scale_by_chi2 says Σ is
//    only relative.
//  - one-sided: an estimate outside the effect's bounds, measured side or domain is tested at the
//    best admissible point (restriction.hpp), with the chi-bar-squared tail of that statistic.
#include <array>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tilth/calibration/diagnosis/generic_tests.hpp"
#include "tilth/calibration/diagnosis/score_test.hpp"
#include "tilth/calibration/diagnosis/tested_rows.hpp"
#include "tilth/calibration/fit/fit_result.hpp"
#include "tilth/calibration/fit/job.hpp"
#include "tilth/calibration/simulation.hpp"

namespace tilth::calibration {


struct DiagnosisOptions {
  double alpha = 0.01;
  double nu_threshold = 0.01;
  AggregationOptions aggregation;
  // Restrict to these: registered effects and "held:<parameter>" names (empty = every registered
  // effect and every held-parameter candidate of the job).
  std::vector<std::string> effects;
  bool generic_tests = true;
  // Measure a one-sided difference that is within its noise once more at a longer step
  // (signature.hpp). Off: every difference at the effect's registered step (for comparison).
  bool enlarge_weak_steps = true;
  // Order two or more significant candidates by a run at each one's linearised step
  // (trial_step.hpp). Off: by the score test's predicted ΔBIC alone (for comparison).
  bool trial_steps = true;
  // How candidates are tested: "score" (finite-difference sensitivities and the score test),
  // "designs" (each candidate's joint fit on the emulator path and a likelihood-ratio test on its
  // emulator, design_test.hpp), or "auto": designs when the job fits on the emulator path.
  std::string method = "auto";
};

struct CandidateParameter {
  std::string name, unit;
  double lower = 0, upper = 0, neutral = 0;
  double step = 0;             // the step its difference used
  double registered_step = 0;  // the effect's own step (EffectParameter::step()); step differs when enlarged
  double first_signal_to_noise = 0;  // ‖Z_j‖²/noise at the registered step, when that was too weak (signature.hpp)
  std::string step_rule;     // forward | backward | central: the difference the test used
  bool other_side_measured = false;  // a backward-first parameter measured forward as well (effect.hpp)
  bool step_enlarged() const { return step != registered_step; }
  double one_step = 0;       // neutral + γ̂₁ (unclamped)
  double start = 0;          // one-step clamped into the bounds: where --add starts
};

// status: "ranked" (tested, not confounded), "confounded", "no_signature" (Z ≡ 0), "untested"
// (a sensitivity run failed: reason), "in_model" (parameters already free, or fixed away from
// neutral: the effect is on).
struct Candidate {
  // effect: the registered effect's name, or "held:<parameter>" for a parameter the job holds
  // with a stated range (held_parameters.hpp; description then says where it is held).
  std::string effect, description, citation, status, reason;
  bool held_parameter = false;
  std::vector<std::string> covariates;
  std::vector<CandidateParameter> parameters;
  ScoreTest test;
  double p_bonferroni = 1.0;
  bool significant = false;
  int rank = 0;                     // 1 = best; 0 = not ranked
  std::size_t evaluations = 0;      // model evaluations (parameter sets) its Z cost
  std::vector<std::string> mimicked_by;  // fitted parameters that absorb most of its signature
  // For a significant candidate other than the best: its score test with the best one's
  // parameters free beside the fit's (does it explain anything beyond the best?), and the best
  // one's test with this one's free (does the best explain anything beyond it?). Both above
  // alpha: the data cannot tell the two apart, and their order is not evidence.
  double p_beyond_best = 1.0, p_best_beyond = 1.0;
  bool tested_against_best = false;
  bool indistinguishable_from_best = false;
  // Set on the first when it was moved above a candidate with a lower ΔBIC that it encompasses
  // (explains significantly beyond it, while that one explains nothing beyond it: the J test) or
  // outweighs (both beyond the other, this one with the smaller p): that candidate, and the two
  // p-values {this beyond it, it beyond this}; the second < alpha marks outweighing.
  std::string encompasses;
  std::array<double, 2> p_encompassing{1.0, 1.0};
  // The model run at this candidate's joint linearised step, when significant candidates were
  // ordered by trial steps (trial_step.hpp): weighted SS on the tested rows and the realised ΔBIC.
  struct Trial {
    bool run = false;
    ParameterMap point;  // every parameter of the trial run (the effect's and the re-tuned ones)
    double weighted_ss = 0.0, delta_bic = 0.0;
    // The rows the trials were weighed on: every tested row unless a trial run failed on some,
    // then the rows where every trial succeeded (weighted_ss and baseline_ss on those alone).
    int rows_compared = 0;
    double baseline_ss = 0.0;
    // What the score test's straight line predicts at the trial point on those rows:
    // Σ (r − Zγ − JΔθ)², γ and Δθ the trial's own step (its effect and re-tuned parameters).
    double predicted_ss = 0.0;
    // The secant's predicted drop on the rows the trials were compared on (secant_prediction.hpp):
    // the signature put through the trial's own change of the rows less the re-tuning's linearised
    // share JΔθ; its ΔBIC by the trials' own formula. NaN when not available.
    double secant_drop = std::numeric_limits<double>::quiet_NaN();
    double secant_delta_bic = std::numeric_limits<double>::quiet_NaN();
  } trial;
  // A significant runner-up whose order against the first its trial does not settle: its trial
  // is short of the first's by less than its own straight line missed what that trial reached
  // (its law curves, so a refit may still go past the first; mark_unsettled_orders, trial_step.hpp).
  bool order_unsettled = false;
  Eigen::MatrixXd Z;                // whitened sensitivities on the tested rows (not serialised)
  SensitivityNoise Z_noise;         // whitened noise of Z's rows (empty: exact; not serialised)
  Restriction restriction;          // the γ its test admits (bounds, measured side; not serialised)
  // Tested through designs (design_test.hpp): the joint fit's account (parameter sets, runs, the
  // emulator's χ² at the nested and full modes, the estimate with its interval, the confirmation).
  // test then holds the likelihood-ratio statistic as LM, its p-value and ΔBIC. Null otherwise.
  nlohmann::json design;
};

struct ResidualEntry {
  std::string dataset, observable, label, series_axis;
  std::map<std::string, double> covariates;
  double measured = 0, prediction = 0, sigma = 0, residual = 0;  // residual in σ units
  bool ok = true, tested = true;  // tested: scalar, or inside a series' steady-state window
};

struct Diagnosis {
  std::string job_name;
  std::string method = "score";            // "score" or "designs": how the candidates were tested
  int n_points = 0, n_rows = 0, n_free = 0, rank_J = 0;
  std::size_t n_series = 0, n_transient_points = 0, n_failed_points = 0;
  double rss = 0, rms = 0, sigma2 = 1, chi2_p_value = 1;
  bool sigma_known = true;
  std::vector<std::string> free_parameters;
  DiagnosisOptions options;
  int family_size = 0;                     // candidates in the Bonferroni family
  std::vector<Candidate> candidates;       // ranked first (by ΔBIC), then the others
  std::vector<GenericTest> generic;        // against the fitted model
  std::vector<ResidualEntry> residuals;
  std::vector<std::string> findings;       // sentences for people, most important first
  std::size_t simulations = 0, requests = 0;  // beyond the fit
  std::uint64_t sensitivity_seed = 0;  // first seed of the sensitivity runs (after the fit's replicates)
  // Points where the sensitivity run at the fitted parameters failed; their one-sided differences
  // use the fit's own prediction instead (stated in the findings).
  std::vector<std::string> reference_fallbacks;
  // Why the second batch (enlarged steps, signature.hpp) failed, if it did; those columns keep
  // the registered step.
  std::string step_enlargement_error;
  // Trial steps (trial_step.hpp): whether they changed the first, and what they found.
  bool trial_reranked = false;
  std::vector<std::string> trial_findings;
  // What `tilth diagnose DIR --add best` refits: the first significant candidate, and beside it
  // every significant one whose order against it is not settled (unsettled by the trials, or,
  // without comparable trials, indistinguishable from it or significant beyond it). Empty when no
  // candidate is significant.
  std::vector<std::string> refit_to_settle;
  double wall_s = 0;
  TestedRows rows;                         // what was tested (not serialised)
};

// Throws std::invalid_argument for an unknown effect in options.effects and for a fit whose
// points or Jacobian are inconsistent. A candidate whose runs fail is "untested", never fatal.
Diagnosis diagnose(const Job& job, const FitResult& fit, Executor& executor, const DiagnosisOptions& options = {});

// The candidate of `effect` in a diagnosis, or throws std::invalid_argument.
const Candidate& candidate(const Diagnosis& d, const std::string& effect);

nlohmann::json diagnosis_to_json(const Diagnosis& d);   // "format": "tilth.diagnosis/1"
std::string diagnosis_markdown(const Diagnosis& d);
std::string diagnosis_summary_text(const Diagnosis& d); // the ranking the CLI prints
// Writes DIR/diagnosis.json and DIR/diagnosis.md (atomically).
void write_diagnosis(const std::string& dir, const Diagnosis& d);

}  // namespace tilth::calibration
