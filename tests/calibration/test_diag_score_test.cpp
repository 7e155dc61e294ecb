// The score test's algebra against the exact linear refit (Frisch–Waugh–Lovell: in a linear model
// the score statistic's S equals the drop in the residual sum of squares from regressing r on
// [J Z]). Its reference distributions are checked in test_distribution_tails.cpp.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "tilth/calibration/diagnosis/score_test.hpp"

using namespace tilth::calibration;

namespace {
Eigen::MatrixXd random_matrix(int n, int p, std::mt19937_64& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  Eigen::MatrixXd A(n, p);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < p; ++j) A(i, j) = N(rng);
  return A;
}
}  // namespace

TEST(ScoreTest, DropEqualsExactLinearRefit) {
  std::mt19937_64 rng(11);
  const int n = 40, p = 3, q = 2;
  const Eigen::MatrixXd J = random_matrix(n, p, rng), Z = random_matrix(n, q, rng);
  Eigen::VectorXd gamma(q);
  gamma << 0.7, -0.4;
  const Eigen::VectorXd e = random_matrix(n, 1, rng).col(0);
  // Residuals of the baseline least-squares fit of y = Zγ + e on J alone.
  const Eigen::VectorXd y = Z * gamma + e;
  const Eigen::VectorXd r = y - J * J.colPivHouseholderQr().solve(y);
  Eigen::MatrixXd JZ(n, p + q);
  JZ << J, Z;
  const Eigen::VectorXd coef = JZ.colPivHouseholderQr().solve(y);
  const Eigen::VectorXd r_full = y - JZ * coef;
  const ScoreTest t = score_test(r, J, Z);
  EXPECT_NEAR(t.S, r.squaredNorm() - r_full.squaredNorm(), 1e-9);
  EXPECT_NEAR(t.predicted_drop, t.S, 0.0);
  // The one-step estimate of a linear model is the exact joint estimate of γ.
  EXPECT_NEAR(t.gamma_one_step(0), coef(p), 1e-9);
  EXPECT_NEAR(t.gamma_one_step(1), coef(p + 1), 1e-9);
  EXPECT_EQ(t.q_effective, 2);
  EXPECT_NEAR(t.delta_bic, -t.LM + 2 * std::log(40.0), 1e-12);
  EXPECT_NEAR(t.delta_aic, -t.LM + 4, 1e-12);
  // F with the explicit formula.
  EXPECT_NEAR(t.F, (t.S / q) / (r_full.squaredNorm() / (n - p - q)), 1e-9);
  // ν against the explicit n×n projector.
  const Eigen::MatrixXd M = Eigen::MatrixXd::Identity(n, n) - J * (J.transpose() * J).inverse() * J.transpose();
  EXPECT_NEAR(t.nu, (M * Z).squaredNorm() / Z.squaredNorm(), 1e-12);
}

TEST(ScoreTest, SignatureInsideTheFittedSpanIsConfounded) {
  std::mt19937_64 rng(5);
  const Eigen::MatrixXd J = random_matrix(30, 2, rng);
  Eigen::MatrixXd Z = J * Eigen::Vector2d(1.5, -0.5);  // re-tuning mimics it exactly
  Z += 1e-6 * random_matrix(30, 1, rng);
  const Eigen::VectorXd r = random_matrix(30, 1, rng).col(0);
  const ScoreTest t = score_test(r, J, Z);
  EXPECT_TRUE(t.confounded);
  EXPECT_LT(t.nu, 1e-9);
  // An unrelated signature is not.
  const ScoreTest u = score_test(r, J, random_matrix(30, 1, rng));
  EXPECT_FALSE(u.confounded);
  EXPECT_GT(u.nu, 0.5);
}

TEST(ScoreTest, RankDeficientJacobianUsesPseudoInverse) {
  std::mt19937_64 rng(3);
  Eigen::MatrixXd J = random_matrix(25, 3, rng);
  J.col(2) = 2.0 * J.col(0);  // two parameters enter as one combination
  const ResidualProjector M(J);
  EXPECT_EQ(M.rank(), 2);
  const Eigen::MatrixXd Z = random_matrix(25, 1, rng);
  const Eigen::VectorXd r = M.apply(random_matrix(25, 1, rng)).col(0);
  const ScoreTest t = score_test(r, M, Z);
  EXPECT_TRUE(std::isfinite(t.LM));
  Eigen::MatrixXd J2(25, 2);
  J2 << J.col(0), J.col(1);
  EXPECT_NEAR(t.LM, score_test(r, J2, Z).LM, 1e-9);
}

TEST(ScoreTest, NullRejectionRateMatchesTheLevel) {
  // Under the null (r = M ε, ε standard normal) LM ~ χ²(q): reject at 1% about 1% of the time.
  std::mt19937_64 rng(2024);
  const int n = 30, reps = 4000;
  const Eigen::MatrixXd J = random_matrix(n, 3, rng), Z = random_matrix(n, 2, rng);
  const ResidualProjector M(J);
  int rejections = 0;
  for (int k = 0; k < reps; ++k) {
    const Eigen::VectorXd r = M.apply(random_matrix(n, 1, rng)).col(0);
    if (score_test(r, M, Z).p_value < 0.01) ++rejections;
  }
  // Binomial(4000, 0.01): mean 40, sd 6.3; ±4 sd.
  EXPECT_GT(rejections, 15);
  EXPECT_LT(rejections, 66);
}

TEST(ScoreTest, BadInputIsRejected) {
  const Eigen::MatrixXd J = Eigen::MatrixXd::Ones(5, 1);
  EXPECT_THROW(score_test(Eigen::VectorXd::Ones(4), J, Eigen::MatrixXd::Ones(5, 1)), std::invalid_argument);
  Eigen::VectorXd r = Eigen::VectorXd::Ones(5);
  r(2) = std::nan("");
  EXPECT_THROW(score_test(r, J, Eigen::MatrixXd::Ones(5, 1)), std::invalid_argument);
  const ScoreTest t = score_test(Eigen::VectorXd::Ones(5), J, Eigen::MatrixXd::Zero(5, 1));
  EXPECT_TRUE(t.confounded);
  EXPECT_EQ(t.q_effective, 0);
}

namespace {
// A model that misses for a reason no candidate is about: a systematic miss δ (‖δ‖² = 60 on 12
// rows, far beyond χ²(11)), plus unit noise.
Eigen::VectorXd missing_something(int n, std::mt19937_64& rng) {
  Eigen::VectorXd d(n);
  for (int i = 0; i < n; ++i) d(i) = std::sqrt(60.0 / n) * (i < n / 2 ? 1.0 : -1.0);
  return d + random_matrix(n, 1, rng).col(0);
}
}  // namespace

TEST(ScoreTest, NoisySignatureOfAnAbsentEffectIsNotSignificantBesideALargeMiss) {
  // The candidate does nothing: its measured sensitivity is pure finite-difference noise of known
  // sd s per row (a chaotic simulator). Without the noise term, that noise correlates with the big
  // miss by chance and "explains" ‖r‖²/n of it on average: significant far more often than 1%.
  // With it, the statistic is no larger than χ²(1): at most the 1% level.
  std::mt19937_64 rng(77);
  const int n = 12, reps = 4000;
  const double s = 0.3;
  const Eigen::MatrixXd J = Eigen::MatrixXd::Ones(n, 1);
  const ResidualProjector M(J);
  const SensitivityNoise noise(n, Eigen::MatrixXd::Constant(1, 1, s * s));
  int naive = 0, corrected = 0;
  for (int k = 0; k < reps; ++k) {
    const Eigen::VectorXd r = M.apply(missing_something(n, rng)).col(0);
    const Eigen::MatrixXd Z = s * random_matrix(n, 1, rng);
    const ScoreTest t0 = score_test(r, M, Z);
    const ScoreTest t1 = score_test(r, M, Z, {}, noise);
    EXPECT_LE(t1.LM, t0.LM + 1e-12);
    EXPECT_NEAR(t1.LM_exact, t0.LM, 1e-12 * (1 + t0.LM));
    EXPECT_GT(t1.sensitivity_noise, 1.0);  // the noise dominates this score's variance
    naive += t0.p_value < 0.01;
    corrected += t1.p_value < 0.01;
  }
  EXPECT_GT(naive, reps / 10) << "the uncorrected test is fooled (check the set-up)";
  // Binomial(4000, 0.01) + 4 sd = 66: the corrected test is at or below the level.
  EXPECT_LT(corrected, 66);
}

TEST(ScoreTest, RealSignatureFarAboveItsNoiseKeepsItsEvidence) {
  // r = M(Z₀γ + ε) with a signature of unit size per row and noise 0.05 on it: the correction costs
  // the test little (V = s²‖r‖² against A ≈ ‖MZ₀‖²), and with exact sensitivities nothing.
  std::mt19937_64 rng(78);
  const int n = 12;
  const Eigen::MatrixXd J = random_matrix(n, 2, rng), Z0 = random_matrix(n, 1, rng);
  const ResidualProjector M(J);
  const Eigen::VectorXd r = M.apply(Z0 * 2.0 + random_matrix(n, 1, rng)).col(0);
  const double s = 0.05;
  const Eigen::MatrixXd Z = Z0 + s * random_matrix(n, 1, rng);
  const ScoreTest exact = score_test(r, M, Z);
  const ScoreTest t = score_test(r, M, Z, {}, SensitivityNoise(n, Eigen::MatrixXd::Constant(1, 1, s * s)));
  const Eigen::MatrixXd MZ = M.apply(Z);
  const double A = MZ.squaredNorm(), V = s * s * r.squaredNorm();
  EXPECT_NEAR(t.LM, exact.LM * A / (A + V), 1e-9 * exact.LM);  // q = 1: the closed form
  EXPECT_GT(t.LM, 0.8 * exact.LM);
  EXPECT_LT(t.p_value, 1e-4);
  const ScoreTest zero = score_test(r, M, Z, {}, SensitivityNoise(n, Eigen::MatrixXd::Zero(1, 1)));
  EXPECT_NEAR(zero.LM, exact.LM, 1e-12 * exact.LM);
  EXPECT_EQ(zero.sensitivity_noise, 0.0);
  // Mis-sized noise is refused.
  EXPECT_THROW(score_test(r, M, Z, {}, SensitivityNoise(n - 1, Eigen::MatrixXd::Zero(1, 1))), std::invalid_argument);
  EXPECT_THROW(score_test(r, M, Z, {}, SensitivityNoise(n, Eigen::MatrixXd::Zero(2, 2))), std::invalid_argument);
}

TEST(ScoreTest, NoisySignatureIsDeattenuatedForTheDropAndTheOneStep) {
  // r = M(Z₀γ + ε); the diagnosis sees Z = Z₀ + E (sd s per row). Regressing on a noisy Z dilutes
  // γ̂ and the predicted drop by the reliability ‖MZ₀‖²/(‖MZ₀‖² + tr N); with N known, the
  // errors-in-variables estimate undoes it, on average.
  std::mt19937_64 rng(79);
  const int n = 40, reps = 600;
  const Eigen::MatrixXd J = random_matrix(n, 2, rng), Z0 = random_matrix(n, 1, rng);
  const ResidualProjector M(J);
  const double gamma = 1.0, s = 0.8;  // reliability ≈ 38/(38 + 0.64·38) ≈ 0.6
  const SensitivityNoise noise(n, Eigen::MatrixXd::Constant(1, 1, s * s));
  double naive = 0, corrected = 0, rel = 0;
  for (int k = 0; k < reps; ++k) {
    const Eigen::VectorXd r = M.apply(Z0 * gamma + random_matrix(n, 1, rng)).col(0);
    const Eigen::MatrixXd Z = Z0 + s * random_matrix(n, 1, rng);
    naive += score_test(r, M, Z).gamma_one_step(0) / reps;
    const ScoreTest t = score_test(r, M, Z, {}, noise);
    corrected += t.gamma_one_step(0) / reps;
    rel += t.reliability / reps;
    EXPECT_LE(t.predicted_drop, r.squaredNorm() + 1e-9);
    EXPECT_GE(t.reliability, 0.25);
  }
  EXPECT_LT(naive, 0.75 * gamma) << "the naive one-step is diluted (check the set-up)";
  EXPECT_NEAR(corrected, gamma, 0.1 * gamma);
  EXPECT_GT(rel, 0.45);
  EXPECT_LT(rel, 0.75);
}
