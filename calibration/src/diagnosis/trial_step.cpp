#include "tilth/calibration/diagnosis/trial_step.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include <fmt/format.h>

#include "tilth/calibration/diagnosis/secant_prediction.hpp"
#include "tilth/calibration/models/evaluate.hpp"

namespace tilth::calibration {

namespace {
// γ of a candidate's one-step start: each effect parameter's clamped start less its neutral value.
Eigen::VectorXd start_step(const Candidate& c) {
  Eigen::VectorXd gamma(static_cast<Eigen::Index>(c.parameters.size()));
  for (std::size_t j = 0; j < c.parameters.size(); ++j)
    gamma(static_cast<Eigen::Index>(j)) = c.parameters[j].start - c.parameters[j].neutral;
  return gamma;
}
}  // namespace

ParameterMap joint_linearised_step(const ParameterMap& one_step, const FitResult& baseline, const TestedRows& rows,
                                   const Candidate& c, const ParameterSpace& space) {
  const Eigen::Index q = static_cast<Eigen::Index>(c.parameters.size());
  const Eigen::Index p = static_cast<Eigen::Index>(baseline.free_parameters.size());
  if (rows.J.cols() != p || c.Z.cols() != q || c.Z.rows() != rows.r.size()) return {};
  ParameterMap out = one_step;
  if (p == 0) return out;  // nothing is re-tuned: the joint step is the one-step start
  const Eigen::VectorXd dtheta = rows.J.completeOrthogonalDecomposition().solve(rows.r - c.Z * start_step(c));
  if (!dtheta.allFinite()) return {};
  for (Eigen::Index k = 0; k < p; ++k) {
    const std::string& name = baseline.free_parameters[static_cast<std::size_t>(k)];
    const ParameterSpec& s = space.spec(name);
    out[name] = std::clamp(baseline.parameter(name).value + dtheta(k), s.lower, s.upper);
  }
  return out;
}

namespace {

// Realised ΔBIC of a trial, in the score test's units (score_test.cpp: −LM + q ln n), from its
// weighted SS and the baseline's on the same `rows` rows (the penalty keeps the diagnosis's n).
double realised_delta_bic(const Diagnosis& d, double ss_trial, double ss_baseline, int rows, std::size_t q) {
  const double n = static_cast<double>(d.n_rows);
  const double fit_term =
      d.sigma_known ? (ss_trial - ss_baseline) / d.sigma2
                    : static_cast<double>(rows) * std::log(std::max(ss_trial, 1e-300) / std::max(ss_baseline, 1e-300));
  return fit_term + static_cast<double>(q) * std::log(n);
}

}  // namespace

double straight_line_miss(const Candidate& c) {
  if (!c.trial.run) return std::numeric_limits<double>::quiet_NaN();
  return std::abs(c.trial.weighted_ss - c.trial.predicted_ss);
}

void mark_unsettled_orders(Diagnosis& d) {
  d.refit_to_settle.clear();
  for (auto& c : d.candidates) c.order_unsettled = false;
  if (d.candidates.empty() || !d.candidates.front().significant) return;
  const Candidate& first = d.candidates.front();
  d.refit_to_settle.push_back(first.effect);
  for (std::size_t i = 1; i < d.candidates.size(); ++i) {
    Candidate& c = d.candidates[i];
    if (!c.significant) {
      // Short of Bonferroni, yet at raw p < α beside a significant first: the first's significance
      // already says an effect is missing, and which one is a choice among the plausible, not a new
      // discovery. Measured (capillary planted at w 0.06 against a shear box of four other
      // packings, a rehearsal not committed; docs/measurements.md): rolling resistance significant (Bonferroni p 0.0016),
      // capillary not (0.017, raw 0.004); refitted, capillary reached weighted SS 13.9 against
      // rolling's 21.4.
      if (c.status == "ranked" && c.test.p_value < d.options.alpha) d.refit_to_settle.push_back(c.effect);
      continue;
    }
    // Trials weighed on the same rows supersede the linearisation (as they do for the order itself);
    // without them, the linear comparisons with the first decide.
    const bool trials_compared =
        first.trial.run && c.trial.run && c.trial.rows_compared == first.trial.rows_compared;
    c.order_unsettled = trials_compared && c.trial.weighted_ss - first.trial.weighted_ss < straight_line_miss(c);
    const bool beyond_first = c.tested_against_best && c.p_beyond_best < d.options.alpha;
    const bool linear_doubt = c.indistinguishable_from_best || beyond_first;
    if (c.order_unsettled || (!trials_compared && linear_doubt)) d.refit_to_settle.push_back(c.effect);
  }
}

double ranking_delta_bic(const Candidate& c) {
  if (!c.trial.run) return c.test.delta_bic;
  const double predicted = std::isfinite(c.trial.secant_delta_bic) ? c.trial.secant_delta_bic : c.test.delta_bic;
  return std::min(c.trial.delta_bic, predicted);
}

std::size_t rank_by_trial_steps(Diagnosis& d, const Job& job, const FitResult& fit, Executor& executor) {
  std::vector<std::size_t> significant;
  for (std::size_t i = 0; i < d.candidates.size(); ++i)
    if (d.candidates[i].significant) significant.push_back(i);
  if (significant.size() < 2) return 0;

  // Which candidates can afford a trial (2 evaluations per parameter in all), and where it runs.
  ParameterMap theta = fit.values();
  std::vector<std::size_t> tried;
  std::vector<ParameterMap> maps;
  std::vector<std::string> no_room;
  for (std::size_t i : significant) {
    const Candidate& c = d.candidates[i];
    if (c.evaluations + 1 > 2 * c.parameters.size()) {
      no_room.push_back(c.effect);
      continue;
    }
    ParameterMap start = theta;
    for (const auto& cp : c.parameters) start[cp.name] = cp.start;
    ParameterMap point = joint_linearised_step(start, fit, d.rows, c, job.parameters);
    if (point.empty()) {
      no_room.push_back(c.effect);
      continue;
    }
    tried.push_back(i);
    maps.push_back(std::move(point));
  }
  if (tried.size() < 2) {
    std::string names;
    for (const auto& n : no_room) names += (names.empty() ? "" : ", ") + n;
    d.trial_findings.push_back(fmt::format(
        "the significant candidates keep the score test's order: no trial run for {} (its sensitivities already "
        "took 2 evaluations per parameter, the budget, or it has no linearised step; trial_step.hpp)",
        names));
    return 0;
  }

  const std::size_t sims0 = executor.simulations_run();
  // The runs are made (and counted against each candidate's budget) whatever comes of them.
  for (std::size_t i : tried) ++d.candidates[i].evaluations;
  std::vector<Predictions> preds;
  try {
    preds = evaluate_batch(job, maps, executor);
  } catch (const std::exception& ex) {
    d.trial_findings.push_back(std::string("the trial runs failed (") + ex.what() +
                               "); the significant candidates keep the score test's order");
    return executor.simulations_run() - sims0;
  }
  const std::size_t sims = executor.simulations_run() - sims0;

  // Weighted SS of each trial on the tested rows: r_trial = r − W(f_trial − f̂), W the rows' own
  // (linear) whitening and aggregation, so the trial is weighed exactly as the baseline was. A row
  // on which any trial run failed (a cut without a steady state, say) is left out of every
  // trial's sum and the baseline's alike, so the candidates are still compared like for like, on
  // the rows all of them could be weighed on; with no such row left, no order changes.
  std::set<std::size_t> tested;
  for (const auto& row : d.rows.rows) tested.insert(row.members.begin(), row.members.end());
  std::vector<bool> failed_point(fit.points.size(), false);
  for (std::size_t k = 0; k < tried.size(); ++k) {
    const Predictions& p = preds[k];
    const Candidate& c = d.candidates[tried[k]];
    if (p.points.size() != fit.points.size()) {
      d.trial_findings.push_back(fmt::format("the trial run of {} gave {} predictions, the fit has {} points; the "
                                             "significant candidates keep the score test's order",
                                             c.effect, p.points.size(), fit.points.size()));
      return sims;
    }
    for (std::size_t i : tested)
      if (!p.points[i].ok) {
        failed_point[i] = true;
        d.trial_findings.push_back(fmt::format("the trial run of {} failed at {} ({}): {}", c.effect,
                                               fit.points[i].label, fit.points[i].dataset, p.points[i].error));
      }
  }
  const Eigen::Index n_rows = static_cast<Eigen::Index>(d.rows.rows.size());
  std::vector<bool> keep(static_cast<std::size_t>(n_rows), true);
  int kept = 0;
  for (Eigen::Index r = 0; r < n_rows; ++r) {
    for (std::size_t m : d.rows.rows[static_cast<std::size_t>(r)].members)
      if (failed_point[m]) keep[static_cast<std::size_t>(r)] = false;
    kept += keep[static_cast<std::size_t>(r)];
  }
  if (kept == 0) {
    d.trial_findings.push_back("no tested row was weighed by every trial; the significant candidates keep the score "
                               "test's order");
    return sims;
  }
  const auto sum_kept = [&](const Eigen::VectorXd& v) {
    double s2 = 0.0;
    for (Eigen::Index r = 0; r < n_rows; ++r)  // v has one entry per tested row
      if (keep[static_cast<std::size_t>(r)]) s2 += v(r) * v(r);
    return s2;
  };
  const double baseline_ss = sum_kept(d.rows.r);
  if (kept < n_rows)
    d.trial_findings.push_back(fmt::format(
        "the trials are compared on the {} of {} tested rows every trial could be weighed on (baseline weighted SS "
        "{:.4g} there)",
        kept, n_rows, baseline_ss));
  std::vector<double> ss(tried.size(), 0.0);
  std::vector<Eigen::VectorXd> change(tried.size());  // each trial's change of the tested rows
  for (std::size_t k = 0; k < tried.size(); ++k) {
    change[k] = d.rows.whitened_change(fit, preds[k], failed_point);
    ss[k] = sum_kept(d.rows.r - change[k]);
  }
  // The straight line's prediction at each trial point, on the same rows: r − Zγ − JΔθ with the
  // trial's own γ (the clamped start) and Δθ (the re-tuned parameters as run). And the secant's
  // prediction through the trial, on the same rows too (a row some trial failed on is left out): its
  // change less the re-tuning's linearised share JΔθ is the effect's own chord from neutral to γ. Its
  // ΔBIC is put through the trials' own formula, so the two sides of the ranking key are in the same
  // units whether σ is known or not.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> predicted_ss(tried.size(), 0.0), secant_drop(tried.size(), nan), secant_bic(tried.size(), nan);
  std::vector<bool> row_left_out(keep.size());
  for (std::size_t r = 0; r < keep.size(); ++r) row_left_out[r] = !keep[r];
  for (std::size_t k = 0; k < tried.size(); ++k) {
    const Candidate& c = d.candidates[tried[k]];
    Eigen::VectorXd retune = Eigen::VectorXd::Zero(d.rows.r.size());
    for (std::size_t j = 0; j < fit.free_parameters.size(); ++j) {
      const std::string& name = fit.free_parameters[j];
      retune += d.rows.J.col(static_cast<Eigen::Index>(j)) * (maps[k].at(name) - fit.parameter(name).value);
    }
    predicted_ss[k] = sum_kept(d.rows.r - c.Z * start_step(c) - retune);
    const SecantPrediction s = secant_prediction_from_change(
        d, c, change[k] - retune, row_left_out, "", FailedRows::leave_out);
    if (s.available) {
      secant_drop[k] = s.predicted_drop;
      secant_bic[k] = realised_delta_bic(d, baseline_ss - s.predicted_drop, baseline_ss, kept, c.parameters.size());
    }
  }
  for (std::size_t k = 0; k < tried.size(); ++k) {
    Candidate& c = d.candidates[tried[k]];
    c.trial.run = true;
    c.trial.point = maps[k];
    c.trial.weighted_ss = ss[k];
    c.trial.rows_compared = kept;
    c.trial.baseline_ss = baseline_ss;
    c.trial.predicted_ss = predicted_ss[k];
    c.trial.secant_drop = secant_drop[k];
    c.trial.secant_delta_bic = secant_bic[k];
    c.trial.delta_bic = realised_delta_bic(d, ss[k], baseline_ss, kept, c.parameters.size());
  }

  // Reorder the significant candidates among their own places, each by the better of its
  // predicted and its realised ΔBIC. The prediction is the secant's through the trial (the small
  // step's straight line where the secant is not available): the trial is a point on the law's
  // curve, and a refit goes on along it. Measured on rolling resistance planted weak (μ_r 0.03,
  // DEM; docs/measurements.md): the trials reached 68.9 (capillary) and 73.3 (rolling), their secants
  // predicted drops of 166.8 and 184.5 from 229.3; refitted, rolling reached 23.6 and capillary
  // 42.3. On the other DEM sets (capillary 0.06 and weak, rolling over depth) the order is the one
  // the trials alone gave. A realised SS is a point the model with the effect reaches:
  // the effect explains at least that much, so a trial that beats the prediction (a law the straight
  // line under-states) counts. A trial that falls short of it proves less: one Gauss-Newton step
  // can overshoot a curved law that a refit still fits (measured: rolling resistance planted
  // strong on the analytic soil bin, predicted SS 40.8, reached 162 at the step, 135 and less when
  // refitted), so the prediction stands (the secant's; with it the analytic battery EffectsRanked.*
  // puts the true effect first on every set). One
  // without a trial keeps its prediction.
  const std::string first_before = d.candidates[significant.front()].effect;
  std::vector<Candidate> block;
  for (std::size_t i : significant) block.push_back(std::move(d.candidates[i]));
  const auto key = [](const Candidate& c) { return ranking_delta_bic(c); };
  std::stable_sort(block.begin(), block.end(), [&](const Candidate& a, const Candidate& b) { return key(a) < key(b); });
  for (std::size_t k = 0; k < significant.size(); ++k) d.candidates[significant[k]] = std::move(block[k]);
  const Candidate& first = d.candidates[significant.front()];
  d.trial_reranked = first.effect != first_before;
  // An encompassing or outweighing verdict was a reason to move a candidate to first within the
  // linearisation; the trial runs supersede it.
  if (d.trial_reranked)
    for (std::size_t i : significant) d.candidates[i].encompasses.clear();

  std::string each;
  for (std::size_t i : significant) {
    const Candidate& c = d.candidates[i];
    if (!c.trial.run) {
      each += fmt::format("; {}: no trial (predicted delta BIC {:.4g} kept)", c.effect, c.test.delta_bic);
      continue;
    }
    if (c.trial.rows_compared == static_cast<int>(n_rows))
      each += fmt::format("; {}: weighted SS {:.4g} there (predicted {:.4g}), delta BIC {:.4g} (predicted {:.4g})",
                          c.effect, c.trial.weighted_ss, d.rss - c.test.predicted_drop, c.trial.delta_bic,
                          c.test.delta_bic);
    else
      each += fmt::format("; {}: weighted SS {:.4g} there on the compared rows (baseline {:.4g}), delta BIC {:.4g} "
                          "(predicted {:.4g} on all rows)",
                          c.effect, c.trial.weighted_ss, c.trial.baseline_ss, c.trial.delta_bic, c.test.delta_bic);
    if (std::isfinite(c.trial.secant_drop))
      each += fmt::format(", the secant through it predicts a drop of {:.4g} (delta BIC {:.4g})", c.trial.secant_drop,
                          c.trial.secant_delta_bic);
  }
  d.trial_findings.push_back(fmt::format(
      "trial steps: each significant candidate was run once at its joint linearised step (the effect at its "
      "one-step estimate, the fitted parameters re-tuned as the linearisation says), against the baseline's "
      "weighted SS {:.4g}{}; {}",
      d.rss, each,
      d.trial_reranked
          ? fmt::format("each ranks by the better of what its model reached (at least what it can explain) "
                        "and the secant's prediction through that run: {} is first, where the score test's straight-line prediction put {} first",
                        first.effect, first_before)
          : fmt::format("each ranks by the better of what its model reached (at least what it can explain) "
                        "and the secant's prediction through that run: {} stays first",
                        first.effect)));
  return sims;
}

}  // namespace tilth::calibration
