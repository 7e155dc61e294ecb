// The paper's calibration on the DEM itself (issue 7's CI checks): `tilth reproduce --fidelity
// reduced` as the demo runs it, on the committed plan and data (experiments_data/reference/
// reproduce_reduced.json; synthetic, the paper's final values with c(v) = 31.5 − 13.6 v on the
// soil bin only). One pipeline run (about 1,200 reduced simulations, label slow) is shared by all
// assertions; each compares a fitted value with the planted one, which the pipeline never sees.
#include <gtest/gtest.h>

#include <cmath>

#include "test_reproduce_support.hpp"

using namespace tilth::calibration;

namespace {

const reprotest::PlanRun& shared() {
  static const reprotest::PlanRun s = reprotest::run_in_temp("reduced_dem", [](const std::filesystem::path&) {
    register_reproduce_simulators();
    return reprotest::source("experiments_data/reference/reproduce_reduced.json").string();
  });
  return s;
}

const nlohmann::json& row(const std::string& name, const std::string& stage_prefix) {
  return reprotest::report_row(shared().r.report, name, stage_prefix);
}

double off(const nlohmann::json& p) { return p["value"].get<double>() / p["planted"].get<double>() - 1.0; }

// Issue 7: E_c and τ̄ within 5% of the paper's, each inside its reported interval (μ is held at
// the 0.6 every table of the paper states, as the paper held it).
TEST(ReproduceReducedDem, StaticStageRecoversEcAndTauWithinFivePercentInsideTheirIntervals) {
  for (const char* name : {"E_c", "pb_tau"}) {
    const auto& p = row(name, "static");
    EXPECT_LT(std::fabs(off(p)), 0.05) << p.dump();
    EXPECT_TRUE(p["planted_in_interval"].get<bool>()) << p.dump();
  }
}

TEST(ReproduceReducedDem, UndampedBaselineUnderPredictsTheLowSpeedDraftAndDampingRanksFirst) {
  const auto& r = shared().r;
  const auto& draft = r.report["draft"];
  ASSERT_EQ(draft.size(), 6u);
  for (std::size_t i : {0u, 1u})
    EXPECT_LT(draft[i]["baseline"].get<double>(), draft[i]["measured"].get<double>() - 2 * draft[i]["sigma"].get<double>())
        << draft[i].dump();
  // The baseline's own fit: beyond 3σ and more than
  // 10% low at 0.8 and 1.1 m/s (c = 20.6 and 16.5 Ns/m there); above 2.32 m/s the line is clamped
  // at zero, so the undamped model has nothing to miss at 2.8 and 4.1 m/s.
  ASSERT_EQ(r.baseline.points.size(), 6u);
  for (std::size_t i : {0u, 1u}) {
    EXPECT_GT(r.baseline.points[i].residual, 3.0) << r.baseline.points[i].label;
    EXPECT_LT(r.baseline.points[i].prediction, 0.9 * r.baseline.points[i].measured) << r.baseline.points[i].label;
  }
  for (std::size_t i : {4u, 5u}) EXPECT_LT(std::fabs(r.baseline.points[i].residual), 2.0) << r.baseline.points[i].label;
  ASSERT_FALSE(r.diagnosis.candidates.empty());
  EXPECT_GT(r.diagnosis.candidates.front().parameters.at(0).one_step, 0.0) << "the one-step c0 switches damping on";
  EXPECT_EQ(r.diagnosis.candidates.front().effect, "damping_line");
  EXPECT_EQ(r.diagnosis.candidates.front().rank, 1);
  EXPECT_TRUE(r.diagnosis.candidates.front().significant);
  EXPECT_LT(r.diagnosis.candidates.front().p_bonferroni, 0.01);
  EXPECT_EQ(r.effect, "damping_line");
}

TEST(ReproduceReducedDem, RefitRecoversTheDampingLineAndEcInsideTheirIntervals) {
  for (const char* name : {"damping_c0", "damping_c1", "E_c"}) {
    const auto& p = row(name, "refit");
    EXPECT_TRUE(p["planted_in_interval"].get<bool>()) << p.dump();
  }
  EXPECT_LT(std::fabs(off(row("E_c", "refit"))), 0.05);
}

// Issue 7's c0 and c1 within 5% is beyond what these data resolve (docs/measurements.md):
// the report must say so, with the half-width and the information a 5% recovery needs, for every
// final value that misses 5% inside its interval.
TEST(ReproduceReducedDem, TheReportStatesWhatTheDataResolveAgainstThePapers5Percent) {
  const auto coarse = reprotest::check_resolution_statement(shared().r.report);
  for (const auto& name : coarse) {
    const auto& p = row(name, "refit");
    EXPECT_GT(p["information_for_5pct"].get<double>(), 1.0) << p.dump();
  }
}

TEST(ReproduceReducedDem, DraftErrorFallsToTheNoiseAndTheDropIsThePredictedOne) {
  const auto& a = shared().r.added;
  EXPECT_LE(a.after.rms, 1.5);
  EXPECT_LT(a.after.rms, a.before.rms);
  EXPECT_GT(a.drop_ratio, 0.5);
  EXPECT_LT(a.drop_ratio, 2.0);
  // The paper's 1–4% per speed where the noise allows it: beyond 4% only within 2 noise units.
  for (const auto& d : shared().r.report["draft"]) {
    const bool within = std::fabs(d["error_after"].get<double>()) <= 0.04;
    EXPECT_TRUE(within || std::fabs(d["after_in_noise_units"].get<double>()) <= 2.0) << d.dump();
  }
}

}  // namespace
