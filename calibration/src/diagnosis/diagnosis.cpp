#include "tilth/calibration/diagnosis/diagnosis.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <stdexcept>

#include <fmt/format.h>

#include "tilth/calibration/diagnosis/design_test.hpp"
#include "tilth/calibration/diagnosis/distributions.hpp"
#include "tilth/calibration/diagnosis/encompassing.hpp"
#include "tilth/calibration/diagnosis/held_parameters.hpp"
#include "tilth/calibration/diagnosis/signature.hpp"
#include "tilth/calibration/diagnosis/trial_step.hpp"
#include "tilth/calibration/effects/effect.hpp"
#include "tilth/calibration/models/evaluate.hpp"

namespace tilth::calibration {

namespace {
int status_order(const std::string& s) {
  if (s == "ranked") return 0;
  if (s == "confounded") return 1;
  if (s == "no_signature") return 2;
  if (s == "untested") return 3;
  return 4;
}

// Fitted parameters that absorb most of a signature: the least-squares coefficients of Z on J,
// weighted by the size of each J column.
std::vector<std::string> absorbing_parameters(const Eigen::MatrixXd& J, const Eigen::MatrixXd& Z,
                                              const std::vector<std::string>& names) {
  if (J.cols() == 0 || Z.squaredNorm() == 0.0) return {};
  const Eigen::MatrixXd coef = J.completeOrthogonalDecomposition().solve(Z);
  std::vector<std::pair<double, std::string>> w;
  for (Eigen::Index j = 0; j < J.cols(); ++j)
    w.emplace_back(J.col(j).norm() * coef.row(j).norm(), names[static_cast<std::size_t>(j)]);
  std::sort(w.begin(), w.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<std::string> out;
  for (const auto& [v, name] : w)
    if (v > 0.0 && v >= 0.2 * w.front().first) out.push_back(name);
  return out;
}

std::string join(const std::vector<std::string>& v, const std::string& sep = ", ") {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

// p-values far in the tail underflow to 0 in double; say so instead of printing "p = 0".
std::string p_text(double p) { return p < 1e-300 ? std::string("< 1e-300") : fmt::format("{:.3g}", p); }

// The one-step estimate as the straight line gives it, or (admissible) where the test admits it.
std::string one_step_text(const Candidate& c, bool admissible = false) {
  std::string s;
  for (const auto& p : c.parameters)
    s += (s.empty() ? "" : ", ") + fmt::format("{} = {:.4g}", p.name, admissible ? p.start : p.one_step);
  return s;
}
}  // namespace

Diagnosis diagnose(const Job& job, const FitResult& fit, Executor& executor, const DiagnosisOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  register_builtin_effects();
  Diagnosis d;
  d.options = opt;
  d.job_name = fit.job_name;
  d.rows = build_tested_rows(fit, opt.aggregation);
  const TestedRows& rows = d.rows;
  d.n_points = static_cast<int>(fit.points.size());
  d.n_rows = static_cast<int>(rows.rows.size());
  d.n_series = rows.n_series;
  d.n_transient_points = rows.n_transient_points;
  d.n_failed_points = rows.n_failed_points;
  d.free_parameters = fit.free_parameters;
  d.n_free = static_cast<int>(fit.free_parameters.size());
  if (d.n_rows == 0) throw std::invalid_argument("diagnosis: every point of the fit failed; nothing to test");
  const ResidualProjector M(rows.J);
  d.rank_J = M.rank();
  d.rss = rows.r.squaredNorm();
  d.rms = std::sqrt(d.rss / d.n_rows);
  d.sigma_known = !job.uncertainty.scale_by_chi2;
  d.sigma2 = d.sigma_known ? 1.0 : std::max(d.rss / d.n_rows, 1e-300);
  d.chi2_p_value = chi2_upper_tail(d.rss, std::max(1, d.n_rows - d.rank_J));
  ScoreTestOptions so;
  so.sigma2 = d.sigma2;
  so.nu_threshold = opt.nu_threshold;

  // Residuals of every point, and whether it takes part in the tests.
  std::set<std::size_t> tested;
  for (const auto& row : rows.rows) tested.insert(row.members.begin(), row.members.end());
  for (std::size_t i = 0; i < fit.points.size(); ++i) {
    const PointResult& p = fit.points[i];
    d.residuals.push_back({p.dataset, p.observable, p.label, p.series_axis, p.covariates, p.measured,
                           p.prediction, p.sigma, p.residual, p.ok, tested.count(i) > 0});
  }

  // Candidates and the perturbed parameter sets they need.
  // The registered effects and the job's held parameters (held_parameters.hpp), each described
  // as an Effect; sources[ci] is candidate ci's until the candidates are sorted.
  const std::vector<std::string> names = opt.effects.empty() ? default_candidate_names(job, fit) : opt.effects;
  std::vector<Effect> sources;
  for (const auto& n : names) sources.push_back(resolve_candidate(job, fit, n));  // unknown → std::invalid_argument
  const ParameterMap theta = fit.values();
  const std::set<std::string> free(fit.free_parameters.begin(), fit.free_parameters.end());
  std::vector<ParameterMap> maps;
  std::vector<SensitivityRun> runs;  // .prediction set once the batch is back
  for (const Effect& e : sources) {
    Candidate c;
    c.effect = e.name;
    c.held_parameter = is_held_candidate(e.name);
    c.description = e.description;
    c.citation = e.citation;
    c.covariates = e.covariates;
    std::vector<std::string> free_here, on_here;
    for (const auto& p : e.parameters) {
      if (free.count(p.name)) free_here.push_back(p.name);
      const auto it = theta.find(p.name);
      if (it != theta.end() && it->second != p.neutral) on_here.push_back(fmt::format("{} = {:.6g}", p.name, it->second));
      CandidateParameter cp;
      cp.name = p.name;
      cp.unit = p.unit;
      cp.lower = p.lower;
      cp.upper = p.upper;
      cp.neutral = p.neutral;
      cp.step = cp.registered_step = p.step();
      cp.step_rule = to_string(p.resolved_step_rule());
      cp.one_step = cp.start = p.neutral;
      c.parameters.push_back(cp);
    }
    if (!free_here.empty()) {
      c.status = "in_model";
      c.reason = "its parameters are already free in the fit: " + join(free_here);
    } else if (!on_here.empty()) {
      c.status = "in_model";
      c.reason = "the effect is already on in the fit (fixed at " + join(on_here) + ")";
    } else {
      const std::size_t ci = d.candidates.size();
      for (std::size_t j = 0; j < e.parameters.size(); ++j) {
        const EffectParameter& p = e.parameters[j];
        const StepRule rule = p.resolved_step_rule();
        for (int sign : {+1, -1}) {
          const bool backward_only = rule == StepRule::Backward || rule == StepRule::BackwardFirst;
          if ((sign > 0 && backward_only) || (sign < 0 && rule == StepRule::Forward)) continue;
          ParameterMap m = theta;
          for (const auto& q : e.parameters) m[q.name] = q.neutral;
          m[p.name] = p.neutral + sign * p.step();
          maps.push_back(std::move(m));
          runs.push_back({ci, j, sign, p.step(), nullptr});
          ++c.evaluations;
        }
      }
    }
    d.candidates.push_back(std::move(c));
  }

  // How the candidates are tested: sensitivities and the score test, or designs of runs.
  d.method = opt.method == "auto" ? (job_uses_emulator(job) ? "designs" : "score") : opt.method;
  if (d.method != "score" && d.method != "designs")
    throw std::invalid_argument("diagnosis: method '" + opt.method + "' is not one of auto, score, designs");
  const bool by_designs = d.method == "designs";
  std::string batch_error;
  if (by_designs) {
    test_candidates_by_designs(d, sources, job, fit, executor);
  } else {
    // A one-sided difference needs the model at θ itself. Not the fit's own prediction: on a chaotic
    // simulator (the DEM) that prediction's scatter e is in the residual r = y − f as −e and in the
    // difference (f(θ+h) − f)/h as −e/h, so every effect would look correlated with the misfit.
    // The sensitivity runs, θ included, use the next block of seeds (after the fit's replicates):
    // their scatter is independent of the residuals. A deterministic model gives the same numbers.
    bool one_sided = false;
    for (const auto& rk : runs) {
      const Effect& e = sources[rk.candidate];
      one_sided = one_sided || e.parameters[rk.parameter].resolved_step_rule() != StepRule::Central;
    }
    if (one_sided) maps.push_back(theta);
    Job sensitivity_job = job;
    int replicates = 1;
    for (const auto& ds : job.datasets) replicates = std::max(replicates, ds.replicates);
    sensitivity_job.seed = job.seed + static_cast<std::uint64_t>(replicates);
    d.sensitivity_seed = sensitivity_job.seed;

    // ONE batch for every candidate.
    const std::size_t sims_before = executor.simulations_run();
    std::vector<Predictions> preds;
    const auto run_batch = [&](const std::vector<ParameterMap>& batch, std::vector<Predictions>& out) {
      out = evaluate_batch(sensitivity_job, batch, executor);
      for (const auto& p : out) {
        d.requests += p.requests;
        if (p.points.size() != fit.points.size())
          throw std::runtime_error(
              fmt::format("the model gave {} predictions, the fit has {} points", p.points.size(), fit.points.size()));
      }
    };
    if (!maps.empty()) {
      try {
        run_batch(maps, preds);
      } catch (const std::exception& ex) {
        batch_error = ex.what();
      }
    }
    const Predictions* reference = nullptr;
    if (one_sided && batch_error.empty() && !preds.empty()) {
      reference = &preds.back();
      for (std::size_t i : tested)
        if (!reference->points[i].ok)
          d.reference_fallbacks.push_back(
              fmt::format("{} ({}): {}", fit.points[i].label, fit.points[i].dataset, reference->points[i].error));
    }
    if (batch_error.empty())
      for (std::size_t k = 0; k < runs.size(); ++k) runs[k].prediction = &preds[k];

    // A one-sided difference that does not rise above its noise is measured once more at a longer
    // step (signature.hpp: the rule, and why), all such columns in a second batch.
    std::vector<ParameterMap> maps2;
    std::vector<SensitivityRun> runs2;
    if (batch_error.empty()) {
      for (std::size_t ci = 0; ci < d.candidates.size(); ++ci) {
        Candidate& c = d.candidates[ci];
        if (c.status == "in_model") continue;
        const Effect& e = sources[ci];
        const Signature s = measure_signature(e, ci, runs, reference, fit, tested);
        if (2 * s.without.size() > tested.size()) continue;  // untested below
        const auto second_run = [&](std::size_t j, int sign, double step) {
          ParameterMap m = theta;
          for (const auto& q : e.parameters) m[q.name] = q.neutral;
          m[e.parameters[j].name] = e.parameters[j].neutral + sign * step;
          maps2.push_back(std::move(m));
          runs2.push_back({ci, j, sign, step, nullptr});
          ++c.evaluations;
        };
        std::set<std::size_t> second;
        for (const WeakColumn& w : opt.enlarge_weak_steps ? weak_columns(e, s, rows) : std::vector<WeakColumn>{}) {
          second_run(w.parameter, s.sides[w.parameter], w.enlarged_step);
          c.parameters[w.parameter].first_signal_to_noise = w.signal_to_noise;
          second.insert(w.parameter);
        }
        // A backward-first column whose estimate asks for the other side is measured there too.
        for (std::size_t j : other_side_columns(e, s, rows, M, so))
          if (!second.count(j)) {
            second_run(j, +1, e.parameters[j].step());
            c.parameters[j].other_side_measured = true;
          }
      }
    }
    std::vector<Predictions> preds2;
    std::string batch2_error;
    if (!maps2.empty()) {
      try {
        run_batch(maps2, preds2);
        for (std::size_t k = 0; k < runs2.size(); ++k) {
          runs2[k].prediction = &preds2[k];
          runs.push_back(runs2[k]);
        }
      } catch (const std::exception& ex) {
        batch2_error = ex.what();
        d.step_enlargement_error = batch2_error;
        for (auto& c : d.candidates)
          for (auto& p : c.parameters) p.other_side_measured = false;  // the first runs stand
      }
    }
    d.simulations = executor.simulations_run() - sims_before;

    for (std::size_t ci = 0; ci < d.candidates.size(); ++ci) {
      Candidate& c = d.candidates[ci];
      if (c.status == "in_model") continue;
      if (!batch_error.empty()) {
        c.status = "untested";
        c.reason = "sensitivity runs failed: " + batch_error;
        continue;
      }
      const Effect& e = sources[ci];
      const Signature s = measure_signature(e, ci, runs, reference, fit, tested);
      for (std::size_t j = 0; j < c.parameters.size(); ++j) {
        c.parameters[j].step = s.steps[j];
        c.parameters[j].step_rule = s.sides[j] == 0 ? "central" : s.sides[j] > 0 ? "forward" : "backward";
      }
      // A DEM cut now and then finds no steady state. One such run leaves its point without a
      // sensitivity (its row of Z is 0: no evidence either way), not the whole candidate untested;
      // with more than half of the points lost the candidate is untested.
      if (2 * s.without.size() > tested.size()) {
        c.status = "untested";
        c.reason = s.first_failure + fmt::format(" ({} of {} points without a sensitivity)", s.without.size(), tested.size());
        continue;
      }
      if (!s.without.empty())
        c.reason = fmt::format("{} of {} points without a sensitivity, tested on the rest; first: {}", s.without.size(),
                               tested.size(), s.first_failure);
      c.Z = rows.whiten(s.D);
      if (!c.Z.allFinite()) {
        c.status = "untested";
        c.reason = "the sensitivity runs gave non-finite predictions";
        continue;
      }
      if (c.Z.squaredNorm() == 0.0) {
        c.status = "no_signature";
        c.reason = "switching the effect on does not change any prediction at the fitted parameters";
        continue;
      }
      if (s.any_noise) c.Z_noise = rows.whiten_noise(s.noise);
      c.restriction = admissible_region(e, s, rows);
      c.test = score_test(rows.r, M, c.Z, so, c.Z_noise, c.restriction);
      c.status = c.test.confounded ? "confounded" : "ranked";
      c.mimicked_by = absorbing_parameters(rows.J, c.Z, fit.free_parameters);
      for (std::size_t j = 0; j < c.parameters.size(); ++j) {
        CandidateParameter& cp = c.parameters[j];
        // one_step: the estimate as the straight line gives it; start: the admissible one (the
        // restricted test's, inside the bounds) where --add and the trial step begin.
        const Eigen::Index jj = static_cast<Eigen::Index>(j);
        cp.one_step = cp.neutral + (c.test.restricted ? c.test.gamma_unrestricted(jj) : c.test.gamma_one_step(jj));
        cp.start = std::clamp(cp.neutral + c.test.gamma_one_step(jj), cp.lower, cp.upper);
      }
    }

  }

  // Bonferroni family: every candidate that received a test.
  for (const auto& c : d.candidates)
    if (c.status == "ranked" || c.status == "confounded") ++d.family_size;
  for (auto& c : d.candidates) {
    if (c.status != "ranked" && c.status != "confounded") continue;
    c.p_bonferroni = bonferroni(c.test.p_value, d.family_size);
    c.significant = c.status == "ranked" && c.p_bonferroni < opt.alpha;
  }
  if (by_designs) require_confirmed_drops(d);  // design_test.hpp
  std::stable_sort(d.candidates.begin(), d.candidates.end(), [&](const Candidate& a, const Candidate& b) {
    if (status_order(a.status) != status_order(b.status)) return status_order(a.status) < status_order(b.status);
    // Through designs a candidate its confirmation did not bear out ranks after the significant.
    if (by_designs && a.significant != b.significant) return a.significant;
    if (a.status == "ranked") return a.test.delta_bic < b.test.delta_bic;
    if (a.status == "confounded") return a.test.p_value < b.test.p_value;
    return false;
  });
  // Through designs each candidate's joint fit has already gone the whole way: no straight line to
  // compare (encompassing, trials, tests against the best need the score test's Z).
  if (!by_designs) promote_encompassing(d.candidates, rows, so, opt.alpha);  // encompassing.hpp
  if (!by_designs && opt.trial_steps && batch_error.empty()) d.simulations += rank_by_trial_steps(d, job, fit, executor);
  int rank = 0;
  for (auto& c : d.candidates)
    if (c.status == "ranked") c.rank = ++rank;

  if (!by_designs) compare_with_best(d.candidates, rows, so, opt.alpha);  // encompassing.hpp
  mark_unsettled_orders(d);                                               // trial_step.hpp
  if (by_designs) settle_by_refits(d);                                    // design_test.hpp

  // Generic covariate tests against the fitted model. (What remains once an effect is added is
  // tested on the refit's own residuals by add_effect, not on a linearisation.)
  const Candidate* best = (!d.candidates.empty() && d.candidates.front().significant) ? &d.candidates.front() : nullptr;
  if (opt.generic_tests) d.generic = generic_covariate_tests(rows, M, so, opt.alpha);

  // Findings, most important first.
  auto& F = d.findings;
  F.push_back(fmt::format("baseline fit: weighted SS {:.4g} over {} tested rows ({} free parameters), RMS whitened "
                          "residual {:.3g}, chi2 p = {}",
                          d.rss, d.n_rows, d.n_free, d.rms, p_text(d.chi2_p_value)));
  F.insert(F.end(), d.trial_findings.begin(), d.trial_findings.end());
  if (best && !best->encompasses.empty()) {
    // Encompassing (the displaced one explains nothing beyond) or outweighing (less, but
    // significant: both may be missing); encompassing.hpp.
    const bool outweighs = best->p_encompassing[1] < opt.alpha;
    F.push_back(fmt::format("{} is first although {} has the lower delta BIC: {} explains a significant part of the "
                            "misfit beyond {} (p = {}), {} {} beyond {} (p = {}); {} (J test, Davidson & MacKinnon "
                            "1981)",
                            best->effect, best->encompasses, best->effect, best->encompasses,
                            p_text(best->p_encompassing[0]), best->encompasses,
                            outweighs ? "a weaker but significant part" : "nothing significant", best->effect,
                            p_text(best->p_encompassing[1]),
                            outweighs ? fmt::format("{} outweighs it: add {} first, and the data may lack both",
                                                    best->effect, best->effect)
                                      : fmt::format("{} encompasses it", best->effect)));
  }
  if (best) {
    F.push_back(fmt::format("{} explains the misfit best: predicted drop in weighted SS {:.4g} (LM = {:.4g}, p = {}, "
                            "Bonferroni p = {}), one-step estimate {}; refit with `tilth diagnose DIR --add {}`",
                            best->held_parameter ? best->effect + " (" + best->description + ")" : best->effect,
                            best->test.predicted_drop, best->test.LM, p_text(best->test.p_value),
                            p_text(best->p_bonferroni), one_step_text(*best, best->test.restricted), best->effect));
    for (std::size_t i = 1; i < d.candidates.size(); ++i)
      if (d.candidates[i].significant) {
        F.push_back(fmt::format("{} is also significant (Bonferroni p = {}, delta BIC {:.4g} vs {:.4g})",
                                d.candidates[i].effect, p_text(d.candidates[i].p_bonferroni), d.candidates[i].test.delta_bic,
                                best->test.delta_bic));
        const Candidate& c = d.candidates[i];
        if (c.indistinguishable_from_best)
          F.push_back(fmt::format("the data cannot tell {} from {}: neither explains a significant part of the misfit "
                                  "beyond the other (p = {} for {} beyond {}, p = {} the other way), so their order is "
                                  "not evidence; data the two act on differently (another test, or another covariate) "
                                  "would separate them, and `tilth diagnose DIR --add {} --add {}` refits both and "
                                  "compares what the refits reach",
                                  best->effect, c.effect, p_text(c.p_beyond_best), c.effect, best->effect,
                                  p_text(c.p_best_beyond), best->effect, c.effect));
        else if (!c.tested_against_best)
          continue;  // through designs: no linear comparison; --add best refits both (below)
        else if (c.p_beyond_best >= opt.alpha && c.order_unsettled)
          F.push_back(fmt::format(
              "{} explains nothing significant beyond {} on the straight line (p = {}), but the trials do not settle "
              "their order: {}'s run reached weighted SS {:.4g} against {}'s {:.4g}{}, while {}'s straight line missed "
              "what its run reached by {:.3g}: its law curves, and refitted it may still go past {}",
              c.effect, best->effect, p_text(c.p_beyond_best), best->effect, best->trial.weighted_ss, c.effect,
              c.trial.weighted_ss,
              c.trial.weighted_ss > best->trial.weighted_ss
                  ? fmt::format(", a gap of {:.3g}", c.trial.weighted_ss - best->trial.weighted_ss)
                  : std::string(" (already lower)"),
              c.effect, straight_line_miss(c), best->effect));
        else if (c.p_beyond_best >= opt.alpha)
          F.push_back(fmt::format("{} explains nothing significant beyond {} (p = {}), {} a significant part beyond "
                                  "it (p = {}): a runner-up that correlates with the same miss",
                                  c.effect, best->effect, p_text(c.p_beyond_best), best->effect,
                                  p_text(c.p_best_beyond)));
        else
          F.push_back(fmt::format("{} explains a significant part beyond {} too (p = {}): the data may lack both; "
                                  "`tilth diagnose DIR --add {} --add {}` refits each and compares what the refits reach",
                                  c.effect, best->effect, p_text(c.p_beyond_best), best->effect, c.effect));
      }
    if (d.refit_to_settle.size() > 1) {
      std::string others;
      for (std::size_t k = 1; k < d.refit_to_settle.size(); ++k)
        others += (others.empty() ? "" : ", ") + d.refit_to_settle[k];
      F.push_back(fmt::format("the order of {} against {} is not settled by these data and trials; `tilth diagnose DIR "
                              "--add best` refits each of them and keeps the one whose refit fits best",
                              best->effect, others));
    }
  } else {
    const bool any_held = std::any_of(d.candidates.begin(), d.candidates.end(), [](const Candidate& c) {
      return c.held_parameter && (c.status == "ranked" || c.status == "confounded");
    });
    F.push_back(fmt::format("no {} is significant at Bonferroni p < {} ({} tested)",
                            any_held ? "registered effect or held parameter" : "registered effect", opt.alpha,
                            d.family_size));
  }
  for (const auto& c : d.candidates)
    for (const auto& p : c.parameters)
      if (p.step_enlarged())
        F.push_back(fmt::format("{}: the difference at {} = {:.4g} (the registered step) was within its noise "
                                "(signal/noise energy {:.3g} < {}); measured again at {:.4g}",
                                c.effect, p.name, p.neutral + (p.step_rule == "backward" ? -1 : 1) * p.registered_step,
                                p.first_signal_to_noise, kMinSignalToNoise,
                                p.neutral + (p.step_rule == "backward" ? -1 : 1) * p.step));
  for (const auto& c : d.candidates) {
    for (const auto& p : c.parameters)
      if (p.other_side_measured)
        F.push_back(fmt::format("{}: the backward difference at {} = {:.4g} asked for {} above {:.4g}, the side it did "
                                "not measure; measured again at {:.4g}, and tested on that side",
                                c.effect, p.name, p.neutral - p.registered_step, p.name, p.neutral, p.neutral + p.step));
    if (c.test.restricted && (c.status == "ranked" || c.status == "confounded"))
      F.push_back(fmt::format("{}: its one-step estimate ({}) breaks {}; tested one-sided, inside them: LM {:.4g} "
                              "(unrestricted {:.4g}), predicted drop {:.4g} (unrestricted {:.4g})",
                              c.effect, one_step_text(c), join(c.test.binding, "; "), c.test.LM,
                              c.test.LM_unrestricted, c.test.predicted_drop, c.test.predicted_drop_unrestricted));
  }
  if (!d.step_enlargement_error.empty())
    F.push_back("the second batch of sensitivity runs (enlarged steps, other sides) failed (" + d.step_enlargement_error +
                "); those differences keep the registered step and side");
  for (const auto& f : d.reference_fallbacks)
    F.push_back("the sensitivity run at the fitted parameters failed at " + f +
                "; one-sided differences there use the fit's own prediction");
  int shown = 0;
  for (const auto& g : d.generic) {
    if (!g.significant || !g.best_for_covariate || shown >= 3) continue;
    ++shown;
    F.push_back(fmt::format("{}{} (p = {}, Bonferroni p = {})",
                            best ? "generic test: " : "no registered effect explains it: ", g.sentence,
                            p_text(g.test.p_value), p_text(g.p_bonferroni)));
  }
  for (const auto& c : d.candidates) {
    if (c.status == "confounded")
      F.push_back(fmt::format("{} is confounded with re-tuning (nu = {:.3g} < {}): its signature is mimicked by {}; "
                              "not ranked",
                              c.effect, c.test.nu, opt.nu_threshold,
                              c.mimicked_by.empty() ? std::string("the fitted parameters") : join(c.mimicked_by)));
    if (c.status == "untested") F.push_back(fmt::format("{} is untested: {}", c.effect, c.reason));
    if ((c.status == "ranked" || c.status == "confounded") && !c.reason.empty())
      F.push_back(fmt::format("{}: {}", c.effect, c.reason));
    if (c.status == "no_signature") F.push_back(fmt::format("{} cannot be tested here: {}", c.effect, c.reason));
  }
  if (d.n_series > 0)
    F.push_back(fmt::format("{} time series tested as steady-state means with batch-means errors ({} transient samples "
                            "shown, not tested)",
                            d.n_series, d.n_transient_points));
  d.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return d;
}

const Candidate& candidate(const Diagnosis& d, const std::string& effect) {
  for (const auto& c : d.candidates)
    if (c.effect == effect) return c;
  throw std::invalid_argument("the diagnosis has no candidate '" + effect + "'");
}

}  // namespace tilth::calibration
