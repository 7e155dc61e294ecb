// Acceptance on the analytic surrogates: for each registered effect, data generated with it on at a
// stated strength with 2% noise; the baseline fit (static soil parameters fixed, bulk density
// re-tuned) misses; the diagnosis ranks the true effect first with p < 0.01; after --add the RMS
// whitened residual is ≤ 1.5 and the actual drop is within a factor of two of the predicted one.
#include <gtest/gtest.h>

#include "test_diag_support.hpp"
#include "tilth/calibration/diagnosis/add_effect.hpp"
#include "tilth/calibration/diagnosis/diagnosis.hpp"

using namespace tilth::calibration;

namespace {
struct Case {
  std::string effect;
  std::map<std::string, double> strength;
};

void run_case(const Case& c, std::uint64_t seed, bool check_intervals = true) {
  diagtest::register_all();
  const auto dir = diagtest::temp_dir(c.effect);
  auto truth = diagtest::soil();
  for (const auto& [k, v] : c.strength) truth[k] = v;
  const auto data = diagtest::write_draft_data(dir, truth, seed);
  const auto job = diagtest::write_job(dir, data, {"gamma_kg_m3"});
  auto exec = diagtest::executor();
  const auto f = diagtest::fit_job(job, *exec);
  // The baseline misses: its χ² is far beyond the noise level.
  EXPECT_LT(f.fit.p_value, 1e-4) << c.effect;
  const Diagnosis d = diagnose(f.job, f.fit, *exec);
  if (check_intervals) std::cout << diagnosis_summary_text(d);
  ASSERT_FALSE(d.candidates.empty());
  const Candidate& top = d.candidates.front();
  EXPECT_EQ(top.effect, c.effect) << diagnosis_summary_text(d);
  EXPECT_EQ(top.rank, 1);
  EXPECT_LT(top.test.p_value, 0.01);
  EXPECT_TRUE(top.significant);
  // Cost: at most 2 model evaluations per parameter of each candidate, in one batch.
  for (const auto& k : d.candidates) EXPECT_LE(k.evaluations, 2 * k.parameters.size()) << k.effect;

  const AddEffectResult a = add_effect(f.job, f.fit, c.effect, *exec);
  if (check_intervals) std::cout << before_after_markdown(a);
  EXPECT_LE(a.after.rms, 1.5) << c.effect;
  EXPECT_LT(a.after.rms, a.before.rms);
  EXPECT_GT(a.drop_ratio, 0.5) << c.effect;
  EXPECT_LT(a.drop_ratio, 2.0) << c.effect;
  // The secant through the one-step start's run (secant_prediction.hpp) is a prediction as well,
  // and must be at least as good a guide: within the same factor of two.
  ASSERT_TRUE(std::isfinite(a.predicted_drop_secant)) << a.secant_note;
  EXPECT_GT(a.drop_ratio_secant, 0.5) << c.effect;
  EXPECT_LT(a.drop_ratio_secant, 2.0) << c.effect;
  std::cout << c.effect << ": drop " << a.actual_drop << ", predicted " << a.predicted_drop << " (ratio "
            << a.drop_ratio << "), secant " << a.predicted_drop_secant << " (ratio " << a.drop_ratio_secant << ")\n";
  // The true strength lies within the reported intervals (these are 95% intervals: checked at a
  // generous 3.5σ-equivalent band, not a tuned one).
  for (const auto& p : a.effect_parameters) {
    if (!check_intervals) break;
    const double truth_v = c.strength.at(p.name);
    const double half = 0.5 * (p.interval_hi - p.interval_lo) * 3.5 / 1.96;
    EXPECT_NEAR(p.value, truth_v, half) << p.name;
  }
}
}  // namespace

TEST(EffectsRanked, DampingLine) { run_case({"damping_line", {{"damping_c0", 30.0}, {"damping_c1", -8.0}}}, 101); }
TEST(EffectsRanked, RollingResistance) { run_case({"rolling_resistance", {{"rolling_mu_r", 0.08}}}, 102); }
TEST(EffectsRanked, Capillary) { run_case({"capillary", {{"capillary_water", 0.06}}}, 103); }
TEST(EffectsRanked, ToolFriction) { run_case({"tool_friction", {{"tool_mu_ratio", 1.4}}}, 104); }

// Not the strengths above: unseen data come at any strength. Each effect at two or three others,
// on three noise draws, with the same acceptance (first, p < 0.01, RMS ≤ 1.5, drop within ×2).
// Strengths are chosen so that the baseline misses (χ² p < 1e-4); weaker ones leave nothing to
// find. No interval check here: the capillary cohesion χ(w) = (w/0.1)e^(1−w/0.1) peaks at w = 0.1,
// so w = 0.15 has a twin below 0.1 that fits as well (the refit finds 0.04–0.08).
// Before BOBYQA's start was kept near a bound (optimisers.cpp, bobyqa_steps), the weak line
// (15, −3) failed on every draw: the start c0 = 16 was moved to 30, and the refit ended at c1 −39
// with 9% of the predicted drop.
TEST(EffectsRanked, AcrossStrengthsAndNoiseDraws) {
  const std::vector<Case> cases = {
      {"damping_line", {{"damping_c0", 15.0}, {"damping_c1", -3.0}}},
      {"damping_line", {{"damping_c0", 60.0}, {"damping_c1", -14.0}}},
      {"damping_line", {{"damping_c0", 5.0}, {"damping_c1", 6.0}}},
      {"rolling_resistance", {{"rolling_mu_r", 0.2}}},
      {"capillary", {{"capillary_water", 0.15}}},
      {"tool_friction", {{"tool_mu_ratio", 0.6}}},
      {"tool_friction", {{"tool_mu_ratio", 2.0}}},
  };
  for (const Case& c : cases)
    for (std::uint64_t seed : {11u, 12u, 13u}) {
      SCOPED_TRACE(c.effect + " at " + std::to_string(c.strength.begin()->second) + ", seed " + std::to_string(seed));
      run_case(c, seed, false);
    }
}
