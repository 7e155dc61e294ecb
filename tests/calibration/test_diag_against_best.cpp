// The conditional tests of the runner-up against the best (diagnosis.cpp, conditional_p_value).
// Two effects whose signatures are the same on the data explain the same misfit: the ranking
// between them is a coin toss, and the diagnosis must say that the data cannot tell them apart
// instead of letting the order speak. Two effects that are both planted act differently: each
// explains a significant part beyond the other, and the diagnosis says the data may lack both.
// Deterministic analytic surrogate, 2% noise, bulk density re-tuned (as test_diag_effects_ranked).
#include <gtest/gtest.h>

#include <algorithm>

#include "test_diag_support.hpp"
#include "tilth/calibration/diagnosis/diagnosis.hpp"

using namespace tilth::calibration;

namespace {

// Two test-only effects with one signature: each scales the soil's cohesion by (1 + k).
void register_cohesion_twins() {
  for (const std::string name : {"test_cohesion_twin_a", "test_cohesion_twin_b"}) {
    diagtest::OneParameter o{name, name + "_k", "tests/calibration/test_diag_against_best.cpp: cohesion x (1 + k), the "
                             "same signature as its twin", 0.0, 2.0, 0.0, 0.05};
    o.covariates = {"depth_m"};
    const std::string pname = o.parameter;
    o.surrogate = [pname](SurrogateContext& ctx) { ctx.base["cohesion_Pa"] *= 1.0 + effect_parameter(ctx.request, pname); };
    diagtest::register_one_parameter_effect(o);
  }
}

Diagnosis diagnose_planted(const std::map<std::string, double>& strength, std::uint64_t seed,
                           const std::vector<std::string>& effects) {
  diagtest::register_all();
  register_cohesion_twins();
  const auto dir = diagtest::temp_dir("against_best");
  auto truth = diagtest::soil();
  for (const auto& [k, v] : strength) truth[k] = v;
  const auto data = diagtest::write_draft_data(dir, truth, seed);
  const auto job = diagtest::write_job(dir, data, {"gamma_kg_m3"});
  auto exec = diagtest::executor();
  const auto f = diagtest::fit_job(job, *exec);
  DiagnosisOptions opt;
  opt.effects = effects;
  Diagnosis d = diagtest::diagnose_printed(f, *exec, opt);
  return d;
}

bool has_finding(const Diagnosis& d, const std::string& text) {
  return std::any_of(d.findings.begin(), d.findings.end(), [&](const std::string& s) { return s.find(text) != std::string::npos; });
}

}  // namespace

TEST(DiagnosisAgainstBest, TwinSignaturesAreReportedAsIndistinguishable) {
  const Diagnosis d = diagnose_planted({{"test_cohesion_twin_a_k", 0.5}}, 6101,
                                       {"test_cohesion_twin_a", "test_cohesion_twin_b", "damping_line"});
  ASSERT_GE(d.candidates.size(), 2u);
  const Candidate& best = d.candidates[0];
  const Candidate& second = d.candidates[1];
  // Both twins explain the misfit; which one is first is a tie (same Z, same statistic).
  EXPECT_TRUE(best.significant);
  EXPECT_TRUE(second.significant);
  EXPECT_NE(best.effect.find("test_cohesion_twin"), std::string::npos);
  EXPECT_NE(second.effect.find("test_cohesion_twin"), std::string::npos);
  EXPECT_NEAR(best.test.LM, second.test.LM, 1e-6 * best.test.LM);
  // Beyond each other they explain nothing: identical columns leave no score at all.
  EXPECT_TRUE(second.tested_against_best);
  EXPECT_GT(second.p_beyond_best, 0.5);
  EXPECT_GT(second.p_best_beyond, 0.5);
  EXPECT_TRUE(second.indistinguishable_from_best);
  EXPECT_TRUE(has_finding(d, "the data cannot tell"));
}

TEST(DiagnosisAgainstBest, TwoPlantedEffectsAreEachSignificantBeyondTheOther) {
  const Diagnosis d = diagnose_planted({{"damping_c0", 30.0}, {"damping_c1", -8.0}, {"test_cohesion_twin_a_k", 0.5}}, 6102,
                                       {"test_cohesion_twin_a", "damping_line"});
  ASSERT_EQ(d.candidates.size(), 2u);
  const Candidate& second = d.candidates[1];
  EXPECT_TRUE(d.candidates[0].significant);
  EXPECT_TRUE(second.significant);
  ASSERT_TRUE(second.tested_against_best);
  EXPECT_LT(second.p_beyond_best, 0.01);
  EXPECT_LT(second.p_best_beyond, 0.01);
  EXPECT_FALSE(second.indistinguishable_from_best);
  EXPECT_TRUE(has_finding(d, "the data may lack both"));
}

// Planted: the damping line alone. A cohesion gain also correlates with the low-speed miss and
// passes Bonferroni on its own (measured: p 2.9e-36), but with the damping line free it explains
// nothing more (measured p 0.12), while the damping line explains much beyond it: a runner-up,
// not a second missing effect.
TEST(DiagnosisAgainstBest, ACorrelatedRunnerUpExplainsNothingBeyondTheBest) {
  const Diagnosis d = diagnose_planted({{"damping_c0", 30.0}, {"damping_c1", -8.0}}, 6103,
                                       {"test_cohesion_twin_a", "damping_line"});
  ASSERT_EQ(d.candidates.size(), 2u);
  EXPECT_EQ(d.candidates[0].effect, "damping_line");
  EXPECT_TRUE(d.candidates[0].significant);
  const Candidate& second = d.candidates[1];
  ASSERT_TRUE(second.significant);
  ASSERT_TRUE(second.tested_against_best);
  EXPECT_GE(second.p_beyond_best, 0.01);
  EXPECT_LT(second.p_best_beyond, 1e-6);
  EXPECT_FALSE(second.indistinguishable_from_best);
  EXPECT_TRUE(has_finding(d, "test_cohesion_twin_a explains nothing significant beyond damping_line"));
}
