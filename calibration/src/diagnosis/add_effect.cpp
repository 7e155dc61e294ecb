#include "tilth/calibration/diagnosis/add_effect.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <stdexcept>

#include <fmt/format.h>

#include "tilth/calibration/diagnosis/held_parameters.hpp"
#include "tilth/calibration/diagnosis/design_test.hpp"
#include "tilth/calibration/diagnosis/joint_job.hpp"
#include "tilth/calibration/diagnosis/refit_start.hpp"
#include "tilth/calibration/diagnosis/secant_prediction.hpp"
#include "tilth/calibration/effects/effect.hpp"
#include "tilth/calibration/fit/fit.hpp"

namespace tilth::calibration {

namespace {
ErrorSummary summarise(const FitResult& f) {
  ErrorSummary s;
  for (const auto& p : f.points) {
    if (!p.ok) continue;
    ++s.n;
    s.weighted_ss += p.residual * p.residual;
  }
  s.rms = s.n ? std::sqrt(s.weighted_ss / s.n) : 0.0;
  s.chi2_p_value = f.p_value;
  return s;
}

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json parameter_json(const FittedParameter& p) {
  return {{"name", p.name},   {"unit", p.unit},  {"value", num(p.value)}, {"start", num(p.start)},
          {"se", num(p.se)},  {"interval", {num(p.interval_lo), num(p.interval_hi)}},
          {"identified", p.identified}, {"at_bound", p.at_bound}};
}
}  // namespace

AddEffectResult add_effect(const Job& job, const FitResult& fit, const std::string& effect_name, Executor& executor,
                           const DiagnosisOptions& options) {
  register_builtin_effects();
  // Unknown, or a parameter not held with a range → std::invalid_argument (held_parameters.hpp).
  const Effect effect = resolve_candidate(job, fit, effect_name);
  std::vector<std::string> already;
  for (const auto& p : effect.parameters)
    if (std::find(fit.free_parameters.begin(), fit.free_parameters.end(), p.name) != fit.free_parameters.end())
      already.push_back(p.name);
  if (!already.empty()) {
    std::string names;
    for (const auto& n : already) names += (names.empty() ? "" : ", ") + n;
    throw std::invalid_argument("effect '" + effect_name + "' is already in the fit: its parameters (" + names +
                                ") are free; nothing to add");
  }

  const std::size_t sims0 = executor.simulations_run();
  DiagnosisOptions dopt = options;
  dopt.effects = {effect_name};
  dopt.generic_tests = false;
  const Diagnosis dg = diagnose(job, fit, executor, dopt);
  AddEffectResult out;
  out.effect = effect_name;
  out.candidate = candidate(dg, effect_name);
  const Candidate& c = out.candidate;
  if (c.status == "untested") throw std::runtime_error("cannot add effect '" + effect_name + "': " + c.reason);
  if (c.status == "no_signature") throw std::runtime_error("cannot add effect '" + effect_name + "': " + c.reason);

  // The refit job: one joint stage, everything that was free plus the effect's parameters.
  const ParameterMap theta = fit.values();
  std::vector<double> effect_starts;
  for (std::size_t j = 0; j < effect.parameters.size(); ++j) {
    const auto it = theta.find(effect.parameters[j].name);
    effect_starts.push_back(c.status == "in_model" && it != theta.end() ? it->second : c.parameters[j].start);
  }
  out.job = joint_job(job, fit, effect, effect_starts);
  out.rows_ss_before = dg.rss;
  out.rows_n = dg.n_rows;
  out.sigma_known = dg.sigma_known;
  out.predicted_drop = c.test.predicted_drop;
  if (dg.method == "designs") {
    // The refit IS the design test's emulator fit (design_test.hpp): the same joint job on the same
    // design, so the run store serves its runs and the confirmation is the DEM's word on it. No
    // start is chosen (the design spans the box) and no straight line is extrapolated.
    out.job.optimiser = design_test_optimiser(job);
    out.start.values = out.job.parameters.start_values();
    out.start.chosen = "design";
    out.secant_note = "tested through designs: the predicted drop is the emulator fit's, not a straight line's";
  } else {
    std::vector<ParameterSpec> specs = out.job.parameters.specs();
    out.start = choose_refit_start(out.job, fit, dg, c, executor);  // refit_start.hpp: why
    if (out.start.chosen != "one_step") {
      for (auto& s : specs)
        if (s.free()) s.start = out.start.values.at(s.name);
      out.job.parameters = ParameterSpace(specs);
    }
    const SecantPrediction secant = secant_prediction(dg, c, fit, out.start.one_step_predictions);
    out.predicted_drop_secant = secant.available ? secant.predicted_drop : std::nan("");
    out.secant_note = !secant.available ? secant.reason
                      : secant.rows_kept > 0
                          ? fmt::format("{} of the {} tested rows kept the small step's signature: the one-step run "
                                        "failed there (first: {})",
                                        secant.rows_kept, dg.rows.r.size(), secant.first_failure)
                          : std::string();
  }
  Job refit_job = out.job;
  FitResult refit = run_fit(refit_job, executor);
  out.simulations = executor.simulations_run() - sims0;
  adopt_refit(out, std::move(refit_job), std::move(refit), fit, options);
  return out;
}

void adopt_refit(AddEffectResult& out, Job job, FitResult refit, const FitResult& fit, const DiagnosisOptions& options) {
  const std::string& effect_name = out.effect;
  out.job = std::move(job);
  out.fit = std::move(refit);
  out.before = summarise(fit);
  out.after = summarise(out.fit);
  const TestedRows after_rows = build_tested_rows(out.fit, options.aggregation);  // the drop's rows, and the generic tests'
  out.rows_ss_after = after_rows.r.squaredNorm();
  out.rows_n_after = static_cast<int>(after_rows.r.size());
  out.actual_drop = out.rows_ss_before - out.rows_ss_after;
  out.drop_ratio = out.predicted_drop > 0.0 ? out.actual_drop / out.predicted_drop : 0.0;
  out.drop_ratio_secant = out.predicted_drop_secant > 0.0 ? out.actual_drop / out.predicted_drop_secant : std::nan("");
  out.effect_parameters.clear();
  // The candidate's parameters are the effect's, in its order (diagnose builds them so).
  for (const auto& p : out.candidate.parameters) out.effect_parameters.push_back(out.fit.parameter(p.name));
  out.stretched = stretched_parameters(out.candidate.parameters, out.fit);
  out.alternative.clear();
  {
    ScoreTestOptions so;
    so.sigma2 = out.sigma_known ? 1.0 : std::max(after_rows.r.squaredNorm() / after_rows.r.size(), 1e-300);
    so.nu_threshold = options.nu_threshold;
    out.generic_after = generic_covariate_tests(after_rows, ResidualProjector(after_rows.J), so, options.alpha);
  }
  out.findings.clear();
  out.findings.push_back(fmt::format("adding {}: weighted SS {:.4g} -> {:.4g}, RMS whitened residual {:.3g} -> {:.3g}; "
                                     "actual drop {:.4g} vs predicted {:.4g} (ratio {:.3g})",
                                     effect_name, out.before.weighted_ss, out.after.weighted_ss, out.before.rms,
                                     out.after.rms, out.actual_drop, out.predicted_drop, out.drop_ratio));
  if (std::isfinite(out.predicted_drop_secant) && !(out.predicted_drop_secant > 0.0))
    out.findings.push_back(fmt::format(
        "through the run at the one-step start (a secant instead of the small step's straight line; "
        "secant_prediction.hpp) the score test predicts no drop: that run's change of the tested rows does not point "
        "along the residual inside the effect's admissible side (a chaotic draw, or a law that turns back before the "
        "one-step estimate), so there is no ratio against it; the refit's actual drop is {:.4g}{}",
        out.actual_drop, out.secant_note.empty() ? "" : "; " + out.secant_note));
  else if (std::isfinite(out.predicted_drop_secant))
    out.findings.push_back(fmt::format(
        "through the run at the one-step start (the score test with its signature put through that run, a secant "
        "instead of the small step's straight line; secant_prediction.hpp) the predicted drop is {:.4g} (actual "
        "against it: ratio {:.3g}){}",
        out.predicted_drop_secant, out.drop_ratio_secant, out.secant_note.empty() ? "" : "; " + out.secant_note));
  else if (!out.secant_note.empty())
    out.findings.push_back("no secant prediction: " + out.secant_note);
  if (!out.start.finding.empty()) out.findings.push_back(out.start.finding);
  if (out.rows_weigh_differently())
    out.findings.push_back(fmt::format(
        "on the {} tested rows the diagnosis weighs (series aggregated, probed scatter where measured), where the drop "
        "is counted: weighted SS {:.4g} -> {:.4g}, RMS whitened residual {:.3g} -> {:.3g}",
        out.rows_n, out.rows_ss_before, out.rows_ss_after, out.rows_rms_before(),
        out.rows_rms_after()));
  if (out.refit_worse_than_baseline())
    out.findings.push_back(fmt::format(
        "the refit ended worse than the baseline (weighted SS {:.4g} > {:.4g}): with {} at its neutral value the model "
        "is the baseline, so the optimiser failed here, not the effect (a chaotic objective, too small a budget, or a "
        "start past a non-linearity); do not read the values below as a fit: rerun with a larger max_evaluations or "
        "a global method",
        out.rows_ss_after, out.rows_ss_before, effect_name));
  for (const auto& p : out.effect_parameters)
    out.findings.push_back(fmt::format("{} = {:.4g} {} (95% interval [{:.4g}, {:.4g}]{})", p.name, p.value, p.unit,
                                       p.interval_lo, p.interval_hi, p.identified ? "" : ", not identified"));
  if (!out.stretched.empty()) out.findings.push_back(stretched_sentence(out.stretched));
  for (const auto& w : out.fit.identifiability.widened_steps)
    out.findings.push_back("refit: " + describe_widened_step(w) + ", where its interval comes from");
  // A held parameter is freed, not switched on.
  const std::string with = "with " + effect_name + (out.candidate.held_parameter ? " freed" : " on");
  int shown = 0;
  for (const auto& g : out.generic_after) {
    if (!g.significant || !g.best_for_covariate || shown >= 3) continue;
    ++shown;
    out.findings.push_back(fmt::format("{}, still: {} (p = {:.3g}, Bonferroni p = {:.3g}): something else is missing",
                                       with, g.sentence, g.test.p_value, g.p_bonferroni));
  }
  if (shown == 0) out.findings.push_back(with + ", no generic covariate test is significant");
  out.before_parameters.clear();
  out.after_parameters.clear();
  for (const auto& n : fit.free_parameters) {
    out.before_parameters.push_back(fit.parameter(n));
    out.after_parameters.push_back(out.fit.parameter(n));
  }
}

void note_alternative(AddEffectResult& r, const Diagnosis& diagnosis) {
  if (r.stretched.empty() || !r.alternative.empty()) return;
  const Candidate* runner_up = significant_runner_up(diagnosis, r.effect);
  if (!runner_up) return;
  r.alternative = runner_up->effect;
  // The plain sentence adopt_refit wrote gives way to the one naming the alternative.
  const std::string plain = stretched_sentence(r.stretched);
  const std::string with = alternative_sentence(r.stretched, *runner_up);
  const auto it = std::find(r.findings.begin(), r.findings.end(), plain);
  if (it != r.findings.end()) *it = with;
  else r.findings.push_back(with);
}

nlohmann::json before_after_json(const AddEffectResult& r, const FitResult& before) {
  nlohmann::json j;
  j["format"] = "tilth.before_after/1";
  j["effect"] = r.effect;
  auto err = [](const ErrorSummary& e) {
    return nlohmann::json{{"n", e.n}, {"weighted_ss", num(e.weighted_ss)}, {"rms_whitened_residual", num(e.rms)},
                          {"chi2_p_value", num(e.chi2_p_value)}};
  };
  // The report writer's before_after block: both fits whole, and the drops at top level.
  j["labels"] = {"baseline", "with " + r.effect};
  j["before"] = fit_result_to_json(before);
  j["after"] = fit_result_to_json(r.fit);
  j["predicted_drop"] = num(r.predicted_drop);
  j["actual_drop"] = num(r.actual_drop);
  j["error_before"] = err(r.before);
  j["error_after"] = err(r.after);
  j["refit_worse_than_baseline"] = r.refit_worse_than_baseline();
  j["predicted_drop_secant"] = num(r.predicted_drop_secant);
  j["drop"] = {{"predicted", num(r.predicted_drop)},
               {"actual", num(r.actual_drop)},
               {"ratio", num(r.drop_ratio)},
               {"predicted_secant", num(r.predicted_drop_secant)},
               {"ratio_secant", num(r.drop_ratio_secant)},
               {"secant_note", r.secant_note},
               {"rows_weighted_ss_before", num(r.rows_ss_before)},
               {"rows_weighted_ss_after", num(r.rows_ss_after)},
               {"rows_n", r.rows_n},
               {"rows_n_after", r.rows_n_after},
               {"rows_rms_before", num(r.rows_rms_before())},
               {"rows_rms_after", num(r.rows_rms_after())}};
  nlohmann::json start = nlohmann::json::object();
  for (const auto& p : r.candidate.parameters) start[p.name] = {{"one_step", num(p.one_step)}, {"start", num(p.start)}};
  j["one_step"] = start;
  j["refit_start"] = {{"chosen", r.start.chosen},
                      {"objective_one_step", num(r.start.objective_one_step)},
                      {"objective_joint_step", num(r.start.objective_joint_step)},
                      {"objective_baseline", num(r.start.objective_baseline)},
                      {"one_step_failed_runs", r.start.one_step_failed_runs}};
  j["score_test"] = {{"LM", num(r.candidate.test.LM)}, {"p_value", num(r.candidate.test.p_value)},
                     {"nu", num(r.candidate.test.nu)}};
  j["effect_parameters"] = nlohmann::json::array();
  for (const auto& p : r.effect_parameters) {
    nlohmann::json e = parameter_json(p);
    e["stretched_to_limit"] = std::any_of(r.stretched.begin(), r.stretched.end(),
                                          [&](const StretchedParameter& s) { return s.name == p.name; });
    j["effect_parameters"].push_back(e);
  }
  j["stretched_to_limit"] = nlohmann::json::array();
  for (const auto& s : r.stretched)
    j["stretched_to_limit"].push_back({{"name", s.name}, {"bound", s.bound}, {"value", num(s.value)}, {"limit", num(s.limit)}});
  j["alternative"] = r.alternative.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.alternative);
  j["parameters"] = nlohmann::json::array();
  for (std::size_t i = 0; i < r.before_parameters.size(); ++i)
    j["parameters"].push_back({{"name", r.before_parameters[i].name},
                               {"before", parameter_json(r.before_parameters[i])},
                               {"after", parameter_json(r.after_parameters[i])}});
  nlohmann::json pts = nlohmann::json::array();
  for (std::size_t i = 0; i < before.points.size() && i < r.fit.points.size(); ++i) {
    const auto& b = before.points[i];
    const auto& a = r.fit.points[i];
    pts.push_back({{"dataset", b.dataset}, {"label", b.label}, {"observable", b.observable},
                   {"covariates", b.covariates}, {"series_axis", b.series_axis}, {"measured", num(b.measured)},
                   {"sigma", num(b.sigma)}, {"prediction_before", num(b.prediction)},
                   {"prediction_after", num(a.prediction)}, {"residual_before", num(b.residual)},
                   {"residual_after", num(a.residual)}});
  }
  j["points"] = pts;
  j["generic_tests_after"] = generic_tests_json(r.generic_after);
  j["findings"] = r.findings;
  j["simulations"] = r.simulations;
  return j;
}

AddedComparison compare_added_effects(const std::vector<AddEffectResult>& results) {
  AddedComparison c;
  for (const auto& r : results) {
    const double n = std::max(1, r.rows_n), q = static_cast<double>(r.effect_parameters.size());
    const double fit_term = r.sigma_known ? r.rows_ss_after - r.rows_ss_before
                                          : n * std::log(std::max(r.rows_ss_after, 1e-300) / std::max(r.rows_ss_before, 1e-300));
    c.delta_bic.push_back(fit_term + q * std::log(n));
    c.order.push_back(c.order.size());
  }
  std::stable_sort(c.order.begin(), c.order.end(), [&](std::size_t a, std::size_t b) {
    const bool wa = results[a].refit_worse_than_baseline(), wb = results[b].refit_worse_than_baseline();
    if (wa != wb) return wb;  // a failed refit is never best
    return c.delta_bic[a] < c.delta_bic[b];
  });
  std::vector<bool> stretched, failed;
  for (const auto& r : results) {
    stretched.push_back(!r.stretched.empty());
    failed.push_back(r.refit_worse_than_baseline());
  }
  const std::size_t lowest = c.order.empty() ? 0 : c.order.front();
  bool moved = prefer_unstretched(c.order, c.delta_bic, stretched, failed) < results.size();
  // Through designs each refit is its candidate's emulator fit, its weighted SS that of a
  // confirmation on a few fresh specimens. A lower confirmed SS overturns the diagnosis's order
  // (results[0] is its first: the likelihood ratio over the whole design) only beyond the scatter
  // of those confirmations (confirmed_drop, the gate the diagnosis applies to each drop).
  // Measured on the reduced reproduction's emulator plan: confirmed SS 4.33 with rolling
  // resistance against 5.51 with the planted damping line, whose emulator drop was 51.6 against 20.2.
  std::string within_scatter;
  const bool by_designs = !results.empty() && std::all_of(results.begin(), results.end(), [](const AddEffectResult& r) {
    return r.start.chosen == "design";
  });
  if (by_designs && !moved && c.order.size() >= 2 && c.order.front() != 0 && !failed[0]) {
    const std::size_t lower = c.order.front();
    const ConfirmedDrop d = confirmed_drop(results[0].fit, results[lower].fit);
    if (!(d.drop > kConfirmZ * d.sd)) {
      c.order.erase(std::find(c.order.begin(), c.order.end(), std::size_t{0}));
      c.order.insert(c.order.begin(), 0);
      within_scatter = fmt::format(
          "refitted, {}'s confirmation ends lower than {}'s (weighted SS {:.4g} against {:.4g}), by {:.3g}, within "
          "{:.3g} times the {:.3g} scatter of the two confirmations, so the DEM does not tell them apart and {}, first "
          "through the designs (its emulator fit's drop {:.4g} against {:.4g}), is kept",
          results[lower].effect, results[0].effect, results[lower].rows_ss_after, results[0].rows_ss_after, d.drop,
          kConfirmZ, d.sd, results[0].effect, results[0].predicted_drop, results[lower].predicted_drop);
    }
  }
  c.markdown = "| effect | parameters | weighted SS after (tested rows) | RMS after | actual drop | predicted drop | "
               "ΔBIC of the refit | |\n|---|---|---|---|---|---|---|---|\n";
  for (std::size_t k = 0; k < c.order.size(); ++k) {
    const AddEffectResult& r = results[c.order[k]];
    std::string params;
    for (const auto& p : r.effect_parameters)
      params += fmt::format("{}{} = {:.4g} [{:.4g}, {:.4g}]", params.empty() ? "" : "; ", p.name, p.value, p.interval_lo,
                            p.interval_hi);
    c.markdown += fmt::format("| {} | {} | {:.4g} | {:.3g} | {:.4g} | {:.4g} | {:.4g} | {} |\n", r.effect, params,
                              r.rows_ss_after, r.rows_rms_after(), r.actual_drop, r.predicted_drop,
                              c.delta_bic[c.order[k]],
                              r.refit_worse_than_baseline() ? "refit failed (worse than the baseline)"
                              : k == 0                        ? "best"
                              : r.stretched.empty()           ? ""
                                                              : "stretched to its limit");
  }
  if (!within_scatter.empty()) {
    c.finding = within_scatter;
  } else if (moved) {
    const AddEffectResult& best = results[c.order[0]];
    const AddEffectResult& low = results[lowest];
    c.finding = fmt::format(
        "refitted, {} has the lower ΔBIC ({:.4g} against {:.4g} with {}), but {}; the two are within {} of each "
        "other (a near tie), so {} is kept: its refit does not end on a bound (weighted SS on the tested rows {:.4g}, "
        "RMS {:.3g})",
        low.effect, c.delta_bic[lowest], c.delta_bic[c.order[0]], best.effect, stretched_sentence(low.stretched),
        kNearTieBic, best.effect, best.rows_ss_after, best.rows_rms_after());
  } else if (c.order.size() >= 2) {
    const AddEffectResult& best = results[c.order[0]];
    const AddEffectResult& next = results[c.order[1]];
    c.finding = fmt::format(
        "refitted, {} fits best: weighted SS on the tested rows {:.4g} (RMS {:.3g}) against {:.4g} (RMS {:.3g}) with {}; "
        "ΔBIC {:.4g} against {:.4g}{}",
        best.effect, best.rows_ss_after, best.rows_rms_after(), next.rows_ss_after,
        next.rows_rms_after(), next.effect, c.delta_bic[c.order[0]], c.delta_bic[c.order[1]],
        best.predicted_drop < next.predicted_drop
            ? fmt::format(" (the score test had predicted the larger drop for {}: {:.4g} against {:.4g}; {}'s "
                          "response is not linear in its parameters)",
                          next.effect, next.predicted_drop, best.predicted_drop, best.effect)
            : "");
  } else if (c.order.size() == 1) {
    c.finding = fmt::format("refitted with {}: ΔBIC {:.4g}", results[0].effect, c.delta_bic[0]);
  }
  return c;
}

std::string before_after_markdown(const AddEffectResult& r) {
  std::string s = fmt::format("# Adding {}\n\n", r.effect);
  for (const auto& f : r.findings) s += "- " + f + "\n";
  s += "\n";
  s += "| | before | after |\n|---|---|---|\n";
  s += fmt::format("| weighted SS | {:.4g} | {:.4g} |\n", r.before.weighted_ss, r.after.weighted_ss);
  s += fmt::format("| RMS whitened residual | {:.3g} | {:.3g} |\n", r.before.rms, r.after.rms);
  s += fmt::format("| chi2 p-value | {:.3g} | {:.3g} |\n", r.before.chi2_p_value, r.after.chi2_p_value);
  if (r.rows_weigh_differently()) {
    s += fmt::format("| weighted SS, the diagnosis' {} tested rows | {:.4g} | {:.4g} |\n", r.rows_n, r.rows_ss_before,
                     r.rows_ss_after);
    s += fmt::format("| RMS whitened residual, tested rows | {:.3g} | {:.3g} |\n", r.rows_rms_before(),
                     r.rows_rms_after());
  }
  s += "\n";
  s += fmt::format("Drop in weighted SS: actual {:.4g}, predicted by the score test {:.4g} (ratio {:.3g})", r.actual_drop,
                   r.predicted_drop, r.drop_ratio);
  if (std::isfinite(r.predicted_drop_secant) && r.predicted_drop_secant > 0.0)
    s += fmt::format(", by its secant through the one-step start's run {:.4g} (ratio {:.3g})", r.predicted_drop_secant,
                     r.drop_ratio_secant);
  else if (std::isfinite(r.predicted_drop_secant))
    s += ", none by its secant through the one-step start's run (that run's change does not point along the residual)";
  s += ".\n\n";
  s += "| parameter | one-step start | fitted | 95% interval |\n|---|---|---|---|\n";
  for (std::size_t i = 0; i < r.effect_parameters.size(); ++i) {
    const auto& p = r.effect_parameters[i];
    const bool on_bound = std::any_of(r.stretched.begin(), r.stretched.end(),
                                      [&](const StretchedParameter& x) { return x.name == p.name; });
    s += fmt::format("| {} [{}] | {:.4g} | {:.4g} | [{:.4g}, {:.4g}]{}{} |\n", p.name, p.unit, r.candidate.parameters[i].start,
                     p.value, p.interval_lo, p.interval_hi, p.identified ? "" : " (not identified)",
                     on_bound ? " (stretched to its limit)" : "");
  }
  s += "\n| re-tuned parameter | before | after | 95% interval after |\n|---|---|---|---|\n";
  for (std::size_t i = 0; i < r.before_parameters.size(); ++i)
    s += fmt::format("| {} | {:.5g} | {:.5g} | [{:.4g}, {:.4g}] |\n", r.before_parameters[i].name,
                     r.before_parameters[i].value, r.after_parameters[i].value, r.after_parameters[i].interval_lo,
                     r.after_parameters[i].interval_hi);
  if (!r.generic_after.empty()) {
    s += "\n## Generic covariate tests after the refit\n\n";
    s += generic_tests_table(r.generic_after, 20);
  }
  s += fmt::format("\n{} simulations (sensitivities and refit).\n", r.simulations);
  return s;
}

std::string add_directory_name(const std::string& effect) {
  std::string name = "add_" + effect;
  std::replace(name.begin(), name.end(), ':', '_');
  return name;
}

std::string write_add_effect(const std::string& dir, const AddEffectResult& r, const FitResult& before) {
  const std::string sub = (std::filesystem::path(dir) / add_directory_name(r.effect)).string();
  std::filesystem::create_directories(sub);
  write_fit_directory(sub, r.job, r.fit);
  const std::string text = before_after_json(r, before).dump(2) + "\n";
  write_file_atomically(sub + "/before_after.json", text);
  write_file_atomically(sub + "/before_after.md", before_after_markdown(r));
  // Also beside the original fit, where the report writer merges it into DIR/report.*.
  write_file_atomically((std::filesystem::path(dir) / "before_after.json").string(), text);
  return sub;
}

}  // namespace tilth::calibration
