// Where `--add` starts its refit (refit_start.hpp): the one-step start is kept unless it is worse
// than the baseline; then the joint linearised step (the effect and the re-tuning together) is
// tried and the better of the two taken.
#include <gtest/gtest.h>

#include <cmath>

#include "test_diag_support.hpp"
#include "tilth/calibration/diagnosis/add_effect.hpp"
#include "tilth/calibration/diagnosis/diagnosis.hpp"

using namespace tilth::calibration;

namespace {
struct Added {
  diagtest::Fitted f;
  AddEffectResult a;
};

Added add_to_planted(const std::string& effect, const std::map<std::string, double>& strength, std::uint64_t seed) {
  diagtest::register_all();
  const auto dir = diagtest::temp_dir("refit_start_" + effect);
  auto truth = diagtest::soil();
  for (const auto& [k, v] : strength) truth[k] = v;
  const auto data = diagtest::write_draft_data(dir, truth, seed);
  auto exec = diagtest::executor();
  Added out{diagtest::fit_job(diagtest::write_job(dir, data, {"gamma_kg_m3"}), *exec), {}};
  out.a = add_effect(out.f.job, out.f.fit, effect, *exec);
  return out;
}
}  // namespace

// Strong rolling resistance: the baseline raised the bulk density to absorb part of it, so the
// effect at its one-step estimate on top of that density overshoots (objective about twice the
// baseline's, measured). The joint step lowers the density with it.
TEST(RefitStart, AStartThatCountsTheMissTwiceGivesWayToTheJointStep) {
  const Added x = add_to_planted("rolling_resistance", {{"rolling_mu_r", 0.2}}, 11);
  const RefitStart& s = x.a.start;
  EXPECT_EQ(s.objective_baseline, x.f.fit.objective);
  EXPECT_GT(s.objective_one_step, s.objective_baseline);
  ASSERT_TRUE(std::isfinite(s.objective_joint_step));
  EXPECT_LT(s.objective_joint_step, s.objective_one_step);
  EXPECT_EQ(s.chosen, "joint_step");
  // The joint step moves the re-tuned density down from the baseline's (the effect now carries
  // what the density had absorbed) and starts the effect at its one-step value.
  EXPECT_LT(s.values.at("gamma_kg_m3"), x.f.fit.parameter("gamma_kg_m3").value);
  EXPECT_EQ(s.values.at("rolling_mu_r"), x.a.candidate.parameters.at(0).start);
  bool said = false;
  for (const auto& f : x.a.findings) said = said || f.find("the refit starts from the joint step") != std::string::npos;
  EXPECT_TRUE(said);
  EXPECT_EQ(before_after_json(x.a, x.f.fit).at("refit_start").at("chosen"), "joint_step");
  EXPECT_LE(x.a.after.rms, 1.5);
  EXPECT_GT(x.a.drop_ratio, 0.5);
  EXPECT_LT(x.a.drop_ratio, 2.0);
}

// A strong damping line: the one-step start already beats the baseline, so it is kept and no
// joint step is evaluated (a refit that worked before runs exactly as before).
TEST(RefitStart, AOneStepStartBetterThanTheBaselineIsKept) {
  const Added x = add_to_planted("damping_line", {{"damping_c0", 60.0}, {"damping_c1", -14.0}}, 11);
  const RefitStart& s = x.a.start;
  EXPECT_LT(s.objective_one_step, s.objective_baseline);
  EXPECT_EQ(s.chosen, "one_step");
  EXPECT_TRUE(std::isnan(s.objective_joint_step));
  EXPECT_TRUE(s.finding.empty());
  for (const auto& c : x.a.candidate.parameters) EXPECT_EQ(s.values.at(c.name), c.start);
}
