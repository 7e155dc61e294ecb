// The secant prediction of `--add` (secant_prediction.hpp) against closed forms: on a model whose
// response is exactly linear in the effect, the run at the one-step start reveals the true
// signature, and the score test through it predicts the drop of that true signature, whatever the
// small-step signature said.
#include <gtest/gtest.h>

#include <cmath>

#include "tilth/calibration/diagnosis/secant_prediction.hpp"

using namespace tilth::calibration;

namespace {

// n scalar rows, σ = 1 (whitening is the identity), one re-tuned parameter with Jacobian column j.
struct SecantCase {
  Diagnosis d;
  FitResult fit;
  Candidate c;
};

SecantCase make(const Eigen::VectorXd& r, const Eigen::VectorXd& j, const Eigen::MatrixXd& Z, const Eigen::VectorXd& gamma) {
  SecantCase s;
  const Eigen::Index n = r.size();
  s.d.rows.r = r;
  s.d.rows.J = j;
  s.d.rows.n_points_ = n;
  for (Eigen::Index i = 0; i < n; ++i) {
    TestedRow row;
    row.label = "row " + std::to_string(i);
    row.dataset = "data";
    row.members = {static_cast<std::size_t>(i)};
    s.d.rows.rows.push_back(row);
    PointResult p;
    p.label = row.label;
    p.dataset = "data";
    p.prediction = 100.0 + static_cast<double>(i);
    p.sigma = 1.0;
    p.residual = r(i);
    s.fit.points.push_back(p);
  }
  s.d.sigma2 = 1.0;
  s.c.Z = Z;
  for (Eigen::Index k = 0; k < gamma.size(); ++k) {
    CandidateParameter cp;
    cp.name = "g" + std::to_string(k);
    cp.lower = -10.0;
    cp.upper = 10.0 * static_cast<double>(k + 1);  // different widths: the metric must not matter here
    cp.neutral = 0.0;
    cp.start = gamma(k);
    s.c.parameters.push_back(cp);
  }
  return s;
}

// The model's predictions at the one-step start when its response is exactly Z_true γ.
Predictions run_at(const SecantCase& s, const Eigen::VectorXd& change) {
  Predictions p;
  for (std::size_t i = 0; i < s.fit.points.size(); ++i) {
    Prediction x;
    x.ok = true;
    x.value = s.fit.points[i].prediction + change(static_cast<Eigen::Index>(i));
    p.points.push_back(x);
  }
  return p;
}

// (rᵀMz)² / zᵀMz with M = I − jjᵀ/jᵀj: the drop one column z explains beyond re-tuning along j.
double drop_of(const Eigen::VectorXd& r, const Eigen::VectorXd& j, const Eigen::VectorXd& z) {
  const Eigen::VectorXd Mz = z - j * (j.dot(z) / j.dot(j));
  const Eigen::VectorXd Mr = r - j * (j.dot(r) / j.dot(j));
  return std::pow(Mr.dot(Mz), 2) / Mz.dot(Mz);
}

Eigen::VectorXd rows8(std::initializer_list<double> v) {
  Eigen::VectorXd x(static_cast<Eigen::Index>(v.size()));
  Eigen::Index k = 0;
  for (double a : v) x(k++) = a;
  return x;
}

}  // namespace

TEST(SecantPrediction, OneParameterTakesTheShapeTheRunShowsNotTheSmallStepsShape) {
  const Eigen::VectorXd r = rows8({3.0, 2.5, 1.0, 0.2, -0.4, -0.3, 0.1, 0.0});
  const Eigen::VectorXd j = Eigen::VectorXd::Ones(8);
  // The small step saw a shape spread over every row; the law really acts on the first rows only
  // (a saturating law: the straight line through the small step has the wrong shape).
  const Eigen::VectorXd z_small = rows8({0.3, 0.0, 0.5, 0.1, 0.4, 0.0, 0.6, 0.2});
  const Eigen::VectorXd z_true = rows8({1.0, 0.8, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0});
  const double gamma = 2.0;
  SecantCase s = make(r, j, z_small, Eigen::VectorXd::Constant(1, gamma));
  const SecantPrediction p = secant_prediction(s.d, s.c, s.fit, run_at(s, z_true * gamma));
  ASSERT_TRUE(p.available) << p.reason;
  EXPECT_NEAR(p.predicted_drop, drop_of(r, j, z_true), 1e-9 * drop_of(r, j, z_true));
  // ...and not the small step's, which is far less.
  EXPECT_GT(p.predicted_drop, 2.0 * drop_of(r, j, z_small));
}

TEST(SecantPrediction, ALinearLawGivesBackTheScoreTestsOwnPrediction) {
  const Eigen::VectorXd r = rows8({1.0, -0.5, 2.0, 0.3, -1.2, 0.8, 0.0, 0.4});
  const Eigen::VectorXd j = rows8({1.0, 1.0, 1.0, 1.0, 2.0, 2.0, 2.0, 2.0});
  Eigen::MatrixXd Z(8, 2);
  Z.col(0) = rows8({1.0, 0.5, 0.2, 0.0, 0.1, 0.0, 0.3, 0.2});
  Z.col(1) = rows8({0.0, 0.1, 0.9, 0.4, 0.2, 0.7, 0.1, 0.0});
  const Eigen::VectorXd gamma = rows8({0.7, -1.3});
  SecantCase s = make(r, j, Z, gamma);
  const SecantPrediction p = secant_prediction(s.d, s.c, s.fit, run_at(s, Z * gamma));
  ASSERT_TRUE(p.available) << p.reason;
  const double expected = score_test(r, ResidualProjector(j), Z).predicted_drop;
  EXPECT_NEAR(p.predicted_drop, expected, 1e-9 * expected);
}

TEST(SecantPrediction, TwoParametersCorrectOnlyAlongTheStepTaken) {
  // The true signature differs from the measured one by a rank-one term along the step's metric
  // direction (w ∝ Dγ): the update recovers it exactly, so the prediction is the true signature's.
  const Eigen::VectorXd r = rows8({2.0, 1.0, -0.5, 0.7, 0.3, -1.0, 0.9, 0.2});
  const Eigen::VectorXd j = Eigen::VectorXd::Ones(8);
  Eigen::MatrixXd Z(8, 2);
  Z.col(0) = rows8({0.2, 0.2, 0.1, 0.0, 0.1, 0.0, 0.1, 0.3});
  Z.col(1) = rows8({0.0, 0.1, 0.3, 0.4, 0.2, 0.1, 0.1, 0.0});
  const Eigen::VectorXd gamma = rows8({1.5, 4.0});
  SecantCase s = make(r, j, Z, gamma);
  Eigen::VectorXd Dg(2);
  for (int k = 0; k < 2; ++k) {
    const double width = s.c.parameters[static_cast<std::size_t>(k)].upper - s.c.parameters[static_cast<std::size_t>(k)].lower;
    Dg(k) = gamma(k) / (width * width);
  }
  const Eigen::VectorXd u = rows8({1.0, 0.6, 0.0, 0.0, 0.0, -0.2, 0.4, 0.0});
  const Eigen::MatrixXd Z_true = Z + u * (Dg / gamma.dot(Dg)).transpose();
  const SecantPrediction p = secant_prediction(s.d, s.c, s.fit, run_at(s, Z_true * gamma));
  ASSERT_TRUE(p.available) << p.reason;
  const double expected = score_test(r, ResidualProjector(j), Z_true).predicted_drop;
  EXPECT_NEAR(p.predicted_drop, expected, 1e-9 * expected);
  EXPECT_GT(std::fabs(expected - score_test(r, ResidualProjector(j), Z).predicted_drop), 0.1)
      << "the case must tell the two signatures apart";
}

TEST(SecantPrediction, AFailedPointKeepsItsSmallStepRowAndTheOtherRowsAreUpdated) {
  const Eigen::VectorXd r = rows8({3.0, 2.5, 1.0, 0.2, -0.4, -0.3, 0.1, 0.0});
  const Eigen::VectorXd j = Eigen::VectorXd::Ones(8);
  const Eigen::VectorXd z_small = rows8({0.3, 0.0, 0.5, 0.1, 0.4, 0.0, 0.6, 0.2});
  const Eigen::VectorXd z_true = rows8({1.0, 0.8, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0});
  SecantCase s = make(r, j, z_small, Eigen::VectorXd::Constant(1, 1.0));
  Predictions run = run_at(s, z_true);
  run.points[5].ok = false;
  run.points[5].error = "no steady state";
  const SecantPrediction p = secant_prediction(s.d, s.c, s.fit, run);
  ASSERT_TRUE(p.available) << p.reason;
  EXPECT_EQ(p.rows_kept, 1);
  EXPECT_NE(p.first_failure.find("row 5"), std::string::npos) << p.first_failure;
  EXPECT_NE(p.first_failure.find("no steady state"), std::string::npos) << p.first_failure;
  Eigen::VectorXd z_expected = z_true;
  z_expected(5) = z_small(5);  // γ = 1: the kept row's secant is the small step's own value
  EXPECT_NEAR(p.predicted_drop, drop_of(r, j, z_expected), 1e-9 * drop_of(r, j, z_expected));
}

TEST(SecantPrediction, FailedOnEveryRowOrANeutralStartLeavesItUnavailableWithTheReason) {
  const Eigen::VectorXd r = rows8({1.0, 0.5, 0.2, 0.0, 0.0, 0.0, 0.0, 0.0});
  const Eigen::VectorXd j = Eigen::VectorXd::Ones(8);
  const Eigen::VectorXd z = rows8({1.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0});
  SecantCase s = make(r, j, z, Eigen::VectorXd::Constant(1, 1.0));
  Predictions run = run_at(s, z);
  for (auto& p : run.points) {
    p.ok = false;
    p.error = "no steady state";
  }
  const SecantPrediction failed = secant_prediction(s.d, s.c, s.fit, run);
  EXPECT_FALSE(failed.available);
  EXPECT_NE(failed.reason.find("row 0"), std::string::npos) << failed.reason;
  EXPECT_NE(failed.reason.find("no steady state"), std::string::npos) << failed.reason;

  SecantCase neutral = make(r, j, z, Eigen::VectorXd::Constant(1, 0.0));
  const SecantPrediction none = secant_prediction(neutral.d, neutral.c, neutral.fit, run_at(neutral, z * 0.0));
  EXPECT_FALSE(none.available);
  EXPECT_FALSE(none.reason.empty());
}
