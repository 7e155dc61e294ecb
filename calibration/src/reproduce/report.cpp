// The reproduction report: the paper's values beside the fitted ones, the draft error per speed
// before and after the added effect, the diagnosis and the time spent.
#include "tilth/calibration/reproduce/report.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>

#include "../report/document.hpp"
#include "../report/gnuplot.hpp"
#include "../report/sections.hpp"
#include "../report/summary.hpp"
#include "tilth/calibration/data/dataset.hpp"
#include "tilth/calibration/fit/fit_result.hpp"
#include "tilth/calibration/reproduce/pipeline.hpp"
#include "tilth/solver/contact_model.hpp"

namespace tilth::calibration {

namespace fs = std::filesystem;

namespace {

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string fmt(double v, const char* f = "%.4g") {
  if (!std::isfinite(v)) return "—";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}
std::string fmt_j(const nlohmann::json& v, const char* f = "%.4g") { return v.is_number() ? fmt(v.get<double>(), f) : "—"; }
std::string pct(const nlohmann::json& v) { return v.is_number() ? fmt(100.0 * v.get<double>(), "%+.1f%%") : "—"; }

const FittedParameter* find_param(const FitResult& f, const std::string& name) {
  for (const auto& p : f.parameters)
    if (p.name == name) return &p;
  return nullptr;
}

// Planted (synthetic truth) value of a parameter: from the provenance of the stage's data sets.
nlohmann::json planted(const Job& job, const std::string& name) {
  for (const auto& d : job.datasets) {
    const auto& prov = d.data.provenance.raw;
    if (d.data.provenance.type == "synthetic" && prov.contains("parameters") && prov.at("parameters").contains(name))
      return prov.at("parameters").at(name);
  }
  return nullptr;
}

nlohmann::json paper_value(const nlohmann::json& paper, const ReproducePlan& plan, const std::string& name, std::string& source) {
  for (const auto& c : plan.compare)
    if (c.parameter == name) {
      source = c.paper;
      return json_at_path(paper, c.paper);
    }
  return nullptr;
}

// The paper's accuracy target for fitted values (issue 7: "within 5%").
constexpr double kPaperTolerance = 0.05;

nlohmann::json parameter_row(const FittedParameter& p, const std::string& stage, const Job& job, const nlohmann::json& paper,
                             const ReproducePlan& plan) {
  std::string source;
  const nlohmann::json pv = paper_value(paper, plan, p.name, source);
  const nlohmann::json tv = planted(job, p.name);
  nlohmann::json row = {{"name", p.name},
                        {"unit", p.unit},
                        {"stage", stage},
                        {"value", num(p.value)},
                        {"se", num(p.se)},
                        {"interval", {num(p.interval_lo), num(p.interval_hi)}},
                        {"data_only_half_width", num(p.data_only_half_width)},
                        {"identified", p.identified},
                        {"at_bound", p.at_bound},
                        {"paper", pv},
                        {"paper_source", source},
                        {"planted", tv}};
  row["relative_to_paper"] = pv.is_number() && pv.get<double>() != 0 ? num(p.value / pv.get<double>() - 1) : nlohmann::json(nullptr);
  row["relative_to_planted"] = tv.is_number() && tv.get<double>() != 0 ? num(p.value / tv.get<double>() - 1) : nlohmann::json(nullptr);
  if (tv.is_number() && std::isfinite(p.interval_lo) && std::isfinite(p.interval_hi) && stage != "tied" && stage != "held")
    row["planted_in_interval"] = tv.get<double>() >= p.interval_lo && tv.get<double>() <= p.interval_hi;
  else
    row["planted_in_interval"] = nullptr;
  // How finely these data pin the value against the paper's 5% (issue 7): the 95% half-width over
  // the paper's value, and the factor of information that would bring it to 5%. The half-width
  // falls as 1/sqrt(information), so that factor is how many times the specimens of data and model
  // at the same noise (or the noise variance divided by it) a 5% recovery needs.
  const bool fitted_here = stage != "tied" && stage != "held" && p.free && p.identified;
  if (fitted_here && pv.is_number() && pv.get<double>() != 0 && std::isfinite(p.interval_lo) && std::isfinite(p.interval_hi)) {
    const double rel = 0.5 * (p.interval_hi - p.interval_lo) / std::fabs(pv.get<double>());
    row["half_width_vs_paper"] = num(rel);
    row["information_for_5pct"] = rel > kPaperTolerance ? num((rel / kPaperTolerance) * (rel / kPaperTolerance)) : nlohmann::json(nullptr);
  } else {
    row["half_width_vs_paper"] = nullptr;
    row["information_for_5pct"] = nullptr;
  }
  // The reported half-width over the one the data alone allow (Cramér–Rao, no model scatter):
  // how much of the interval the simulator's chaos and the emulator's own uncertainty add.
  const double half = 0.5 * (p.interval_hi - p.interval_lo);
  row["half_width_vs_data_only"] = fitted_here && std::isfinite(half) && std::isfinite(p.data_only_half_width) &&
                                           p.data_only_half_width > 0
                                       ? num(half / p.data_only_half_width)
                                       : nlohmann::json(nullptr);
  return row;
}

// The last row of each parameter in the rows of reproduction_json: its final value (a parameter
// fitted in several stages is judged by its last).
std::vector<const nlohmann::json*> final_rows(const nlohmann::json& parameters) {
  std::vector<const nlohmann::json*> last;
  for (const auto& p : parameters) {
    auto same = std::find_if(last.begin(), last.end(), [&](const nlohmann::json* q) { return (*q)["name"] == p["name"]; });
    if (same == last.end()) last.push_back(&p);
    else *same = &p;
  }
  return last;
}

// The final estimates these data resolve more coarsely than 5% of the paper's value (the last row
// of each parameter: a parameter fitted in several stages is judged by its last).
std::string resolution_finding(const nlohmann::json& parameters) {
  const std::vector<const nlohmann::json*> last = final_rows(parameters);
  std::string names, widths, factors;
  int n = 0;
  for (const nlohmann::json* p : last) {
    if (!(*p)["information_for_5pct"].is_number()) continue;
    const std::string sep = n == 0 ? "" : ", ";
    names += sep + (*p)["name"].get<std::string>();
    widths += sep + "±" + fmt(100 * (*p)["half_width_vs_paper"].get<double>(), "%.0f") + "%";
    factors += sep + fmt((*p)["information_for_5pct"].get<double>(), "%.0f") + "×";
    ++n;
  }
  if (n == 0) return "";
  return "These data resolve " + names + " to " + widths + " of the paper's value" + (n == 1 ? "" : "s") +
         " (95% half-width); recovering " + (n == 1 ? "it" : "each") + " within 5% needs about " + factors +
         " their information: that many times the specimens of data and model at the same noise, since the "
         "half-width falls as 1/√information.";
}

struct Fits {
  const FitResult* fit;
  const Job* job;
  std::string stage;
};

// Where the paper's 1–4% is met, and where the noise does not resolve 4% (the issue's "where the
// noise allows it"): a speed beyond 4% but within 2 noise units is a miss these data cannot
// tell from noise; one beyond both is a real miss.
std::string draft_accuracy_finding(const nlohmann::json& draft) {
  constexpr double kPaperAccuracy = 0.04, kNoiseUnits = 2.0;
  int n = 0, within = 0, unresolved = 0;
  std::string real_misses;
  for (const auto& d : draft) {
    if (!d["error_after"].is_number() || !d["after_in_noise_units"].is_number()) continue;
    ++n;
    const double err = std::fabs(d["error_after"].get<double>()), z = std::fabs(d["after_in_noise_units"].get<double>());
    if (err <= kPaperAccuracy) {
      ++within;
    } else if (z <= kNoiseUnits) {
      ++unresolved;
    } else {
      real_misses += (real_misses.empty() ? "" : ", ") + fmt(d["x"].is_number() ? d["x"].get<double>() : NAN, "%g") + " (" +
                     fmt(100 * d["error_after"].get<double>(), "%+.1f") + "%, " +
                     fmt(d["after_in_noise_units"].get<double>(), "%+.1f") + " noise units)";
    }
  }
  std::string s = "Draft after the refit: " + std::to_string(within) + " of " + std::to_string(n) +
                  " speeds within the paper's 4%";
  if (unresolved > 0)
    s += "; " + std::to_string(unresolved) + " beyond 4% but within " + fmt(kNoiseUnits, "%g") +
         " noise units (the data's σ and the prediction's own error in quadrature), a miss these data do not resolve";
  s += real_misses.empty() ? "; none beyond the noise." : "; beyond the noise at " + real_misses + ".";
  return s;
}

// The page's first screen: the plan, each stage's verdict, the diagnosis's first effect, the error
// before and after the added effect, and the final value of each fitted parameter.
std::vector<report::Fact> reproduction_summary(const Reproduction& r) {
  std::vector<report::Fact> facts = {{"job", "plan", r.plan.name + " (fidelity " + r.plan.fidelity + ")",
                                      {{"value", r.plan.name}}}};
  facts.push_back(report::verdict_fact(fit_result_to_json(r.static_fit), "verdict-static", "verdict, static stage"));
  const std::string with = "with " + r.effect;
  facts.push_back(report::verdict_fact(fit_result_to_json(r.baseline), r.effect_added ? "verdict-baseline" : "verdict",
                                       "verdict, dynamic baseline"));
  if (r.effect_added) facts.push_back(report::verdict_fact(fit_result_to_json(r.added.fit), "verdict", "verdict " + with));
  report::Fact d;
  if (report::diagnosis_fact(diagnosis_to_json(r.diagnosis), d)) facts.push_back(d);
  if (r.effect_added) facts.push_back(report::error_fact(r.added.before.rms, r.added.after.rms, with));
  else facts.push_back(report::error_fact(NAN, report::rms_whitened_residual(fit_result_to_json(r.baseline)), ""));
  for (const nlohmann::json* p : final_rows(r.report["parameters"]))
    if ((*p)["stage"] != "tied" && (*p)["stage"] != "held") facts.push_back(report::parameter_fact(*p, "param-", ""));
  return facts;
}

}  // namespace

nlohmann::json reproduction_json(const Reproduction& r) {
  const ReproducePlan& plan = r.plan;
  nlohmann::json paper = nlohmann::json::object();
  try {
    paper = read_json_file(plan.paper_file);
  } catch (const std::exception&) {
    paper = nlohmann::json::object();  // verify_plan_files checked it exists; an unreadable file only empties the column
  }
  nlohmann::json j = {{"format", "tilth.reproduction/1"},
                      {"plan", plan.path},
                      {"plan_name", plan.name},
                      {"fidelity", plan.fidelity},
                      {"effect_added", r.effect_added ? nlohmann::json(r.effect) : nlohmann::json(nullptr)},
                      {"also_refitted", r.also_refitted}};
  nlohmann::json data = nlohmann::json::array();
  for (const auto& d : plan.datasets) {
    nlohmann::json e = {{"id", d.id}, {"file", d.file_as_written}, {"simulator", d.simulator}, {"sha256", d.sha256}};
    write_specimen_fields(e, d.replicates, d.min_replicates, d.scatter_probes);
    for (const Job* job : {&r.static_job, &r.dynamic_job})
      for (const auto& jd : job->datasets)
        if (jd.id == d.id) {
          e["provenance_type"] = jd.data.provenance.type;
          e["planted"] = jd.data.provenance.raw.value("parameters", nlohmann::json::object());
        }
    data.push_back(e);
  }
  j["data"] = data;

  // One row per (parameter, stage where it was free); then tied and compared-but-held ones.
  std::vector<Fits> fits = {{&r.static_fit, &r.static_job, "static"}, {&r.baseline, &r.dynamic_job, "dynamic baseline"}};
  if (r.effect_added) fits.push_back({&r.added.fit, &r.added.job, "refit (+" + r.effect + ")"});
  nlohmann::json rows = nlohmann::json::array();
  std::set<std::string> shown;
  for (const auto& f : fits)
    for (const auto& name : f.fit->free_parameters)
      if (const auto* p = find_param(*f.fit, name)) {
        rows.push_back(parameter_row(*p, f.stage, *f.job, paper, plan));
        shown.insert(name);
      }
  const Fits& last = fits.back();
  for (const auto& f : fits)
    for (const auto& p : f.fit->parameters)
      if (!shown.count(p.name) && !p.tie.empty()) {
        rows.push_back(parameter_row(p, "tied", *f.job, paper, plan));
        rows.back()["tie"] = p.tie;
        shown.insert(p.name);
      }
  for (const auto& c : plan.compare)
    if (!shown.count(c.parameter))
      if (const auto* p = find_param(*last.fit, c.parameter)) {
        rows.push_back(parameter_row(*p, "held", *last.job, paper, plan));
        shown.insert(c.parameter);
      }
  j["parameters"] = rows;

  // Kn, Ks from the final E_c with the solver's own deformability conversion (R = 0.02 m, the
  // radius at which the paper's pairs follow from E_c; PHYSICS §1 and §7).
  if (const auto* e = find_param(*last.fit, "E_c")) {
    solver::ContactModel m;
    m.stiffness = solver::StiffnessMode::Deformability;
    m.E = e->value;
    const auto* k = find_param(*last.fit, "kappa");
    m.kappa = k ? k->value : 2.0;
    const std::string note = "kn = pi R E_c/2 at R = 0.02 m, ks = kn/kappa (solver::ContactModel)";
    j["derived"] = {{{"name", "Kn_N_m"}, {"value", m.normal_stiffness(0.02, 0.02)},
                     {"paper", json_at_path(paper, "parameter_sets.final_fitted.values.Kn_N_m")}, {"note", note}},
                    {{"name", "Ks_N_m"}, {"value", m.shear_stiffness(0.02, 0.02)},
                     {"paper", json_at_path(paper, "parameter_sets.final_fitted.values.Ks_N_m")}, {"note", note}}};
  }

  // Draft per speed, before and after.
  nlohmann::json draft = nlohmann::json::array();
  if (!plan.draft_dataset.empty()) {
    std::vector<const PointResult*> after;
    if (r.effect_added)
      for (const auto& p : r.added.fit.points)
        if (p.dataset == plan.draft_dataset && p.observable == plan.draft_observable) after.push_back(&p);
    std::size_t k = 0;
    for (const auto& p : r.baseline.points) {
      if (p.dataset != plan.draft_dataset || p.observable != plan.draft_observable) continue;
      const auto x = p.covariates.find(plan.draft_covariate);
      nlohmann::json e = {{"covariate", plan.draft_covariate},
                          {"x", x == p.covariates.end() ? nlohmann::json(nullptr) : nlohmann::json(x->second)},
                          {"measured", p.measured},
                          {"sigma", p.sigma},
                          {"baseline", num(p.prediction)},
                          {"error_before", num(p.prediction / p.measured - 1)}};
      if (k < after.size()) {
        // The miss in units of the noise it is measured against: the data's σ and the refit
        // prediction's own error (a mean over specimens), independent, so in quadrature. The
        // paper's 4% is only checkable where 4% is above that noise.
        const double noise = std::hypot(p.sigma, std::isfinite(after[k]->prediction_se) ? after[k]->prediction_se : 0.0);
        e["refit"] = num(after[k]->prediction);
        e["refit_se"] = num(after[k]->prediction_se);
        e["error_after"] = num(after[k]->prediction / after[k]->measured - 1);
        e["noise_after"] = num(noise);
        e["after_in_noise_units"] = num(noise > 0 ? (after[k]->prediction - p.measured) / noise : NAN);
      } else {
        e["refit"] = nullptr;
        e["refit_se"] = nullptr;
        e["error_after"] = nullptr;
        e["noise_after"] = nullptr;
        e["after_in_noise_units"] = nullptr;
      }
      ++k;
      draft.push_back(e);
    }
  }
  j["draft"] = draft;

  nlohmann::json ranking = nlohmann::json::array();
  for (const auto& c : r.diagnosis.candidates)
    ranking.push_back({{"effect", c.effect}, {"status", c.status}, {"rank", c.rank}, {"p_value", num(c.test.p_value)},
                       {"p_bonferroni", num(c.p_bonferroni)}, {"significant", c.significant}});
  const Candidate* top_candidate = nullptr;
  for (const auto& c : r.diagnosis.candidates)
    if (c.rank == 1) top_candidate = &c;
  const std::string top = top_candidate ? top_candidate->effect : "";
  j["diagnosis"] = {{"top", top}, {"ranking", ranking}, {"findings", r.diagnosis.findings}};
  if (r.effect_added)
    j["before_after"] = {{"effect", r.effect},          {"rms_before", r.added.before.rms},
                         {"rms_after", r.added.after.rms}, {"predicted_drop", r.added.predicted_drop},
                         {"actual_drop", r.added.actual_drop}, {"drop_ratio", r.added.drop_ratio},
                         {"predicted_drop_secant", num(r.added.predicted_drop_secant)},
                         {"drop_ratio_secant", num(r.added.drop_ratio_secant)}};

  nlohmann::json stages = nlohmann::json::array();
  for (const auto& f : fits)
    stages.push_back({{"name", f.stage}, {"chi2", num(f.fit->chi2)}, {"dof", f.fit->dof}, {"p_value", num(f.fit->p_value)},
                      {"covariance_scale", num(f.fit->covariance_scale)}, {"n_points", f.fit->n_points}, {"simulations", f.fit->simulations}, {"wall_s", f.fit->wall_s}});
  j["stages"] = stages;
  const double mean = r.simulations ? r.simulation_wall_s / static_cast<double>(r.simulations) : 0.0;
  j["timing"] = {{"wall_s", r.wall_s},
                 {"simulations", r.simulations},
                 {"cache_hits", r.cache_hits},
                 {"simulation_wall_s", r.simulation_wall_s},
                 {"mean_simulation_wall_s", mean},
                 {"paper_hours_per_run", {plan.paper_hours_lo, plan.paper_hours_hi}}};

  nlohmann::json findings = nlohmann::json::array();
  {
    std::string ids;
    for (const auto& ds : r.diagnosis_job.datasets) ids += (ids.empty() ? "" : ", ") + ds.id;
    std::string free;
    for (const auto& n : r.diagnosis_fit.free_parameters) free += (free.empty() ? "" : ", ") + n;
    findings.push_back("The diagnosis tests every registered effect against the data sets " + ids +
                       " at the baseline's values, with " + free + " re-tunable" +
                       (plan.diagnosis_all_datasets
                            ? std::string(": an effect that would also change data the model already matches pays for it there.")
                            : std::string(" (the plan restricts it to the dynamic data).")));
  }
  // Say whether the top-ranked effect is significant: a first rank at p = 0.3 is no finding.
  if (top_candidate && top_candidate->significant)
    findings.push_back("The diagnosis of the undamped baseline ranks '" + top + "' first (p = " +
                       fmt(top_candidate->test.p_value, "%.2g") + ", significant).");
  else if (top_candidate)
    findings.push_back("The diagnosis of the undamped baseline ranks '" + top + "' first, but it is not significant (p = " +
                       fmt(top_candidate->test.p_value, "%.2g") + ", Bonferroni p = " + fmt(top_candidate->p_bonferroni, "%.2g") +
                       (r.effect_added ? std::string("): the data do not show it above their noise.")
                                       : std::string("): the data do not show it above their noise, so nothing is added.")));
  else findings.push_back("The diagnosis of the baseline ranks no registered effect.");
  // plan diagnosis.add "best": the runners-up refitted beside the first, and which refit was kept.
  if (!r.also_refitted.empty()) {
    // Every effect refitted beside the first, whichever refit was kept.
    std::vector<std::string> refitted = r.also_refitted;
    refitted.push_back(r.effect);
    std::string others;
    for (const auto& e : refitted)
      if (e != top) others += (others.empty() ? "'" : ", '") + e + "'";
    std::string how = r.settle_finding;
    if (!how.empty()) how[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(how[0])));
    findings.push_back("The diagnosis did not settle the order of '" + top + "' against " + others +
                       ", so each was refitted (plan diagnosis.add \"best\") and the best refit, '" + r.effect +
                       "', is kept. " + how + ".");
  }
  // The plan may name the effect to add (the paper's choice); say where the diagnosis put it.
  const bool named = r.plan.add_effect != "top" && r.plan.add_effect != "best";
  if (r.effect_added && r.effect != top && named) {
    std::string where = "The plan adds '" + r.effect + "' by name (the paper's choice)";
    for (const auto& c : r.diagnosis.candidates)
      if (c.effect == r.effect && c.status == "ranked")
        where += ", which the diagnosis ranks " + std::to_string(c.rank) + " (p = " + fmt(c.test.p_value, "%.2g") +
                 (c.significant ? ", significant" : ", not significant") + "; delta BIC " + fmt(c.test.delta_bic, "%.3g") +
                 (top_candidate ? " against " + fmt(top_candidate->test.delta_bic, "%.3g") + " for '" + top + "'" : std::string()) + ")";
    findings.push_back(where + ".");
  }
  // Candidates the data cannot tell from the top-ranked one (encompassing.hpp), as the diagnosis
  // states them.
  if (top_candidate && top_candidate->significant)
    for (const auto& c : r.diagnosis.candidates)
      if (&c != top_candidate && c.indistinguishable_from_best)
        findings.push_back("The data cannot tell '" + top + "' from '" + c.effect + "': neither explains a significant "
                           "part of the misfit beyond the other (p = " + fmt(c.p_beyond_best, "%.2g") + " and " +
                           fmt(c.p_best_beyond, "%.2g") + "); data the two act on differently would separate them.");
  if (r.effect_added) {
    double worst_b = 0, worst_a = 0;
    for (const auto& d : draft) {
      if (d["error_before"].is_number()) worst_b = std::max(worst_b, std::fabs(d["error_before"].get<double>()));
      if (d["error_after"].is_number()) worst_a = std::max(worst_a, std::fabs(d["error_after"].get<double>()));
    }
    findings.push_back("Adding '" + r.effect + "' brings the largest draft error per speed from " + fmt(100 * worst_b, "%.1f") +
                       "% to " + fmt(100 * worst_a, "%.1f") + "% (RMS whitened residual " + fmt(r.added.before.rms, "%.2f") +
                       " → " + fmt(r.added.after.rms, "%.2f") + ").");
    findings.push_back(draft_accuracy_finding(draft));
    if (const std::string f = resolution_finding(j["parameters"]); !f.empty()) findings.push_back(f);
    if (r.added.refit_worse_than_baseline())
      findings.push_back("The refit ended WORSE than the baseline: with '" + r.effect +
                         "' at its neutral value the model is the baseline, so the optimiser failed here; its values are "
                         "not a fit (give the plan's dynamic optimiser a larger budget).");
  }
  j["findings"] = findings;
  return j;
}

std::string reproduction_summary_text(const Reproduction& r) {
  // The facts are Markdown; a terminal shows them without the emphasis marks.
  auto plain = [](std::string t) {
    std::string out;
    for (std::size_t k = 0; k < t.size(); ++k) {
      if (t[k] == '`' || (t[k] == '*' && k + 1 < t.size() && t[k + 1] == '*')) {
        if (t[k] == '*') ++k;
        continue;
      }
      out += t[k];
    }
    return out;
  };
  std::string text;
  for (const auto& f : reproduction_summary(r)) text += plain(f.label) + ": " + plain(f.text) + "\n";
  return text;
}

void write_reproduction_report(const std::string& dir, const Reproduction& r) {
  const nlohmann::json& j = r.report;
  const fs::path root(dir), plots_dir = root / "plots";
  fs::create_directories(plots_dir);
  report::Document doc;
  const report::Gnuplot gnuplot("gnuplot", plots_dir.string());
  const std::string title = "Reproducing the paper: " + r.plan.name;
  doc.heading(1, title);
  doc.facts("summary", reproduction_summary(r));
  std::string simulators;
  for (const auto& d : r.plan.datasets) simulators += (simulators.empty() ? "" : ", ") + d.id + " → " + d.simulator;
  doc.paragraph("Fidelity **" + r.plan.fidelity + "**; models: " + simulators +
                ". The data sets are SYNTHETIC stand-ins for the paper's measurements (which exist only in its "
                "figures), generated by `tilth synthesize` at stated parameters; see each file's provenance.");
  if (!gnuplot.available()) doc.paragraph("Plots are missing: " + gnuplot.unavailable_reason() + ".");
  for (const auto& f : j["findings"]) doc.paragraph(f.get<std::string>());

  doc.heading(2, "Fitted values beside the paper's");
  std::vector<std::vector<std::string>> rows;
  for (const auto& p : j["parameters"]) {
    const auto& iv = p["interval"];
    const std::string interval = iv[0].is_number() ? "[" + fmt_j(iv[0]) + ", " + fmt_j(iv[1]) + "]" : "—";
    std::string inside = "—";
    if (p["planted_in_interval"].is_boolean()) inside = p["planted_in_interval"].get<bool>() ? "yes" : "NO";
    const std::string half = p.contains("half_width_vs_paper") && p["half_width_vs_paper"].is_number()
                                 ? "±" + fmt(100 * p["half_width_vs_paper"].get<double>(), "%.1f") + "%"
                                 : "—";
    const std::string vs_data = p.contains("half_width_vs_data_only") && p["half_width_vs_data_only"].is_number()
                                    ? fmt(p["half_width_vs_data_only"].get<double>(), "%.2f") + "×"
                                    : "—";
    rows.push_back({p["name"].get<std::string>(), p["stage"].get<std::string>(), fmt_j(p["value"]), interval, half, vs_data,
                    fmt_j(p["paper"]), pct(p["relative_to_paper"]), fmt_j(p["planted"]), inside});
  }
  doc.table({"parameter", "stage", "fitted", "95% interval", "half-width vs paper", "half-width vs data-only bound", "paper",
             "fitted vs paper", "planted (synthetic truth)", "planted inside interval"},
            rows);
  if (j.contains("derived")) {
    rows.clear();
    for (const auto& d : j["derived"])
      rows.push_back({d["name"].get<std::string>(), fmt_j(d["value"]), fmt_j(d["paper"]), d["note"].get<std::string>()});
    doc.table({"derived", "from fitted E_c", "paper", "how"}, rows);
  }

  doc.heading(2, "Draft per speed, before and after");
  rows.clear();
  std::vector<std::vector<std::string>> m, b, a;
  for (const auto& d : j["draft"]) {
    rows.push_back({fmt_j(d["x"]), fmt_j(d["measured"], "%.1f"), fmt_j(d["sigma"], "%.1f"), fmt_j(d["baseline"], "%.1f"),
                    pct(d["error_before"]), fmt_j(d["refit"], "%.1f"), pct(d["error_after"]),
                    fmt_j(d["after_in_noise_units"], "%+.2f")});
    if (!d["x"].is_number()) continue;
    const std::string x = report::gp_num(d["x"].get<double>());
    m.push_back({x, report::gp_num(d["measured"].get<double>()), report::gp_num(d["sigma"].get<double>())});
    if (d["baseline"].is_number())
      b.push_back({x, report::gp_num(d["baseline"].get<double>()), report::gp_num(100 * d["error_before"].get<double>())});
    if (d["refit"].is_number())
      a.push_back({x, report::gp_num(d["refit"].get<double>()), report::gp_num(100 * d["error_after"].get<double>())});
  }
  doc.table({r.plan.draft_covariate, "data [N]", "σ [N]", "baseline [N]", "error before", "refit [N]", "error after",
             "after in noise units"},
            rows);
  doc.paragraph("Noise units: (refit − data) / √(σ² + se²), se the refit prediction's own error (a mean over "
                "specimens). Beyond 4% but within 2 units is a miss these data do not resolve.");
  if (!m.empty()) {
    const std::string label_after = r.effect_added ? "refit (+" + r.effect + ")" : "refit";
    std::string body = report::gp_datablock("m", m) + report::gp_datablock("b", b) + report::gp_datablock("a", a);
    body += "set xlabel " + report::gp_quote(r.plan.draft_covariate) + "\nset ylabel 'draft [N]'\nset key top left\nset grid\n";
    body += "plot $m using 1:2:3 with yerrorbars pt 7 lc rgb '#000000' title 'synthetic data (±σ)', "
            "$b using 1:2 with linespoints lw 2 lc rgb '#d62728' title 'baseline (no effect)'";
    if (!a.empty()) body += ", $a using 1:2 with linespoints lw 2 lc rgb '#1f77b4' title " + report::gp_quote(label_after);
    std::string body_e = report::gp_datablock("b", b) + report::gp_datablock("a", a);
    body_e += "set xlabel " + report::gp_quote(r.plan.draft_covariate) +
              "\nset ylabel 'model / data - 1 [%]'\nset grid\nset key top right\nset object 1 rect from graph 0, first -4 to graph 1, first 4 fc rgb '#e8f4e8' fs solid 0.6 noborder behind\n"
              "plot $b using 1:3 with linespoints lw 2 lc rgb '#d62728' title 'before'";
    if (!a.empty()) body_e += ", $a using 1:3 with linespoints lw 2 lc rgb '#1f77b4' title 'after'";
    body_e += ", 0 with lines lc rgb '#888888' notitle";
    doc.plots({gnuplot.draw("draft_vs_speed", "Draft: data, baseline and refit", body, 640, 420),
               gnuplot.draw("draft_error_vs_speed", "Draft error per speed (band: the paper's ±4%)", body_e, 640, 420)});
  }

  report::Context c{doc, gnuplot, ""};
  report::diagnosis_section(c, diagnosis_to_json(r.diagnosis));
  if (r.effect_added) {
    report::Context cb{doc, gnuplot, "ba_"};
    report::before_after_section(cb, before_after_json(r.added, r.baseline));
  } else {
    report::Context cd{doc, gnuplot, "dynamic_"};
    doc.heading(3, "Dynamic stage: data and model");
    report::data_section(cd, fit_result_to_json(r.baseline));
  }

  doc.heading(2, "Stages");
  rows.clear();
  for (const auto& s : j["stages"])
    rows.push_back({s["name"].get<std::string>(), fmt_j(s["chi2"]), s["dof"].dump(), fmt_j(s["p_value"], "%.3g"),
                    fmt_j(s["covariance_scale"], "%.3g"), s["n_points"].dump(), s["simulations"].dump(),
                    fmt_j(s["wall_s"], "%.2f")});
  // The covariance factor: 1 at the stated noise; the Birge ratio χ²/dof when the plan's
  // uncertainty.birge_ratio widened that stage's intervals.
  doc.table({"stage", "χ²", "dof", "p-value", "covariance factor", "points", "simulations", "wall [s]"}, rows);
  report::Context cs{doc, gnuplot, "static_"};
  doc.heading(3, "Static stage: data and model");
  report::data_section(cs, fit_result_to_json(r.static_fit));

  doc.heading(2, "Time");
  const auto& t = j["timing"];
  const double mean = t["mean_simulation_wall_s"].get<double>();
  rows = {{"whole reproduction (wall)", fmt(t["wall_s"].get<double>(), "%.1f s")},
          {"simulations run (cache hits)", t["simulations"].dump() + " (" + t["cache_hits"].dump() + ")"},
          {"mean wall time per simulation", fmt(mean, "%.3g s")},
          {"the paper's PFC3D, per run", fmt(r.plan.paper_hours_lo, "%.0f") + "–" + fmt(r.plan.paper_hours_hi, "%.0f") + " h"}};
  if (mean > 0)
    rows.push_back({"per run, paper / tilth", fmt(r.plan.paper_hours_lo * 3600 / mean, "%.3g") + "–" +
                                                  fmt(r.plan.paper_hours_hi * 3600 / mean, "%.3g") + " ×"});
  doc.table({"", ""}, rows);

  write_file_atomically((root / "report.md").string(), doc.markdown());
  write_file_atomically((root / "report.html").string(), doc.html(title));
}

}  // namespace tilth::calibration
