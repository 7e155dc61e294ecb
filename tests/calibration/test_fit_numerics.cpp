// χ² tail, normal quantile, space-filling designs and the naming of null directions, against
// independent reference values.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "spec_support.hpp"
#include "tilth/calibration/fit/optimisers.hpp"
#include "tilth/calibration/uncertainty/chi2.hpp"
#include "tilth/calibration/uncertainty/covariance.hpp"

using namespace tilth::calibration;
using tilth::calibration::testing::make_spec;

TEST(Chi2, KnownQuantiles) {
  // Tabulated 95% points of χ²: 3.841459 (1 dof), 5.991465 (2), 18.307038 (10), 124.342113 (100).
  EXPECT_NEAR(chi2_sf(3.841459, 1), 0.05, 1e-6);
  EXPECT_NEAR(chi2_sf(5.991465, 2), 0.05, 1e-6);
  EXPECT_NEAR(chi2_sf(18.307038, 10), 0.05, 1e-6);
  EXPECT_NEAR(chi2_sf(124.342113, 100), 0.05, 1e-6);
  // 2 dof: closed form P = 1 − exp(−x/2).
  for (double x : {0.1, 1.0, 7.0, 40.0}) EXPECT_NEAR(chi2_cdf(x, 2), 1 - std::exp(-x / 2), 1e-14);
  // P(1/2, x) = erf(√x).
  for (double x : {0.01, 0.5, 2.0, 9.0}) EXPECT_NEAR(regularized_gamma_p(0.5, x), std::erf(std::sqrt(x)), 1e-13);
  EXPECT_NEAR(chi2_sf(1e4, 10), 0.0, 1e-300);
  EXPECT_DOUBLE_EQ(chi2_sf(0, 3), 1.0);
  EXPECT_THROW(regularized_gamma_p(-1, 1), std::invalid_argument);
}

TEST(Chi2, NormalQuantile) {
  EXPECT_NEAR(normal_quantile(0.975), 1.959963984540054, 1e-12);
  EXPECT_NEAR(normal_quantile(0.5), 0.0, 1e-15);
  EXPECT_NEAR(normal_quantile(0.001), -3.090232306167813, 1e-10);
}

TEST(Designs, LatinHypercubeStratifiesEveryAxisAndIsSeeded) {
  const auto a = latin_hypercube(20, 3, 42), b = latin_hypercube(20, 3, 42), c = latin_hypercube(20, 3, 43);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  for (std::size_t j = 0; j < 3; ++j) {
    std::set<int> cells;
    for (const auto& p : a) {
      EXPECT_GE(p[j], 0.0);
      EXPECT_LT(p[j], 1.0);
      cells.insert(static_cast<int>(p[j] * 20));
    }
    EXPECT_EQ(cells.size(), 20u) << "axis " << j;
  }
}

TEST(Designs, SobolPointsAreStratifiedInEveryDimension) {
  // The first 2^k − 1 points (zero skipped) plus the origin form a (0,k,1)-net in each axis: each
  // of the 2^k cells of [0,1) holds exactly one point.
  const std::size_t k = 6, n = (1u << k) - 1;
  const auto pts = sobol_points(n, 8);
  for (std::size_t j = 0; j < 8; ++j) {
    std::set<int> cells = {0};
    for (const auto& p : pts) cells.insert(static_cast<int>(p[j] * (1 << k)));
    EXPECT_EQ(cells.size(), std::size_t{1} << k) << "dimension " << j;
  }
  EXPECT_DOUBLE_EQ(pts[0][0], 0.5);
  EXPECT_DOUBLE_EQ(pts[0][7], 0.5);
}

TEST(NullDirection, ProductRatioAndSingle) {
  EXPECT_EQ(name_null_direction({"a", "b"}, {0.7, -0.7}).combination, "a·b");
  EXPECT_NE(name_null_direction({"a", "b"}, {0.7, -0.7}).description.find("only the product"), std::string::npos);
  EXPECT_EQ(name_null_direction({"a", "b"}, {0.7, 0.7}).combination, "a/b");
  EXPECT_EQ(name_null_direction({"a", "b", "c"}, {0.0, 1.0, 0.01}).combination, "b");
  // a·b² is invariant when ln a moves by +2t and ln b by −t.
  EXPECT_EQ(name_null_direction({"a", "b"}, {2.0, -1.0}).combination, "a·b^2");
}

TEST(Covariance, LinearModelMatchesClosedForm) {
  // J = whitened design of a straight line y = a + b x (σ = 0.1) in unit coordinates of linear
  // parameters with range 1: Cov = (JᵀJ)⁻¹.
  const ParameterSpec a = make_spec("cohesion_Pa", 0, 1, Scale::linear, 0.5), b = make_spec("phi_deg", 0, 1, Scale::linear, 0.5);
  std::vector<std::vector<double>> J;
  double S = 0, Sx = 0, Sxx = 0;
  for (double x : {0.0, 1.0, 2.0, 3.0}) {
    J.push_back({10.0, 10.0 * x});
    S += 1;
    Sx += x;
    Sxx += x * x;
  }
  const auto c = covariance_from_jacobian(J, {&a, &b}, {0.5, 0.5}, 1e-9, 1.0);
  const double det = S * Sxx - Sx * Sx;
  EXPECT_NEAR(c.covariance[0][0], Sxx / det / 100, 1e-12);
  EXPECT_NEAR(c.covariance[1][1], S / det / 100, 1e-12);
  EXPECT_NEAR(c.covariance[0][1], -Sx / det / 100, 1e-12);
  EXPECT_EQ(c.identifiability.rank, 2);
  EXPECT_TRUE(c.identified[0] && c.identified[1]);
}

// The errors-in-variables correction for a chaotic simulator: Cov = (JᵀJ − diag(noise))⁻¹.
// Zero noise is the plain result; noise that eats three quarters of a column's information
// doubles its standard error; noise that eats all of it leaves the parameter unidentified.
TEST(Covariance, JacobianNoiseIsSubtractedFromTheInformation) {
  const ParameterSpec a = make_spec("cohesion_Pa", 0, 1, Scale::linear, 0.5), b = make_spec("phi_deg", 0, 1, Scale::linear, 0.5);
  std::vector<std::vector<double>> J;
  for (double x : {0.0, 1.0, 2.0, 3.0}) J.push_back({10.0, 10.0 * x});
  const auto plain = covariance_from_jacobian(J, {&a, &b}, {0.5, 0.5}, 1e-9, 1.0);
  const auto zero = covariance_from_jacobian(J, {&a, &b}, {0.5, 0.5}, 1e-9, 1.0, {0.0, 0.0});
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) EXPECT_NEAR(zero.covariance[i][j], plain.covariance[i][j], 1e-12);
  // One parameter: JᵀJ = 400; noise 300 leaves 100, so the variance is 4× (se 2×).
  std::vector<std::vector<double>> J1 = {{10.0}, {10.0}, {10.0}, {10.0}};
  const auto one = covariance_from_jacobian(J1, {&a}, {0.5}, 1e-9, 1.0);
  const auto noisy = covariance_from_jacobian(J1, {&a}, {0.5}, 1e-9, 1.0, {300.0});
  EXPECT_NEAR(one.covariance[0][0], 1.0 / 400.0, 1e-12);
  EXPECT_NEAR(noisy.covariance[0][0], 1.0 / 100.0, 1e-12);
  EXPECT_TRUE(noisy.identified[0]);
  const auto lost = covariance_from_jacobian(J1, {&a}, {0.5}, 1e-9, 1.0, {400.0});
  EXPECT_FALSE(lost.identified[0]);
  EXPECT_EQ(lost.identifiability.rank, 0);
}

// BOBYQA moves a start closer than its step to a bound; the per-coordinate steps prevent that down
// to a tenth of the step, and a start on a bound keeps the full step (Powell leaves it there).
TEST(BobyqaSteps, NoLargerThanTheRoomToTheNearerBoundFlooredAtATenth) {
  const auto s = bobyqa_steps({0.5, 0.08, 0.95, 0.0, 1.0, 0.001}, 0.15);
  ASSERT_EQ(s.size(), 6u);
  EXPECT_DOUBLE_EQ(s[0], 0.15);   // room 0.5: the full step
  EXPECT_DOUBLE_EQ(s[1], 0.08);   // room 0.08 (c0 = 16 in [0, 200]): the room
  EXPECT_NEAR(s[2], 0.05, 1e-15);  // room to the upper bound
  EXPECT_DOUBLE_EQ(s[3], 0.15);   // on the lower bound
  EXPECT_DOUBLE_EQ(s[4], 0.15);   // on the upper bound
  EXPECT_DOUBLE_EQ(s[5], 0.015);  // a hair from the bound: the floor
}
