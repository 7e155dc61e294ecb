// diagnosis.json, diagnosis.md and the ranking printed by `tilth diagnose`.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include <fmt/format.h>

#include "tilth/calibration/diagnosis/diagnosis.hpp"
#include "tilth/calibration/diagnosis/trial_step.hpp"

namespace tilth::calibration {

namespace {
nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// The one-sided test's unrestricted values, when the estimate left the admissible region (else null).
nlohmann::json restricted_json(const ScoreTest& t) {
  if (!t.restricted) return nullptr;
  nlohmann::json g = nlohmann::json::array();
  for (Eigen::Index i = 0; i < t.gamma_unrestricted.size(); ++i) g.push_back(num(t.gamma_unrestricted(i)));
  return {{"binding", t.binding},
          {"LM_unrestricted", num(t.LM_unrestricted)},
          {"predicted_drop_unrestricted", num(t.predicted_drop_unrestricted)},
          {"gamma_unrestricted", g}};
}

nlohmann::json test_json(const ScoreTest& t) {
  nlohmann::json g = nlohmann::json::array();
  for (Eigen::Index i = 0; i < t.gamma_one_step.size(); ++i) g.push_back(num(t.gamma_one_step(i)));
  return {{"q", t.q},
          {"q_effective", t.q_effective},
          {"LM", num(t.LM)},
          {"LM_exact", num(t.LM_exact)},
          {"sensitivity_noise", num(t.sensitivity_noise)},
          {"reliability", num(t.reliability)},
          {"p_value", num(t.p_value)},
          {"F", num(t.F)},
          {"p_value_F", num(t.p_value_F)},
          {"predicted_drop", num(t.predicted_drop)},
          {"gamma_one_step", g},
          {"nu", num(t.nu)},
          {"nu_min", num(t.nu_min)},
          {"confounded", t.confounded},
          {"delta_aic", num(t.delta_aic)},
          {"delta_bic", num(t.delta_bic)},
          {"restricted", restricted_json(t)},
          {"chi_bar_weights", t.chi_bar_weights}};
}

// The candidate's name as the tables show it: a held parameter with its marker.
std::string candidate_label(const Candidate& c) {
  return c.held_parameter ? c.effect + " (" + c.description + ")" : c.effect;
}

}  // namespace

nlohmann::json generic_tests_json(const std::vector<GenericTest>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& g : v) {
    nlohmann::json j = {{"observable", g.observable}, {"covariate", g.covariate}, {"shape", g.shape},
                        {"n_rows", g.n_rows},         {"test", test_json(g.test)}, {"LM", num(g.test.LM)},
                        {"p_value", num(g.test.p_value)}, {"p_bonferroni", num(g.p_bonferroni)},
                        {"significant", g.significant}, {"best_for_covariate", g.best_for_covariate},
                        {"sentence", g.sentence}};
    if (g.shape == "step") j["step_at"] = g.step_at;
    a.push_back(j);
  }
  return a;
}

namespace {
std::string fmt_p(double p) { return p < 1e-300 ? std::string("<1e-300") : fmt::format("{:.3g}", p); }
}  // namespace

std::string generic_tests_table(const std::vector<GenericTest>& v, std::size_t limit) {
  std::string s = "| observable | covariate | shape | LM | p | Bonferroni p | significant | reading |\n"
                  "|---|---|---|---|---|---|---|---|\n";
  std::size_t k = 0;
  for (const auto& g : v) {
    if (!g.best_for_covariate) continue;
    if (++k > limit) break;
    s += fmt::format("| {} | {} | {} | {:.4g} | {} | {} | {} | {} |\n", g.observable, g.covariate.empty() ? "-" : g.covariate,
                     g.shape, g.test.LM, fmt_p(g.test.p_value), fmt_p(g.p_bonferroni), g.significant ? "yes" : "no",
                     g.sentence);
  }
  return s;
}

nlohmann::json diagnosis_to_json(const Diagnosis& d) {
  nlohmann::json j;
  j["format"] = "tilth.diagnosis/1";
  j["method"] = d.method;
  j["job_name"] = d.job_name;
  j["fit"] = {{"n_points", d.n_points},
              {"n_rows", d.n_rows},
              {"n_series", d.n_series},
              {"n_transient_points", d.n_transient_points},
              {"n_failed_points", d.n_failed_points},
              {"free_parameters", d.free_parameters},
              {"rank_J", d.rank_J},
              {"weighted_ss", num(d.rss)},
              {"rms_whitened_residual", num(d.rms)},
              {"chi2_p_value", num(d.chi2_p_value)},
              {"sigma2", num(d.sigma2)},
              {"sigma_known", d.sigma_known}};
  j["rules"] = {{"alpha", d.options.alpha},
                {"multiple_testing", "Bonferroni over every candidate tested (registered effects and held parameters); generic "
                                     "tests a separate family"},
                {"family_size", d.family_size},
                {"nu_threshold", d.options.nu_threshold},
                {"ranking", "predicted delta BIC = -LM + q ln n (most negative first); two or more significant "
                            "candidates then by min(predicted, realised delta BIC), realised at a run at each one's joint "
                            "linearised step"},
                {"trial_steps", d.options.trial_steps},
                {"trial_reranked", d.trial_reranked},
                {"refit_to_settle", d.refit_to_settle},
                {"steady_fraction", d.options.aggregation.steady_fraction},
                {"max_batches", d.options.aggregation.max_batches}};
  nlohmann::json cands = nlohmann::json::array();
  for (const auto& c : d.candidates) {
    nlohmann::json ps = nlohmann::json::array();
    for (const auto& p : c.parameters)
      ps.push_back({{"name", p.name}, {"unit", p.unit}, {"lower", p.lower}, {"upper", p.upper},
                    {"neutral", p.neutral}, {"step", p.step}, {"registered_step", p.registered_step},
                    {"step_enlarged", p.step_enlarged()},
                    {"first_signal_to_noise", p.step_enlarged() ? num(p.first_signal_to_noise) : nlohmann::json()},
                    {"step_rule", p.step_rule}, {"other_side_measured", p.other_side_measured},
                    {"one_step", num(p.one_step)}, {"start", num(p.start)}});
    nlohmann::json cj = {{"effect", c.effect},       {"status", c.status},     {"reason", c.reason},
                         {"rank", c.rank},           {"significant", c.significant},
                         {"p_bonferroni", num(c.p_bonferroni)},                {"evaluations", c.evaluations},
                         {"description", c.description}, {"citation", c.citation}, {"covariates", c.covariates},
                         {"parameters", ps},         {"mimicked_by", c.mimicked_by}};
    cj["kind"] = c.held_parameter ? "held_parameter" : "effect";
    if (c.held_parameter && !c.parameters.empty())
      cj["held"] = {{"parameter", c.parameters.front().name},
                    {"value", num(c.parameters.front().neutral)},
                    {"range", {num(c.parameters.front().lower), num(c.parameters.front().upper)}},
                    {"marker", c.description}};
    if (!c.encompasses.empty())
      cj["encompasses"] = {{"effect", c.encompasses},
                           {"p_beyond_it", num(c.p_encompassing[0])},
                           {"p_it_beyond", num(c.p_encompassing[1])}};
    if (c.trial.run)
      cj["trial"] = {{"point", c.trial.point},
                     {"weighted_ss", num(c.trial.weighted_ss)},
                     {"predicted_weighted_ss", num(d.rss - c.test.predicted_drop)},
                     {"delta_bic", num(c.trial.delta_bic)},
                     {"rows_compared", c.trial.rows_compared},
                     {"baseline_ss_compared", num(c.trial.baseline_ss)},
                     {"ranking_delta_bic", num(ranking_delta_bic(c))},
                     {"predicted_weighted_ss_compared", num(c.trial.predicted_ss)},
                     {"straight_line_miss", num(straight_line_miss(c))},
                     {"secant_predicted_drop", num(c.trial.secant_drop)},
                     {"secant_delta_bic", num(c.trial.secant_delta_bic)},
                     {"order_unsettled", c.order_unsettled}};
    if (!c.design.is_null()) cj["design"] = c.design;
    if (c.tested_against_best)
      cj["against_best"] = {{"p_beyond_best", num(c.p_beyond_best)},
                            {"p_best_beyond", num(c.p_best_beyond)},
                            {"indistinguishable", c.indistinguishable_from_best}};
    if (c.status == "ranked" || c.status == "confounded") {
      cj["test"] = test_json(c.test);
      // Flat copies of the main numbers, for table renderers (report_writer.hpp).
      for (const char* k : {"LM", "p_value", "predicted_drop", "nu", "delta_aic", "delta_bic", "F", "p_value_F", "sensitivity_noise"})
        cj[k] = cj["test"][k];
    }
    cands.push_back(cj);
  }
  j["candidates"] = cands;
  j["generic"] = generic_tests_json(d.generic);
  nlohmann::json res = nlohmann::json::array();
  for (const auto& r : d.residuals)
    res.push_back({{"dataset", r.dataset}, {"observable", r.observable}, {"label", r.label},
                   {"series_axis", r.series_axis}, {"covariates", r.covariates}, {"measured", num(r.measured)},
                   {"prediction", num(r.prediction)}, {"sigma", num(r.sigma)}, {"residual", num(r.residual)},
                   {"ok", r.ok}, {"tested", r.tested}});
  j["residuals"] = res;
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index k = 0; k < static_cast<Eigen::Index>(d.rows.rows.size()); ++k) {
    const auto& row = d.rows.rows[static_cast<std::size_t>(k)];
    rows.push_back({{"dataset", row.dataset}, {"observable", row.observable}, {"label", row.label},
                    {"covariates", row.covariates}, {"series_axis", row.series_axis},
                    {"members", row.members.size()}, {"scale", num(row.scale)}, {"residual", num(d.rows.r(k))}});
  }
  j["tested_rows"] = rows;
  j["findings"] = d.findings;
  j["cost"] = {{"simulations", d.simulations}, {"requests", d.requests}, {"wall_s", d.wall_s}, {"sensitivity_seed", d.sensitivity_seed}};
  return j;
}

std::string diagnosis_summary_text(const Diagnosis& d) {
  std::string s = fmt::format("diagnosis of '{}': {} rows, weighted SS {:.4g}, RMS {:.3g} (chi2 p = {})\n", d.job_name,
                              d.n_rows, d.rss, d.rms, fmt_p(d.chi2_p_value));
  if (d.method == "designs")
    s += "candidates tested through designs: each one's joint fit on the emulator, LM = its likelihood-ratio statistic\n";
  s += fmt::format("{:<4} {:<20} {:<12} {:>10} {:>10} {:>10} {:>12} {:>8} {:>10} {:>11}\n", "rank", "effect", "status", "LM",
                   "p", "p_bonf", "pred. drop", "nu", "dBIC", "trial dBIC");
  for (const auto& c : d.candidates) {
    if (c.status == "ranked" || c.status == "confounded")
      s += fmt::format("{:<4} {:<20} {:<12} {:>10.4g} {:>10} {:>10} {:>12.4g} {:>8.3g} {:>10.4g} {:>11}\n",
                       c.rank ? std::to_string(c.rank) : "-", c.effect, c.status, c.test.LM, fmt_p(c.test.p_value),
                       fmt_p(c.p_bonferroni), c.test.predicted_drop, c.test.nu, c.test.delta_bic,
                       c.trial.run ? fmt::format("{:.4g}", c.trial.delta_bic) : std::string("-"));
    else
      s += fmt::format("{:<4} {:<20} {:<12} {}\n", "-", c.effect, c.status, c.reason);
  }
  for (const auto& c : d.candidates)
    if (c.held_parameter) s += fmt::format("     {}: {}\n", c.effect, c.description);
  for (const auto& f : d.findings) s += "- " + f + "\n";
  return s;
}

std::string diagnosis_markdown(const Diagnosis& d) {
  std::string s = fmt::format("# Diagnosis: {}\n\n", d.job_name);
  s += fmt::format("{} points ({} rows tested; {} series as steady-state means), {} free parameters ({}), rank of J {}.\n"
                   "Weighted SS {:.4g}, RMS whitened residual {:.3g}, chi2 p-value {}. sigma^2 = {:.4g} ({}).\n\n",
                   d.n_points, d.n_rows, d.n_series, d.n_free,
                   [&] { std::string x; for (const auto& n : d.free_parameters) x += (x.empty() ? "" : ", ") + n; return x; }(),
                   d.rank_J, d.rss, d.rms, fmt_p(d.chi2_p_value), d.sigma2,
                   d.sigma_known ? "stated sigma taken as absolute" : "estimated from the residuals");
  if (d.method == "designs")
    s += "Candidates tested through designs: each candidate's joint fit on the emulator path (a design of runs over "
         "the fit's free parameters and the candidate's, Gaussian-process emulators, a confirmation run), and the "
         "likelihood-ratio statistic against the candidate at neutral on the same emulator (column LM); the "
         "predicted drop is the emulator's chi2 at neutral less at the joint mode.\n\n";
  s += "## Findings\n\n";
  for (const auto& f : d.findings) s += "- " + f + "\n";
  s += fmt::format("\n## Candidate effects\n\nSignificance: Bonferroni-adjusted p < {} over {} tested candidates; "
                   "confounded when nu < {}; ranked by predicted delta BIC; two or more significant ones then by the "
                   "better of the secant's predicted and the realised delta BIC (trial: a run at the linearised step; the "
                   "secant: the score test with the signature put through that run).\n\n",
                   d.options.alpha, d.family_size, d.options.nu_threshold);
  if (std::any_of(d.candidates.begin(), d.candidates.end(), [](const Candidate& c) { return c.held_parameter; }))
    s += "Candidates named held:NAME are parameters the job holds fixed with a stated range, tested like the "
         "registered effects and in the same family (`--add held:NAME` frees one in its range).\n\n";
  s += "| rank | effect | status | LM | p | Bonferroni p | F | p(F) | predicted drop | nu | delta AIC | delta BIC | trial SS "
       "(delta BIC) | one-step |\n"
       "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : d.candidates) {
    if (c.status == "ranked" || c.status == "confounded") {
      std::string os;
      for (const auto& p : c.parameters) os += (os.empty() ? "" : ", ") + fmt::format("{} = {:.4g}", p.name, p.one_step);
      const std::string trial =
          c.trial.run ? fmt::format("{:.4g} ({:.4g})", c.trial.weighted_ss, c.trial.delta_bic) : std::string("-");
      s += fmt::format("| {} | {} | {} | {:.4g} | {} | {} | {:.4g} | {} | {:.4g} | {:.3g} | {:.4g} | {:.4g} | {} | {} |\n",
                       c.rank ? std::to_string(c.rank) : "-", candidate_label(c), c.status, c.test.LM,
                       fmt_p(c.test.p_value), fmt_p(c.p_bonferroni), c.test.F, fmt_p(c.test.p_value_F), c.test.predicted_drop, c.test.nu,
                       c.test.delta_aic, c.test.delta_bic, trial, os);
    } else {
      s += fmt::format("| - | {} | {} | {} |  |  |  |  |  |  |  |  |  |  |\n", candidate_label(c), c.status, c.reason);
    }
  }
  if (!d.generic.empty()) {
    s += "\n## Generic covariate tests (best shape per observable and covariate)\n\n";
    s += generic_tests_table(d.generic, 20);
  }
  // Residuals against each covariate, in σ units.
  std::set<std::string> covs;
  for (const auto& r : d.residuals)
    for (const auto& [n, v] : r.covariates) covs.insert(n);
  s += "\n## Residuals (measured - model) / sigma\n\n| data set | observable | label |";
  for (const auto& c : covs) s += " " + c + " |";
  s += " residual | tested |\n|---|---|---|";
  for (std::size_t i = 0; i < covs.size(); ++i) s += "---|";
  s += "---|---|\n";
  for (const auto& r : d.residuals) {
    s += fmt::format("| {} | {} | {} |", r.dataset, r.observable, r.label);
    for (const auto& c : covs) {
      const auto it = r.covariates.find(c);
      s += it != r.covariates.end() ? fmt::format(" {:.4g} |", it->second) : std::string(" |");
    }
    s += fmt::format(" {:+.3f} | {} |\n", r.residual, r.ok ? (r.tested ? "yes" : "transient") : "failed");
  }
  s += fmt::format("\nCost: {} simulations ({} requests) beyond the fit, {:.2f} s.\n", d.simulations, d.requests, d.wall_s);
  return s;
}

void write_diagnosis(const std::string& dir, const Diagnosis& d) {
  write_file_atomically((std::filesystem::path(dir) / "diagnosis.json").string(), diagnosis_to_json(d).dump(2) + "\n");
  write_file_atomically((std::filesystem::path(dir) / "diagnosis.md").string(), diagnosis_markdown(d));
}

}  // namespace tilth::calibration
