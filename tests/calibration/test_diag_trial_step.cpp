// Trial steps (trial_step.hpp) on a case built so that the score test's straight line misleads.
//
// The soil bin's analytic draft plus two test-only effects, in units of 2% of the baseline draft
// (about the data's σ), along sign patterns over the 6 × 5 grid of speeds and depths that each sum
// to zero (u1, u2 over speed, u3 over depth):
//   test_curved (the truth):  a u1 + G a²/(a² + a0²) u2, G = 20, a0 = 0.5: a switch that turns on
//                             (a Hill law, like a bridge that forms and then saturates). At the
//                             registered step a = 0.002 its difference is u1 + 0.16 u2, mostly u1;
//                             at the planted a = 2 the u2 term is 19 times larger, and beyond it
//                             hardly grows, so an overshooting one-step estimate does no harm;
//   test_mimic:               b (u2 + 0.7 u3): linear, and along most of the planted miss.
// The score test therefore predicts a far larger drop for the mimic and ranks it first; the curved
// law's run at its one-step estimate leaves only a small part of the baseline's weighted SS, which
// puts the truth first. Measured: baseline weighted SS 9,226; predicted drops 758 (curved) and 5,335
// (mimic); the runs reach 1,988 (curved, against 8,468 predicted) and 3,933 (mimic, 3,891
// predicted). Without the trial steps (DiagnosisOptions::trial_steps = false) the same
// data keep the mimic first.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "test_diag_support.hpp"
#include "tilth/calibration/diagnosis/diagnosis.hpp"
#include "tilth/calibration/diagnosis/trial_step.hpp"
#include "tilth/calibration/simulation.hpp"

using namespace tilth::calibration;

namespace {

constexpr double kG = 20.0, kA0 = 0.5, kPlantedA = 2.0;

double param(const SimulationRequest& r, const std::string& name) {
  const auto it = r.parameters.find(name);
  return it == r.parameters.end() ? 0.0 : it->second;
}


// Sign patterns over the speeds (u1, u2) and depths (u3) of diagtest's grid; each sums to zero.
double u1(std::size_t k) { return k % 2 == 0 ? 1.0 : -1.0; }
double u2(std::size_t k) {
  constexpr double p[6] = {1, 1, -1, -1, 0, 0};
  return p[k];
}
double u3(std::size_t j) {
  constexpr double p[5] = {1, -1, 0, -1, 1};
  return p[j];
}

SimulationResult curved_draft(const SimulationRequest& r, int threads) {
  SimulationResult res = diagtest::analytic_draft_without(r, threads, {"test_curved_a", "test_mimic_b"});
  if (!res.ok) return res;
  const std::size_t k = diagtest::index_of(diagtest::kSpeeds, r.scenario.at("speed_m_s").get<double>());
  const std::size_t j = diagtest::index_of(diagtest::kDepths, r.scenario.at("depth_m").get<double>());
  const double a = param(r, "test_curved_a"), b = param(r, "test_mimic_b");
  auto& draft = res.observables.at("draft_N");
  const double sigma = 0.02 * draft.value;
  draft.value += sigma * (a * u1(k) + kG * a * a / (a * a + kA0 * kA0) * u2(k) + b * (u2(k) + 0.7 * u3(j)));
  return res;
}

// The same model, but a run with the curved effect beyond a = 1 fails, as a DEM cut that finds no
// steady state does: the sensitivity run at the step works, the trial run does not.
SimulationResult curved_draft_failing_beyond_one(const SimulationRequest& r, int threads) {
  if (param(r, "test_curved_a") > 1.0) {
    SimulationResult res;
    res.ok = false;
    res.error = "no steady state (test)";
    return res;
  }
  return curved_draft(r, threads);
}

// As above, but the run fails only at the slowest speed: most of the trial can still be weighed.
SimulationResult curved_draft_failing_at_the_slowest(const SimulationRequest& r, int threads) {
  if (param(r, "test_curved_a") > 1.0 && r.scenario.at("speed_m_s").get<double>() == diagtest::kSpeeds[0]) {
    SimulationResult res;
    res.ok = false;
    res.error = "no steady state (test, slowest speed)";
    return res;
  }
  return curved_draft(r, threads);
}

void register_test_effect(const std::string& name, const std::string& parameter, double upper, double step) {
  diagtest::register_one_parameter_effect({name, parameter, "tests/calibration/test_diag_trial_step.cpp", 0.0, upper, 0.0, step});
}

struct Outcome {
  Diagnosis with, without;
};

Outcome diagnose_both(const std::string& fit_simulator = "test.curved_draft") {
  diagtest::register_all();
  register_simulator("test.curved_draft", curved_draft);
  register_simulator("test.curved_draft_failing", curved_draft_failing_beyond_one);
  register_simulator("test.curved_draft_failing_slowest", curved_draft_failing_at_the_slowest);
  register_test_effect("test_curved", "test_curved_a", 10.0, 0.002);
  register_test_effect("test_mimic", "test_mimic_b", 100.0, 0.5);
  const auto dir = diagtest::temp_dir("trial_step");
  auto truth = diagtest::soil();
  truth["test_curved_a"] = kPlantedA;
  const auto data = diagtest::write_draft_data(dir, truth, 8101, 0.02, diagtest::registered("test.curved_draft"));
  const auto job = diagtest::write_job(dir, data, {"gamma_kg_m3"}, fit_simulator);
  auto exec = diagtest::executor();
  const auto f = diagtest::fit_job(job, *exec);
  DiagnosisOptions on;
  on.effects = {"test_curved", "test_mimic"};
  on.generic_tests = false;
  DiagnosisOptions off = on;
  off.trial_steps = false;
  Outcome o{diagnose(f.job, f.fit, *exec, on), diagnose(f.job, f.fit, *exec, off)};
  return o;
}

}  // namespace

TEST(TrialSteps, ALawTheStraightLineUnderStatesIsRankedByWhatItsRunReaches) {
  const Outcome o = diagnose_both();
  // The score test alone is misled: both significant, the mimic first.
  ASSERT_EQ(o.without.candidates.size(), 2u);
  EXPECT_EQ(o.without.candidates[0].effect, "test_mimic") << diagnosis_summary_text(o.without);
  for (const auto& c : o.without.candidates) {
    EXPECT_TRUE(c.significant) << c.effect;
    EXPECT_FALSE(c.trial.run) << c.effect;
  }
  const Candidate& curved = candidate(o.with, "test_curved");
  const Candidate& mimic = candidate(o.with, "test_mimic");
  EXPECT_GT(mimic.test.predicted_drop, 3 * curved.test.predicted_drop);

  // With the trials: the truth first, and the reasons recorded.
  ASSERT_EQ(o.with.candidates.size(), 2u);
  EXPECT_EQ(o.with.candidates[0].effect, "test_curved") << diagnosis_summary_text(o.with);
  EXPECT_EQ(o.with.candidates[0].rank, 1);
  std::cout << diagnosis_summary_text(o.with);
  EXPECT_TRUE(o.with.trial_reranked);
  ASSERT_TRUE(curved.trial.run);
  ASSERT_TRUE(mimic.trial.run);
  // The curved law's run reaches far below its straight-line prediction; the linear mimic's lands on it.
  EXPECT_LT(curved.trial.weighted_ss, 0.5 * (o.with.rss - curved.test.predicted_drop));
  EXPECT_NEAR(mimic.trial.weighted_ss, o.with.rss - mimic.test.predicted_drop, 0.05 * o.with.rss);
  EXPECT_LT(curved.trial.weighted_ss, mimic.trial.weighted_ss);
  // The secant through each trial (the trial's change less the re-tuning's JΔθ) replaces the small
  // step's straight line as the prediction: for the linear mimic the two agree, for the curved law
  // the secant predicts beyond its own trial (the refit goes on down the chord).
  ASSERT_TRUE(std::isfinite(curved.trial.secant_delta_bic));
  ASSERT_TRUE(std::isfinite(mimic.trial.secant_delta_bic));
  EXPECT_NEAR(mimic.trial.secant_drop, mimic.test.predicted_drop, 0.05 * mimic.test.predicted_drop);
  EXPECT_GT(curved.trial.secant_drop, o.with.rss - curved.trial.weighted_ss);
  EXPECT_DOUBLE_EQ(ranking_delta_bic(curved), std::min(curved.trial.delta_bic, curved.trial.secant_delta_bic));
  // The trial point is the effect at its clamped one-step estimate.
  EXPECT_DOUBLE_EQ(curved.trial.point.at("test_curved_a"), curved.parameters[0].start);
  // Cost: the sensitivity run and the trial, 2 evaluations for the one parameter.
  EXPECT_LE(curved.evaluations, 2u);
  EXPECT_LE(mimic.evaluations, 2u);
  bool said = false;
  for (const auto& f : o.with.findings) said = said || f.find("trial steps") != std::string::npos;
  EXPECT_TRUE(said);
  // The mimic is straight: its run reached what its line predicted, so it cannot go much past its
  // trial, and the curved law's lead is settled; `--add best` refits the first alone.
  EXPECT_LT(straight_line_miss(mimic), mimic.trial.weighted_ss - curved.trial.weighted_ss);
  EXPECT_FALSE(mimic.order_unsettled);
  EXPECT_EQ(o.with.refit_to_settle, std::vector<std::string>{"test_curved"});
}

// A trial run that fails at some points is weighed on the rows every trial succeeded on, the
// baseline's SS taken on the same rows: the curved law still comes first, and the finding says on
// how many rows the trials were compared.
TEST(TrialSteps, ATrialThatFailsAtSomePointsIsComparedOnTheRowsEveryTrialCouldWeigh) {
  const Outcome o = diagnose_both("test.curved_draft_failing_slowest");
  ASSERT_EQ(o.with.candidates.size(), 2u);
  EXPECT_EQ(o.with.candidates[0].effect, "test_curved") << diagnosis_summary_text(o.with);
  EXPECT_TRUE(o.with.trial_reranked);
  const int all_rows = static_cast<int>(o.with.rows.rows.size());
  int slowest_rows = 0;  // every observable of every depth at 0.8 m/s
  for (const auto& row : o.with.rows.rows) slowest_rows += row.covariates.at("speed_m_s") == diagtest::kSpeeds[0];
  ASSERT_GT(slowest_rows, 0);
  for (const auto& c : o.with.candidates) {
    ASSERT_TRUE(c.trial.run) << c.effect;
    EXPECT_EQ(c.trial.rows_compared, all_rows - slowest_rows) << c.effect;
    EXPECT_LT(c.trial.baseline_ss, o.with.rss) << c.effect;
    EXPECT_LT(c.trial.weighted_ss, c.trial.baseline_ss) << c.effect;
  }
  EXPECT_LT(candidate(o.with, "test_curved").trial.weighted_ss, candidate(o.with, "test_mimic").trial.weighted_ss);
  bool failed = false, compared = false;
  for (const auto& f : o.with.findings) {
    failed = failed || f.find("no steady state (test, slowest speed)") != std::string::npos;
    compared = compared || f.find("compared on the " + std::to_string(all_rows - slowest_rows) + " of " +
                                  std::to_string(all_rows) + " tested rows") != std::string::npos;
  }
  EXPECT_TRUE(failed);
  EXPECT_TRUE(compared) << diagnosis_summary_text(o.with);
}

// A trial run that fails on every row leaves the score test's order, with every candidate's trial
// unset, and a finding that names the failed run; the ranking still comes out.
TEST(TrialSteps, AFailedTrialRunKeepsTheScoreTestsOrderAndSaysWhy) {
  const Outcome o = diagnose_both("test.curved_draft_failing");
  ASSERT_EQ(o.with.candidates.size(), 2u);
  EXPECT_EQ(o.with.candidates[0].effect, "test_mimic");
  EXPECT_EQ(o.with.candidates[0].rank, 1);
  EXPECT_FALSE(o.with.trial_reranked);
  for (const auto& c : o.with.candidates) {
    EXPECT_FALSE(c.trial.run) << c.effect;
    EXPECT_LE(c.evaluations, 2u) << c.effect;
  }
  bool said = false;
  for (const auto& f : o.with.findings)
    said = said || (f.find("trial run of test_curved failed") != std::string::npos &&
                    f.find("no steady state (test)") != std::string::npos);
  EXPECT_TRUE(said) << diagnosis_summary_text(o.with);
}
