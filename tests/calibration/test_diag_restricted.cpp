// The one-sided score test (restriction.hpp, ScoreTest::restricted) and the backward-first step
// (StepRule::BackwardFirst): an estimate outside where the effect exists, or on the side of neutral
// no run measured, is not evidence for the effect.
//
// Closed forms first: with A = ZᵀMZ and b = ZᵀMr, the linearised drop at γ is 2bᵀγ − γᵀAγ; with
// γ₁ held at 0 by its constraint its best value is b₂²/A₂₂ at γ₂ = b₂/A₂₂, whatever A₁₂ is.
// Then diagnoses of analytic soil-bin draft data (2% noise) with test-only effects:
//   test_kink:     draft × (1 + 0.2 min(0, a − 1) u1), neutral a = 1, step 0.5 backward-first: a
//                  law that acts below neutral only (like the tool friction of the DEM);
//   test_positive: draft × (1 + 0.02 b u2), b ≥ 0 = neutral (a coefficient that cannot be negative).
// u1, u2 are sign patterns over the speeds that sum to zero.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "test_diag_support.hpp"
#include "tilth/calibration/diagnosis/diagnosis.hpp"
#include "tilth/calibration/diagnosis/restriction.hpp"
#include "tilth/calibration/diagnosis/score_test.hpp"
#include "tilth/calibration/simulation.hpp"

using namespace tilth::calibration;

namespace {

Restriction lower_bounds(const Eigen::VectorXd& lo) {
  Restriction R;
  for (Eigen::Index j = 0; j < lo.size(); ++j) R.add(Eigen::RowVectorXd::Unit(lo.size(), j), lo(j), "bound " + std::to_string(j));
  return R;
}

}  // namespace

TEST(RestrictedGain, OneHeldCoordinateLeavesTheOtherItsConditionalOptimum) {
  Eigen::MatrixXd A(2, 2);
  A << 4.0, 1.5, 1.5, 2.0;
  const Eigen::Vector2d b(-3.0, 5.0);  // unrestricted γ = A⁻¹b has γ₁ < 0
  ASSERT_LT((A.inverse() * b)(0), 0.0);
  double gain = 0.0;
  const Eigen::VectorXd g = maximise_restricted_gain(A, b, lower_bounds(Eigen::Vector2d(0.0, -10.0)), gain);
  EXPECT_NEAR(g(0), 0.0, 1e-12);
  EXPECT_NEAR(g(1), 5.0 / 2.0, 1e-12);
  EXPECT_NEAR(gain, 25.0 / 2.0, 1e-12);
  // Unrestricted, the maximum is bᵀA⁻¹b, larger.
  double full = 0.0;
  maximise_restricted_gain(A, b, Restriction{}, full);
  EXPECT_NEAR(full, b.dot(A.inverse() * b), 1e-10);
  EXPECT_GT(full, gain);
}

TEST(RestrictedGain, AGeneralHalfPlaneMatchesABruteForceSearch) {
  Eigen::MatrixXd A(2, 2);
  A << 3.0, -1.0, -1.0, 1.0;
  const Eigen::Vector2d b(1.0, 2.0);
  Restriction R;
  R.add(Eigen::RowVector2d(-1.0, -1.0), -1.0, "x + y <= 1");  // the unrestricted optimum (1.5, 3.5) is outside
  R.add(Eigen::RowVector2d(0.0, 1.0), -5.0, "y >= -5");
  double gain = 0.0;
  const Eigen::VectorXd g = maximise_restricted_gain(A, b, R, gain);
  double best = -1e300;
  for (double x = -3.0; x <= 3.0; x += 0.002)
    for (double y = -5.0; y <= 4.0; y += 0.002) {
      if (x + y > 1.0) continue;
      const Eigen::Vector2d v(x, y);
      best = std::max(best, 2 * b.dot(v) - v.dot(A * v));
    }
  EXPECT_NEAR(gain, best, 1e-4);
  EXPECT_LE(g(0) + g(1), 1.0 + 1e-9);
}

TEST(RestrictedScoreTest, AnEstimateAcrossItsBoundCountsForNothingAndOneInsideIsUnchanged) {
  // Exact sensitivities, no fitted parameters: LM = (zᵀr)²/(zᵀz) two-sided.
  const int n = 40;
  Eigen::VectorXd z(n), r(n);
  for (int k = 0; k < n; ++k) {
    z(k) = std::sin(0.3 * k) + 0.5;
    r(k) = std::cos(1.7 * k);
  }
  const Eigen::MatrixXd J(n, 0);
  const Eigen::MatrixXd Z = z;
  const Restriction R = lower_bounds(Eigen::VectorXd::Zero(1));
  const Eigen::VectorXd r_neg = r - 3.0 * z, r_pos = r + 3.0 * z;
  const ScoreTest neg = score_test(r_neg, ResidualProjector(J), Z, {}, {}, R);
  const double lm_two_sided = std::pow(z.dot(r_neg), 2) / z.squaredNorm();
  EXPECT_TRUE(neg.restricted);
  EXPECT_NEAR(neg.LM_unrestricted, lm_two_sided, 1e-9 * lm_two_sided);
  EXPECT_EQ(neg.LM, 0.0);
  EXPECT_EQ(neg.p_value, 1.0);
  EXPECT_EQ(neg.gamma_one_step(0), 0.0);
  EXPECT_LT(neg.gamma_unrestricted(0), -2.0);
  ASSERT_EQ(neg.binding.size(), 1u);
  EXPECT_EQ(neg.binding[0], "bound 0");

  const ScoreTest pos = score_test(r_pos, ResidualProjector(J), Z, {}, {}, R);
  EXPECT_FALSE(pos.restricted);
  EXPECT_NEAR(pos.LM, std::pow(z.dot(r_pos), 2) / z.squaredNorm(), 1e-9 * pos.LM);
}

TEST(RestrictedScoreTest, WithSensitivityNoiseTheStatisticNeverExceedsItsUnrestrictedValue) {
  const int n = 30;
  Eigen::MatrixXd Z(n, 2), J(n, 1);
  Eigen::VectorXd r(n);
  SensitivityNoise noise;
  for (int k = 0; k < n; ++k) {
    Z(k, 0) = std::sin(0.4 * k);
    Z(k, 1) = std::cos(0.9 * k) + 0.2;
    J(k, 0) = 1.0;
    r(k) = -2.0 * Z(k, 0) + 1.5 * Z(k, 1) + 0.3 * std::sin(2.3 * k);
    noise.push_back(0.01 * Eigen::MatrixXd::Identity(2, 2));
  }
  const Restriction R = lower_bounds(Eigen::Vector2d(0.0, 0.0));
  const ScoreTest t = score_test(r, ResidualProjector(J), Z, {}, noise, R);
  ASSERT_TRUE(t.restricted);
  EXPECT_GT(t.LM, 0.0);
  EXPECT_LT(t.LM, t.LM_unrestricted);
  EXPECT_LT(t.predicted_drop, t.predicted_drop_unrestricted);
  EXPECT_GE(t.gamma_one_step(0), -1e-12);
  EXPECT_GT(t.gamma_one_step(1), 0.0);
}

namespace {

constexpr double kKinkGain = 0.2;  // draft × (1 + 0.2 (a − 1) u1) below a = 1

double param(const SimulationRequest& r, const std::string& name, double fallback) {
  const auto it = r.parameters.find(name);
  return it == r.parameters.end() ? fallback : it->second;
}
double u1(std::size_t k) { return k % 2 == 0 ? 1.0 : -1.0; }
double u2(std::size_t k) {
  constexpr double p[6] = {1, 1, -1, -1, 0, 0};
  return p[k];
}

// `extra_u1`, `extra_u2`: a miss planted outside the registry, in units of 2% of the draft.
SimulationResult kinked(const SimulationRequest& r, int threads, double extra_u1, double extra_u2) {
  SimulationResult res = diagtest::analytic_draft_without(r, threads, {"test_kink_a", "test_positive_b"});
  if (!res.ok) return res;
  const std::size_t k = diagtest::index_of(diagtest::kSpeeds, r.scenario.at("speed_m_s").get<double>());
  const double a = param(r, "test_kink_a", 1.0), b = param(r, "test_positive_b", 0.0);
  auto& draft = res.observables.at("draft_N");
  draft.value *= 1.0 + kKinkGain * std::min(0.0, a - 1.0) * u1(k) + 0.02 * (b * u2(k) + extra_u1 * u1(k) + extra_u2 * u2(k));
  return res;
}

Diagnosis diagnose_planted(const std::map<std::string, double>& strength, double extra_u1, double extra_u2,
                           std::uint64_t seed) {
  diagtest::register_all();
  register_simulator("test.kinked", [](const SimulationRequest& r, int t) { return kinked(r, t, 0.0, 0.0); });
  diagtest::OneParameter kink{"test_kink", "test_kink_a", "tests/calibration/test_diag_restricted.cpp", 0.0, 3.0, 1.0, 0.5,
                              StepRule::BackwardFirst};
  diagtest::register_one_parameter_effect(kink);
  diagtest::register_one_parameter_effect(
      {"test_positive", "test_positive_b", "tests/calibration/test_diag_restricted.cpp", 0.0, 10.0, 0.0, 0.5});
  const auto dir = diagtest::temp_dir("restricted");
  auto truth = diagtest::soil();
  for (const auto& [k, v] : strength) truth[k] = v;
  const diagtest::Model data_model = [extra_u1, extra_u2](const SimulationRequest& r) {
    const auto res = kinked(r, 1, extra_u1, extra_u2);
    std::map<std::string, double> out;
    for (const auto& [k, o] : res.observables) out[k] = o.value;
    return out;
  };
  const auto data = diagtest::write_draft_data(dir, truth, seed, 0.02, data_model);
  const auto job = diagtest::write_job(dir, data, {"gamma_kg_m3"}, "test.kinked");
  auto exec = diagtest::executor();
  const auto f = diagtest::fit_job(job, *exec);
  DiagnosisOptions opt;
  opt.effects = {"test_kink", "test_positive"};
  opt.generic_tests = false;
  Diagnosis d = diagtest::diagnose_printed(f, *exec, opt);
  return d;
}

bool said(const Diagnosis& d, const std::string& a, const std::string& b) {
  for (const auto& f : d.findings)
    if (f.find(a) != std::string::npos && f.find(b) != std::string::npos) return true;
  return false;
}

}  // namespace

// The law acts below neutral and the data were made there: found from the backward run alone.
TEST(BackwardFirst, ALawPlantedBelowNeutralIsFoundFromItsBackwardRun) {
  const Diagnosis d = diagnose_planted({{"test_kink_a", 0.6}}, 0.0, 0.0, 9101);
  const Candidate& kink = candidate(d, "test_kink");
  EXPECT_EQ(d.candidates.front().effect, "test_kink");
  EXPECT_TRUE(kink.significant);
  EXPECT_LT(kink.p_bonferroni, 1e-6);
  EXPECT_FALSE(kink.parameters[0].other_side_measured);
  EXPECT_EQ(kink.parameters[0].step_rule, "backward");
  EXPECT_EQ(kink.evaluations, 1u);
  EXPECT_FALSE(kink.test.restricted);
  EXPECT_NEAR(kink.parameters[0].start, 0.6, 0.1);
}

// The data ask for "more than neutral" along the law's pattern, but the law does nothing there:
// the backward line would extrapolate a strong effect above neutral; the run there shows none.
TEST(BackwardFirst, AnEstimateAboveNeutralIsMeasuredThereAndALawFlatThereIsNotFound) {
  const Diagnosis d = diagnose_planted({}, 6.0, 0.0, 9102);  // +6 × 2% along u1: "a = 1.6" by the line
  const Candidate& kink = candidate(d, "test_kink");
  EXPECT_TRUE(kink.parameters[0].other_side_measured);
  EXPECT_EQ(kink.parameters[0].step_rule, "forward");
  EXPECT_EQ(kink.evaluations, 2u);  // within issue 6's 2 per parameter
  EXPECT_FALSE(kink.significant) << kink.status << " " << kink.test.LM;
  EXPECT_EQ(kink.status, "no_signature");  // the forward run changes nothing
  EXPECT_TRUE(said(d, "test_kink: the backward difference", "tested on that side"));
}

// A coefficient that cannot be negative, asked to be: two-sided it would be overwhelming.
TEST(RestrictedScoreTest, AnEffectAskedToBeNegativeBelowItsBoundIsNotSignificant) {
  const Diagnosis d = diagnose_planted({}, 0.0, -4.0, 9103);  // −4 × 2% along u2: "b = −4"
  const Candidate& c = candidate(d, "test_positive");
  ASSERT_EQ(c.status, "ranked");
  ASSERT_TRUE(c.test.restricted);
  EXPECT_GT(c.test.LM_unrestricted, 50.0);
  EXPECT_LT(c.parameters[0].one_step, -2.0);
  EXPECT_EQ(c.test.LM, 0.0);
  EXPECT_FALSE(c.significant);
  EXPECT_EQ(c.parameters[0].start, 0.0);
  EXPECT_TRUE(said(d, "test_positive: its one-step estimate", "its lower bound"));
  // The same data with the sign the effect can give: found.
  const Diagnosis up = diagnose_planted({{"test_positive_b", 4.0}}, 0.0, 0.0, 9103);
  EXPECT_TRUE(candidate(up, "test_positive").significant);
  EXPECT_FALSE(candidate(up, "test_positive").test.restricted);
}

// Chi-bar-squared weights against their closed forms (Shapiro 1985): the quarter plane in a
// Euclidean metric has w = (¼, ½, ¼); with H = [[1, ρ], [ρ, 1]] the estimate γ̂ = H⁻¹f has
// correlation r = −ρ, and the orthant's w₂ = (π − arccos r)/2π = arccos(ρ)/2π, w₀ = ½ − w₂.
// One bound in one dimension: (½, ½).
TEST(ChiBarWeights, MatchTheClosedFormsOfTheOrthant) {
  const Restriction R2 = lower_bounds(Eigen::Vector2d(0.0, 0.0));
  const std::vector<double> w = chi_bar_weights(Eigen::Matrix2d::Identity(), R2);
  ASSERT_EQ(w.size(), 3u);
  EXPECT_NEAR(w[0], 0.25, 1e-12);
  EXPECT_NEAR(w[1], 0.5, 1e-12);
  EXPECT_NEAR(w[2], 0.25, 1e-12);
  const double rho = 0.6;
  Eigen::Matrix2d H;
  H << 1.0, rho, rho, 1.0;
  const std::vector<double> wc = chi_bar_weights(H, R2);
  constexpr double kPi = 3.14159265358979323846;
  EXPECT_NEAR(wc[2], std::acos(rho) / (2 * kPi), 1e-12);
  EXPECT_NEAR(wc[0], 0.5 - std::acos(rho) / (2 * kPi), 1e-12);
  const std::vector<double> w1 = chi_bar_weights(Eigen::MatrixXd::Identity(1, 1), lower_bounds(Eigen::VectorXd::Zero(1)));
  EXPECT_DOUBLE_EQ(w1[0], 0.5);
  EXPECT_DOUBLE_EQ(w1[1], 0.5);
  // Cones that are not orthants. One half-plane: w = (0, ½, ½). Three normals 120° apart hold
  // no half-circle, so only γ = 0 is admissible: T ≡ 0. Opposite normals leave a line: χ²(1).
  Restriction half;
  half.add(Eigen::RowVector2d(1.0, 1.0), 0.0, "a + b >= 0");
  const std::vector<double> wh = chi_bar_weights(Eigen::Matrix2d::Identity(), half);
  EXPECT_NEAR(wh[0], 0.0, 1e-12);
  EXPECT_NEAR(wh[2], 0.5, 1e-12);
  Restriction none_left;
  for (int k = 0; k < 3; ++k)
    none_left.add(Eigen::RowVector2d(std::cos(2 * kPi * k / 3), std::sin(2 * kPi * k / 3)), 0.0, "normal " + std::to_string(k));
  EXPECT_DOUBLE_EQ(chi_bar_weights(Eigen::Matrix2d::Identity(), none_left)[0], 1.0);
  Restriction line;
  line.add(Eigen::RowVector2d(1.0, -2.0), 0.0, "a >= 2b");
  line.add(Eigen::RowVector2d(-1.0, 2.0), 0.0, "a <= 2b");
  EXPECT_DOUBLE_EQ(chi_bar_weights(Eigen::Matrix2d::Identity(), line)[1], 1.0);
  // A bound away from neutral is not active there: the ordinary χ²(q).
  const std::vector<double> far = chi_bar_weights(Eigen::Matrix2d::Identity(), lower_bounds(Eigen::Vector2d(-5.0, -5.0)));
  EXPECT_DOUBLE_EQ(far[2], 1.0);
  // The tail: ½ P(χ²(1) > t) for the half line; 1 at t = 0.
  EXPECT_NEAR(chi_bar_upper_tail(3.84145882, w1), 0.025, 1e-6);
  EXPECT_EQ(chi_bar_upper_tail(0.0, w1), 1.0);
}

// The whole chain under the null, by simulation: f ~ N(0, H) (the score of an absent effect in
// its own metric), T the restricted maximum over the orthant, p its chi-bar tail. A calibrated
// test has P(p < α) = α for α below 1 − w₀.
TEST(ChiBarWeights, TheRestrictedStatisticsTailHoldsItsLevelBySimulation) {
  Eigen::Matrix2d H;
  H << 2.0, 0.9, 0.9, 1.0;
  const Restriction R = lower_bounds(Eigen::Vector2d(0.0, 0.0));
  const std::vector<double> w = chi_bar_weights(H, R);
  const Eigen::Matrix2d L = H.llt().matrixL();
  std::mt19937_64 rng(20261217);
  std::normal_distribution<double> N(0.0, 1.0);
  const int draws = 20000;
  int below_005 = 0, below_02 = 0;
  for (int k = 0; k < draws; ++k) {
    const Eigen::Vector2d f = L * Eigen::Vector2d(N(rng), N(rng));
    double T = 0.0;
    maximise_restricted_gain(H, f, R, T);
    const double p = chi_bar_upper_tail(T, w);
    below_005 += p < 0.05;
    below_02 += p < 0.2;
  }
  // Binomial SDs: 31 and 57 draws.
  EXPECT_NEAR(below_005, 0.05 * draws, 4 * 31);
  EXPECT_NEAR(below_02, 0.2 * draws, 4 * 57);
}
