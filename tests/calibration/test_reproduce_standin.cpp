// The whole reproduction pipeline on the closed-form stand-ins: data planted at the paper's final
// values (c(v) = 31.5 − 13.6 v on the soil bin only), then static stage, undamped baseline,
// diagnosis, added effect and refit. The static values must be recovered inside their intervals,
// the baseline must under-predict the low-speed draft, and the diagnosis must rank the planted
// effect (damping_line) first. One pipeline run is shared by all assertions.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <iostream>

#include "test_reproduce_support.hpp"
#include "tilth/calibration/fit/fit.hpp"
#include "tilth/calibration/reproduce/pipeline.hpp"
#include "tilth/calibration/reproduce/refit_restart.hpp"

using namespace tilth::calibration;

namespace {

const reprotest::PlanRun& shared() {
  static const reprotest::PlanRun s =
      reprotest::run_in_temp("standin", [](const std::filesystem::path& d) { return reprotest::scratch_standin(d); });
  return s;
}

const nlohmann::json& row(const std::string& name, const std::string& stage_prefix) {
  return reprotest::report_row(shared().r.report, name, stage_prefix);
}

TEST(ReproduceStandin, StaticStageRecoversPlantedValuesInsideIntervals) {
  for (const char* name : {"E_c", "pb_tau", "mu"}) {
    const auto& p = row(name, "static");
    ASSERT_TRUE(p["planted"].is_number()) << name;
    EXPECT_TRUE(p["planted_in_interval"].get<bool>()) << name << " " << p.dump();
    EXPECT_NEAR(p["value"].get<double>(), p["planted"].get<double>(), 0.05 * p["planted"].get<double>()) << name;
  }
  // σ̄ follows τ̄ by its tie.
  const auto& s = row("pb_sigma", "tied");
  EXPECT_DOUBLE_EQ(s["value"].get<double>(), 2.0 * row("pb_tau", "static")["value"].get<double>());
}

// Each fitted row states its 95% half-width against the paper's value and, beyond 5%, the factor
// of information a 5% recovery needs; the findings name the final values coarser than 5%.
TEST(ReproduceStandin, TheReportStatesWhatTheDataResolveAgainstThePapers5Percent) {
  const auto coarse = reprotest::check_resolution_statement(shared().r.report);
  std::cout << "final values coarser than 5% of the paper's: " << coarse.size() << "\n";
  EXPECT_TRUE(row("E_c", "static")["half_width_vs_paper"].is_number());
  EXPECT_TRUE(row("pb_sigma", "tied")["half_width_vs_paper"].is_null()) << "a tied value is not fitted";
}

TEST(ReproduceStandin, BaselineUnderPredictsLowSpeedDraft) {
  const auto& draft = shared().r.report["draft"];
  ASSERT_EQ(draft.size(), 6u);
  EXPECT_EQ(draft[0]["x"].get<double>(), 0.8);
  // Undamped: too little draft at the lowest speed, by more than the data's σ.
  EXPECT_LT(draft[0]["baseline"].get<double>(), draft[0]["measured"].get<double>() - 2 * draft[0]["sigma"].get<double>());
  EXPECT_LT(shared().r.baseline.p_value, 1e-3);
}

TEST(ReproduceStandin, DiagnosisRanksThePlantedEffectFirstAndItIsAdded) {
  const auto& r = shared().r;
  ASSERT_FALSE(r.diagnosis.candidates.empty());
  EXPECT_EQ(r.diagnosis.candidates.front().effect, "damping_line");
  EXPECT_EQ(r.diagnosis.candidates.front().rank, 1);
  EXPECT_TRUE(r.diagnosis.candidates.front().significant);
  EXPECT_TRUE(r.effect_added);
  EXPECT_EQ(r.effect, "damping_line");
}

// The plan's "add": "best" refits the first and each runner-up the trials leave unsettled, and keeps
// the refit that fits best: the planted damping line, against every other refit's SS.
TEST(ReproduceStandin, AddBestRefitsTheUnsettledRunnerUpsAndKeepsThePlantedEffect) {
  const auto& r = shared().r;
  ASSERT_EQ(r.plan.add_effect, "best");
  const auto& settle = r.diagnosis.refit_to_settle;
  ASSERT_FALSE(settle.empty());
  EXPECT_EQ(settle.front(), "damping_line");
  // Every unsettled runner-up was refitted beside it, and nothing else.
  EXPECT_EQ(r.also_refitted, std::vector<std::string>(settle.begin() + 1, settle.end()));
  EXPECT_EQ(r.report["also_refitted"].size(), r.also_refitted.size());
  // The stand-ins' straight lines miss their trials by far (docs/measurements.md, "The closed-form stand-in reproduction"), so
  // at least one runner-up is unsettled and this path runs.
  ASSERT_FALSE(r.also_refitted.empty());
  EXPECT_FALSE(r.settle_finding.empty());
  for (const auto& e : r.also_refitted) {
    const auto other = read_json_file((shared().dir / "out" / "dynamic" / ("add_" + e) / "before_after.json").string());
    EXPECT_GT(other.at("drop").at("rows_weighted_ss_after").get<double>(), r.added.rows_ss_after) << e;
  }
  // dynamic/before_after.json is the kept refit's.
  const auto kept = read_json_file((shared().dir / "out" / "dynamic" / "before_after.json").string());
  EXPECT_EQ(kept.at("effect").get<std::string>(), "damping_line");
}

TEST(ReproduceStandin, ReportSetsThePapersValuesBesideTheFittedOnes) {
  // The paper's column carries section 3.9's values for the refit's parameters.
  EXPECT_DOUBLE_EQ(row("damping_c0", "refit")["paper"].get<double>(), 31.5);
  EXPECT_DOUBLE_EQ(row("damping_c1", "refit")["paper"].get<double>(), -13.6);
  EXPECT_DOUBLE_EQ(row("E_c", "refit")["paper"].get<double>(), 0.55e6);
  EXPECT_DOUBLE_EQ(row("damping_c0", "refit")["planted"].get<double>(), 31.5);
  const auto& draft = shared().r.report["draft"];
  for (const auto& d : draft) EXPECT_TRUE(d["error_after"].is_number()) << d.dump();
}

TEST(ReproduceStandin, RefitRecoversTheDampingLineAndEcInsideIntervals) {
  for (const char* name : {"damping_c0", "damping_c1", "E_c"}) {
    const auto& p = row(name, "refit");
    EXPECT_TRUE(p["planted_in_interval"].get<bool>()) << name << " " << p.dump();
  }
}

TEST(ReproduceStandin, DraftErrorFallsToTheNoiseLevel) {
  const auto& r = shared().r;
  EXPECT_LE(r.added.after.rms, 1.5);
  EXPECT_LT(r.added.after.rms, r.added.before.rms);
  EXPECT_GT(r.added.drop_ratio, 0.5);
  EXPECT_LT(r.added.drop_ratio, 2.0);
  // Each speed's error after the refit is within 3σ of the data (σ = 2% here).
  for (const auto& d : r.report["draft"]) {
    const double err = std::fabs(d["refit"].get<double>() - d["measured"].get<double>());
    EXPECT_LE(err, 3.0 * d["sigma"].get<double>()) << d.dump();
  }
}

TEST(ReproduceStandin, EachSpeedsMissIsSetAgainstItsNoiseAndTheFindingCountsThem) {
  // The paper's 4% per speed is checkable only where 4% is above the noise: each row carries the
  // miss in units of the data's σ and the refit prediction's own error in quadrature, and one
  // finding says how many speeds are within 4%, how many beyond it only within 2 noise units.
  const auto& r = shared().r;
  int within = 0, unresolved = 0, n = 0;
  for (const auto& d : r.report["draft"]) {
    ASSERT_TRUE(d["after_in_noise_units"].is_number()) << d.dump();
    const double se = d["refit_se"].is_number() ? d["refit_se"].get<double>() : 0.0;
    const double noise = std::sqrt(d["sigma"].get<double>() * d["sigma"].get<double>() + se * se);
    EXPECT_NEAR(d["after_in_noise_units"].get<double>(), (d["refit"].get<double>() - d["measured"].get<double>()) / noise,
                1e-9);
    const double err = std::fabs(d["error_after"].get<double>());
    ++n;
    if (err <= 0.04)
      ++within;
    else if (std::fabs(d["after_in_noise_units"].get<double>()) <= 2.0)
      ++unresolved;
  }
  std::string finding;
  for (const auto& f : r.report["findings"])
    if (f.get<std::string>().rfind("Draft after the refit:", 0) == 0) finding = f.get<std::string>();
  ASSERT_FALSE(finding.empty()) << r.report["findings"].dump();
  EXPECT_NE(finding.find(std::to_string(within) + " of " + std::to_string(n) + " speeds within the paper's 4%"),
            std::string::npos)
      << finding;
  if (unresolved > 0) {
    EXPECT_NE(finding.find(std::to_string(unresolved) + " beyond 4%"), std::string::npos) << finding;
  }
}

// Without the damping line's domain (c(v) >= 0 at the slowest tested speed, damping_line.cpp) the
// stand-in's one-step start would sit on the clamp's flat side (c0 = 2.87 with c(v) < 0 at every
// tested speed), where a refit reaches nothing and only a space-filling restart helps. The domain
// keeps the start on the live side: the first refit reaches the predicted drop, and what the
// result says is that refit's.
TEST(ReproduceStandin, TheAdmissibleOneStepStartNeedsNoRestart) {
  const auto& r = shared().r;
  const Candidate& damping = candidate(r.diagnosis, "damping_line");
  double c0 = 0, c1 = 0;
  for (const auto& p : damping.parameters) (p.name == "damping_c0" ? c0 : c1) = p.start;
  std::cout << "one-step start c0 = " << c0 << ", c1 = " << c1 << "; refit drop ratio " << r.added.drop_ratio << "\n";
  EXPECT_GE(c0, 0.0);
  EXPECT_GE(c0 + c1 * 0.8, -1e-9);  // on at the slowest speed
  const auto& a = r.added;
  EXPECT_NE(a.start.chosen, "design_restart");
  EXPECT_GE(a.drop_ratio, 0.5);
  EXPECT_LE(a.drop_ratio, 2.0);
  EXPECT_FALSE(a.refit_worse_than_baseline());
  EXPECT_DOUBLE_EQ(a.rows_ss_after, a.fit.chi2);  // scalar draft data: the tested rows are the points
  EXPECT_DOUBLE_EQ(a.after.weighted_ss, a.fit.chi2);
  ASSERT_FALSE(a.findings.empty());
  EXPECT_NE(a.findings.front().find(fmt::format("-> {:.4g}", a.after.weighted_ss)), std::string::npos) << a.findings.front();
  for (const auto& f : a.findings) EXPECT_EQ(f.find("restarted from a space-filling design"), std::string::npos) << f;
  for (const auto& p : a.effect_parameters) EXPECT_DOUBLE_EQ(p.value, a.fit.parameter(p.name).value);
}

// The restart itself (refit_restart.hpp), on a refit made to stop short: started deep on the
// clamp's flat side (c0 = 0, c1 = −100: c(v) = 0 at every tested speed), a local optimiser has no
// slope to follow. The restart runs a space-filling design of 4 points per parameter and keeps
// whichever refit ends lower; a refit that did not stop short is left alone.
TEST(ReproduceStandin, ARefitStuckOnTheClampsFlatSideIsRestartedAndTheLowerRefitKept) {
  const auto& r = shared().r;
  DiagnosisOptions dopt;
  dopt.effects = r.plan.diagnosis_effects;
  auto exec = reprotest::executor();
  int refits = 0;
  double restarted_chi2 = 0.0;
  const auto refit = [&](const Job& j) {
    ++refits;
    const int p = static_cast<int>(r.added.fit.free_parameters.size());
    EXPECT_EQ(j.optimiser.method, "global");
    EXPECT_EQ(j.optimiser.local, "bobyqa");
    EXPECT_EQ(j.optimiser.points, 4 * p);
    EXPECT_EQ(j.optimiser.max_evaluations, 4 * p + r.added.job.optimiser.max_evaluations);
    FitResult f = run_fit(j, *exec);
    restarted_chi2 = f.chi2;
    return f;
  };
  AddEffectResult kept = r.added;
  EXPECT_FALSE(restart_short_refit(kept, r.baseline, dopt, refit));
  EXPECT_EQ(refits, 0);

  AddEffectResult a = r.added;
  Job flat = a.job;
  flat.parameters.set_value("damping_c0", 0.0);
  flat.parameters.set_value("damping_c1", -100.0);
  adopt_refit(a, flat, run_fit(flat, *exec), r.baseline, dopt);
  ASSERT_GT(a.predicted_drop, 0.0);
  ASSERT_LT(a.drop_ratio, kRestartBelowDropRatio) << "the flat-side start should leave the refit short";
  const double stuck_chi2 = a.fit.chi2;
  EXPECT_TRUE(restart_short_refit(a, r.baseline, dopt, refit));
  EXPECT_EQ(refits, 1);
  EXPECT_DOUBLE_EQ(a.fit.chi2, std::min(stuck_chi2, restarted_chi2));
  EXPECT_EQ(a.start.chosen == "design_restart", restarted_chi2 < stuck_chi2);
  std::cout << "stuck refit chi2 " << stuck_chi2 << ", design restart " << restarted_chi2 << "\n";
}

// When the restarted refit is the better one, everything the result says is its own (adopt_refit):
// the refit here stands in for a design that found the line (it is the pipeline's own refit).
TEST(ReproduceStandin, AKeptRestartLeavesNothingOfTheStuckRefit) {
  const auto& r = shared().r;
  DiagnosisOptions dopt;
  dopt.effects = r.plan.diagnosis_effects;
  auto exec = reprotest::executor();
  AddEffectResult a = r.added;
  Job flat = a.job;
  flat.parameters.set_value("damping_c0", 0.0);
  flat.parameters.set_value("damping_c1", -100.0);
  adopt_refit(a, flat, run_fit(flat, *exec), r.baseline, dopt);
  ASSERT_LT(a.drop_ratio, kRestartBelowDropRatio);
  EXPECT_TRUE(restart_short_refit(a, r.baseline, dopt, [&](const Job&) { return r.added.fit; }));
  EXPECT_EQ(a.start.chosen, "design_restart");
  EXPECT_DOUBLE_EQ(a.fit.chi2, r.added.fit.chi2);
  EXPECT_DOUBLE_EQ(a.drop_ratio, r.added.drop_ratio);
  EXPECT_DOUBLE_EQ(a.after.weighted_ss, r.added.fit.chi2);
  EXPECT_DOUBLE_EQ(a.rows_ss_after, r.added.fit.chi2);
  bool said = false;
  for (const auto& f : a.findings) said = said || f.find("restarted from a space-filling design") != std::string::npos;
  EXPECT_TRUE(said);
  for (const auto& p : a.effect_parameters) EXPECT_DOUBLE_EQ(p.value, r.added.fit.parameter(p.name).value);
}

TEST(ReproduceStandin, ReportFilesAreWritten) {
  const auto out = shared().dir / "out";
  for (const char* f : {"report.json", "report.md", "report.html", "static/fit.json", "dynamic/fit.json",
                        "diagnosis/fit.json", "diagnosis/diagnosis.json", "dynamic/add_damping_line/fit.json"})
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
  const auto j = read_json_file((out / "report.json").string());
  EXPECT_EQ(j["format"], "tilth.reproduction/1");
  EXPECT_EQ(j["derived"][0]["name"], "Kn_N_m");
  // The page opens with the summary: each stage's verdict by its p-value, the first-ranked effect,
  // the RMS whitened residual before and after the added effect, the final fitted values.
  auto slurp = [](const std::filesystem::path& p) {
    std::ifstream in(p);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  const std::string md = slurp(out / "report.md"), html = slurp(out / "report.html");
  const auto summary = md.find("| plan | " + shared().r.plan.name + " (fidelity standin) |");
  ASSERT_NE(summary, std::string::npos) << md.substr(0, 2000);
  EXPECT_LT(summary, md.find("## "));
  const auto& r = shared().r;
  EXPECT_NE(md.find(std::string("| verdict, static stage | **fit ") + (r.static_fit.p_value >= 0.05 ? "acceptable" : "not acceptable")),
            std::string::npos);
  EXPECT_NE(md.find("| verdict, dynamic baseline | **fit not acceptable**"), std::string::npos);
  EXPECT_NE(md.find(fmt::format("| RMS whitened residual | {:.3g} before → {:.3g} with damping_line", r.added.before.rms,
                                r.added.after.rms)),
            std::string::npos);
  EXPECT_NE(md.find("| missing effect | `damping_line` ranked first: **significant**"), std::string::npos);
  EXPECT_NE(html.find(fmt::format("<tr id=\"summary-param-E_c\" data-key=\"param-E_c\" data-value=\"{}\"",
                                  fmt::format("{:.17g}", r.added.fit.parameter("E_c").value))),
            std::string::npos);
  EXPECT_NE(html.find("Fidelity <strong>standin</strong>"), std::string::npos) << "Markdown rendered";
}

}  // namespace
