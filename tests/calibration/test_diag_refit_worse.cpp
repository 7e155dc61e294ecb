// A refit that ends worse than the baseline is said so, not reported as the effect's result. The
// model is nested: with the effect at its neutral value it IS the baseline, so a refit worse than
// the baseline means the optimiser failed (a chaotic objective, too small a budget, a start on
// the wrong side of a non-linearity), and its parameters must not be read as a fit. Constructed
// case: rolling resistance whose draft response rises up to the diagnosis's step (μ_r = 0.01) and
// reverses steeply beyond it, data 20% above the baseline model (more than the effect can give), so
// the linear one-step start overshoots into the reversed branch (and so does the joint linearised
// start refit_start.hpp tries next), and a refit budget of one Jacobian.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "test_diag_support.hpp"
#include "test_simulator_wrappers.hpp"
#include "tilth/calibration/diagnosis/add_effect.hpp"
#include "tilth/calibration/diagnosis/design_test.hpp"
#include "tilth/calibration/diagnosis/diagnosis.hpp"
#include "tilth/calibration/simulation.hpp"

using namespace tilth::calibration;

namespace {

double reversing_factor(double mu_r) { return mu_r <= 0.01 ? 1.0 + 10.0 * mu_r : 1.1 - 60.0 * (mu_r - 0.01); }

SimulationResult reversing_rolling(const SimulationRequest& r, int threads) {
  SimulationRequest q = r;
  const double mu_r = q.parameters.count("rolling_mu_r") ? q.parameters.at("rolling_mu_r") : 0.0;
  q.parameters["rolling_mu_r"] = 0.0;
  SimulationResult res = tilth::calibration::testing::run_as("analytic.draft_effects", q, threads);
  for (auto& [name, o] : res.observables) o.value *= reversing_factor(mu_r);
  return res;
}

}  // namespace

TEST(AddEffectVerdict, RefitWorseThanTheBaselineIsFlaggedNotReportedAsAFit) {
  diagtest::register_all();
  register_simulator("test.reversing_rolling", reversing_rolling);
  const auto dir = diagtest::temp_dir("refit_worse");
  const auto base = diagtest::registered("analytic.draft_effects");
  const auto data = diagtest::write_draft_data(dir, diagtest::soil(), 501, 0.02, [base](const SimulationRequest& r) {
    auto out = base(r);
    for (auto& [k, v] : out) v *= 1.2;
    return out;
  });
  auto exec = diagtest::executor();
  const auto f = diagtest::fit_job(diagtest::write_job(dir, data, {"cohesion_Pa"}, "test.reversing_rolling"), *exec);
  Job job = f.job;
  job.optimiser.method = "lm";
  job.optimiser.max_evaluations = 4;  // one Jacobian of the two free parameters
  job.optimiser.diff_step = 0.005;
  const AddEffectResult a = add_effect(job, f.fit, "rolling_resistance", *exec);
  std::cout << "one-step start " << a.candidate.parameters.at(0).start << ", weighted SS " << a.rows_ss_before << " -> "
            << a.rows_ss_after << "\n";
  ASSERT_GT(a.candidate.parameters.at(0).start, 0.01) << "the construction needs the start past the reversal";
  EXPECT_GT(a.rows_ss_after, a.rows_ss_before);
  EXPECT_TRUE(a.refit_worse_than_baseline());
  bool said = false;
  for (const auto& s : a.findings) said = said || s.find("worse than the baseline") != std::string::npos;
  EXPECT_TRUE(said);
  EXPECT_TRUE(before_after_json(a, f.fit).at("refit_worse_than_baseline").get<bool>());
  // With the job's own budget (BOBYQA, 400 evaluations) the refit finds its way back to the rising
  // branch and beats the baseline: not flagged.
  const AddEffectResult b = add_effect(f.job, f.fit, "rolling_resistance", *exec);
  EXPECT_LT(b.rows_ss_after, b.rows_ss_before);
  EXPECT_FALSE(b.refit_worse_than_baseline());
}

// compare_added_effects on hand-built results: the order follows what the refits reached (BIC on
// the tested rows: SS_after − SS_before + q ln n), not the score test's predicted drops, and a
// refit that ended worse than the baseline is never best.
TEST(AddedEffectsCompared, TheRefitsDecideAndAFailedRefitIsNeverBest) {
  auto result = [](const std::string& name, int q, double predicted, double ss_after) {
    AddEffectResult r;
    r.effect = name;
    r.rows_n = 18;
    r.rows_n_after = 18;
    r.rows_ss_before = 277.0;
    r.rows_ss_after = ss_after;
    r.actual_drop = r.rows_ss_before - ss_after;
    r.predicted_drop = predicted;
    r.effect_parameters.resize(static_cast<std::size_t>(q));
    return r;
  };
  // Measured shape (capillary-planted DEM data): the score test favoured rolling (205.6 against
  // 129.8 predicted), the refits did not (21.2 against 47.8).
  const std::vector<AddEffectResult> v = {result("rolling_resistance", 1, 205.6, 47.8), result("capillary", 1, 129.8, 21.2),
                                          result("broken", 1, 300.0, 290.0)};
  const AddedComparison c = compare_added_effects(v);
  ASSERT_EQ(c.order.size(), 3u);
  EXPECT_EQ(v[c.order[0]].effect, "capillary");
  EXPECT_EQ(v[c.order[1]].effect, "rolling_resistance");
  EXPECT_EQ(v[c.order[2]].effect, "broken") << "a refit worse than the baseline is last";
  EXPECT_NEAR(c.delta_bic[1], 21.2 - 277.0 + std::log(18.0), 1e-9);
  EXPECT_NE(c.finding.find("refitted, capillary fits best"), std::string::npos) << c.finding;
  EXPECT_NE(c.finding.find("the score test had predicted the larger drop for rolling_resistance"), std::string::npos)
      << c.finding;
  EXPECT_NE(c.markdown.find("refit failed"), std::string::npos) << c.markdown;
  // A second parameter costs ln n: an equal fit with two parameters ranks below one with one.
  const AddedComparison d = compare_added_effects({result("two", 2, 10.0, 30.0), result("one", 1, 10.0, 30.0)});
  EXPECT_EQ(d.order[0], 1u);
}

// Through designs each refit's SS is a confirmation on a few fresh specimens: a runner-up whose
// confirmation ends lower only within the scatter of the two confirmations does not displace the
// diagnosis's first; beyond that scatter it does. Independent expectation: the confirmed
// difference's sd from the points' own prediction errors (confirmed_drop).
TEST(AddedEffectsCompared, ThroughDesignsALowerConfirmationWinsOnlyBeyondItsScatter) {
  // Six points, σ 1; the first's refit misses each by 0.96 (SS 5.5), the runner-up's by 0.85 (SS 4.3).
  auto result = [](const std::string& name, double miss, double prediction_se) {
    AddEffectResult r;
    r.effect = name;
    r.start.chosen = "design";
    r.rows_n = r.rows_n_after = 6;
    r.rows_ss_before = 35.0;
    for (int i = 0; i < 6; ++i) {
      PointResult p;
      p.measured = 10.0;
      p.sigma = 1.0;
      p.prediction_se = prediction_se;
      p.prediction = 10.0 + miss * std::sqrt(1.0 + prediction_se * prediction_se);
      r.fit.points.push_back(p);
    }
    r.rows_ss_after = 6.0 * miss * miss;
    r.actual_drop = r.rows_ss_before - r.rows_ss_after;
    r.effect_parameters.resize(1);
    return r;
  };
  // Confirmations as scattered as the reduced soil bin's (a run's scatter 1.2 σ over two sets).
  const std::vector<AddEffectResult> noisy = {result("damping_line", 0.957, 0.85), result("rolling_resistance", 0.849, 0.85)};
  const ConfirmedDrop d = confirmed_drop(noisy[0].fit, noisy[1].fit);
  ASSERT_LT(d.drop, kConfirmZ * d.sd) << "the construction needs a difference within the scatter";
  const AddedComparison kept = compare_added_effects(noisy);
  EXPECT_EQ(noisy[kept.order[0]].effect, "damping_line");
  EXPECT_NE(kept.finding.find("does not tell them apart"), std::string::npos) << kept.finding;
  // Quiet confirmations: the same SS difference now exceeds their scatter, and the refits decide.
  const std::vector<AddEffectResult> quiet = {result("damping_line", 0.957, 0.02), result("rolling_resistance", 0.849, 0.02)};
  const ConfirmedDrop dq = confirmed_drop(quiet[0].fit, quiet[1].fit);
  ASSERT_GT(dq.drop, kConfirmZ * dq.sd);
  const AddedComparison moved = compare_added_effects(quiet);
  EXPECT_EQ(quiet[moved.order[0]].effect, "rolling_resistance");
  EXPECT_NE(moved.finding.find("refitted, rolling_resistance fits best"), std::string::npos) << moved.finding;
}
