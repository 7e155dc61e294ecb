// The reference laws of the diagnosis and the fit (χ², F, normal; diagnosis/distributions.hpp and
// uncertainty/chi2.hpp) down to p = 1e-30 and beyond, against values computed independently of
// Boost: closed forms evaluated with the C library (exp, erfc, atan, pow), and high-precision values
// computed with mpmath at 50 digits (gammainc, betainc, erfinv), quoted to 17 digits.
#include <cmath>
#include <limits>
#include <stdexcept>

#include <gtest/gtest.h>

#include "tilth/calibration/diagnosis/distributions.hpp"
#include "tilth/calibration/uncertainty/chi2.hpp"

using namespace tilth::calibration;

namespace {
// Relative agreement; a tail of 1e-30 must match to the same relative accuracy as one of 0.1.
::testing::AssertionResult relatively_near(double got, double want, double rel) {
  if (std::fabs(got - want) <= rel * std::fabs(want)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "got " << got << ", want " << want << " (relative error "
                                       << std::fabs(got - want) / std::fabs(want) << " > " << rel << ")";
}
constexpr double kRel = 1e-12;
}  // namespace

TEST(DistributionTails, ChiSquareTwoDofIsExpOfMinusHalfX) {
  // P(χ²₂ > x) = exp(−x/2); x = 138.155 is p = 1e-30, x = 600 is p ≈ 5e-131.
  for (double x : {0.1, 1.0, 9.21034037197618, 50.0, 100.0, 138.15510557964274, 300.0, 600.0}) {
    EXPECT_TRUE(relatively_near(chi2_upper_tail(x, 2.0), std::exp(-x / 2.0), kRel)) << "x = " << x;
    EXPECT_TRUE(relatively_near(chi2_sf(x, 2.0), std::exp(-x / 2.0), kRel)) << "x = " << x;
  }
}

TEST(DistributionTails, ChiSquareOneDofIsErfc) {
  // P(χ²₁ > x) = erfc(√(x/2)); x = 132.7999 is p = 1e-30.
  for (double x : {0.01, 1.0, 3.841458820694124, 25.0, 80.0, 132.79989270501422, 200.0})
    EXPECT_TRUE(relatively_near(chi2_upper_tail(x, 1.0), std::erfc(std::sqrt(x / 2.0)), kRel)) << "x = " << x;
}

TEST(DistributionTails, ChiSquareThreeAndFourDofClosedForms) {
  // k = 3: erfc(√(x/2)) + √(2x/π) e^(−x/2); k = 4: e^(−x/2) (1 + x/2).
  for (double x : {0.5, 5.0, 40.0, 120.0, 150.0}) {
    const double p3 = std::erfc(std::sqrt(x / 2.0)) + std::sqrt(2.0 * x / M_PI) * std::exp(-x / 2.0);
    EXPECT_TRUE(relatively_near(chi2_upper_tail(x, 3.0), p3, kRel)) << "x = " << x;
    EXPECT_TRUE(relatively_near(chi2_upper_tail(x, 4.0), std::exp(-x / 2.0) * (1.0 + x / 2.0), kRel)) << "x = " << x;
  }
}

TEST(DistributionTails, ChiSquareMatchesHighPrecisionValues) {
  struct Row {
    double x, k, p;
  };
  // mpmath gammainc(k/2, x/2, inf, regularized=True).
  for (const Row& r : {Row{150.0, 5.0, 1.3351378873003131e-30}, Row{100.0, 3.0, 1.5541594313896049e-21},
                       Row{160.0, 30.0, 1.1002556518118812e-19}, Row{250.0, 100.0, 7.7669364035391771e-15},
                       Row{12.0, 6.0, 0.061968804416658961}, Row{0.5, 7.0, 0.99944648139042497}})
    EXPECT_TRUE(relatively_near(chi2_upper_tail(r.x, r.k), r.p, kRel)) << "x = " << r.x << ", k = " << r.k;
  // Tabulated 95% and 99.9% points (any χ² table): 3.841459 (1 dof), 18.307038 (10), 124.342113 (100);
  // 29.588298 (10 dof, 0.001).
  EXPECT_NEAR(chi2_upper_tail(3.841459, 1.0), 0.05, 1e-7);
  EXPECT_NEAR(chi2_upper_tail(18.307038, 10.0), 0.05, 1e-7);
  EXPECT_NEAR(chi2_upper_tail(124.342113, 100.0), 0.05, 1e-7);
  EXPECT_NEAR(chi2_upper_tail(29.588298, 10.0), 0.001, 1e-8);
  // The lower tail and the upper tail add to one.
  for (double x : {0.3, 4.0, 25.0}) EXPECT_NEAR(chi2_cdf(x, 6.0) + chi2_sf(x, 6.0), 1.0, 1e-15);
}

TEST(DistributionTails, FClosedForms) {
  // F(2, d2): P(F > x) = (1 + 2x/d2)^(−d2/2); at d2 = 30, x = 200 it is 4.5e-18, at d2 = 60,
  // x = 300: 5.7e-32.
  for (double d2 : {3.0, 10.0, 30.0, 60.0})
    for (double x : {0.2, 1.0, 4.0, 30.0, 200.0, 300.0})
      EXPECT_TRUE(relatively_near(f_upper_tail(x, 2.0, d2), std::pow(1.0 + 2.0 * x / d2, -d2 / 2.0), kRel))
          << "x = " << x << ", d2 = " << d2;
  // F(1, 1) = t₁² (Cauchy): P(F > x) = (2/π) atan(1/√x); x = 4e58 is p = 3.2e-30.
  for (double x : {0.3, 1.0, 10.0, 1e10, 4e58})
    EXPECT_TRUE(relatively_near(f_upper_tail(x, 1.0, 1.0), 2.0 / M_PI * std::atan(1.0 / std::sqrt(x)), kRel))
        << "x = " << x;
}

TEST(DistributionTails, FMatchesHighPrecisionValues) {
  struct Row {
    double x, d1, d2, p;
  };
  // mpmath betainc(d2/2, d1/2, 0, d2/(d2 + d1 x), regularized=True).
  for (const Row& r : {Row{80.0, 4.0, 50.0, 4.20465861849566e-21}, Row{30.0, 5.0, 100.0, 1.658076255484712e-18},
                       Row{1e6, 3.0, 4.0, 3.3333229629862963e-12}, Row{3.0, 3.0, 12.0, 0.072765476813030528}})
    EXPECT_TRUE(relatively_near(f_upper_tail(r.x, r.d1, r.d2), r.p, kRel))
        << "x = " << r.x << ", d1 = " << r.d1 << ", d2 = " << r.d2;
  // Tabulated 95% point F(3, 20) = 3.098391 (any F table).
  EXPECT_NEAR(f_upper_tail(3.098391, 3.0, 20.0), 0.05, 1e-7);
}

TEST(DistributionTails, IncompleteGammaAndBetaClosedForms) {
  // Q(1, x) = e^(−x); Q(1/2, x) = erfc(√x); I_x(a, 1) = x^a; I_x(1, b) = 1 − (1 − x)^b.
  for (double x : {0.01, 0.7, 5.0, 60.0}) {
    EXPECT_TRUE(relatively_near(incomplete_gamma_q(1.0, x), std::exp(-x), kRel)) << x;
    EXPECT_TRUE(relatively_near(incomplete_gamma_q(0.5, x), std::erfc(std::sqrt(x)), kRel)) << x;
    EXPECT_TRUE(relatively_near(regularized_gamma_p(0.5, x), std::erf(std::sqrt(x)), kRel)) << x;
  }
  for (double x : {1e-12, 0.1, 0.5, 0.9}) {
    EXPECT_TRUE(relatively_near(incomplete_beta(x, 3.5, 1.0), std::pow(x, 3.5), kRel)) << x;
    EXPECT_TRUE(relatively_near(incomplete_beta(x, 1.0, 4.0), -std::expm1(4.0 * std::log1p(-x)), kRel)) << x;
  }
}

TEST(DistributionTails, NormalQuantileDownTo1e30) {
  // mpmath −√2 erfinv(1 − 2p), and the tabulated 97.5% point.
  EXPECT_TRUE(relatively_near(normal_quantile(1e-30), -11.464024688443616, kRel));
  EXPECT_TRUE(relatively_near(normal_quantile(1e-20), -9.2623400897984076, kRel));
  EXPECT_TRUE(relatively_near(normal_quantile(1e-10), -6.3613409024040562, kRel));
  EXPECT_TRUE(relatively_near(normal_quantile(0.001), -3.0902323061678135, kRel));
  EXPECT_NEAR(normal_quantile(0.975), 1.959963984540054, 1e-14);
  EXPECT_EQ(normal_quantile(0.5), 0.0);
  // Round trip through the C library's erfc: Φ(z) = erfc(−z/√2)/2.
  for (double p : {1e-30, 1e-15, 0.02, 0.3, 0.9})
    EXPECT_TRUE(relatively_near(0.5 * std::erfc(-normal_quantile(p) / std::sqrt(2.0)), p, 1e-12)) << p;
}

TEST(DistributionTails, EndsOfTheRangeAndBadArguments) {
  EXPECT_EQ(chi2_upper_tail(0.0, 3.0), 1.0);
  EXPECT_EQ(chi2_upper_tail(-1.0, 3.0), 1.0);
  EXPECT_EQ(chi2_upper_tail(std::numeric_limits<double>::infinity(), 3.0), 0.0);
  EXPECT_EQ(f_upper_tail(0.0, 2.0, 5.0), 1.0);
  EXPECT_EQ(f_upper_tail(std::numeric_limits<double>::infinity(), 2.0, 5.0), 0.0);
  EXPECT_EQ(chi2_cdf(0.0, 3.0), 0.0);
  EXPECT_EQ(incomplete_beta(0.0, 2.0, 3.0), 0.0);
  EXPECT_EQ(incomplete_beta(1.0, 2.0, 3.0), 1.0);
  // A tail far past 1e-300 underflows to 0 rather than failing.
  EXPECT_EQ(chi2_sf(1e4, 10.0), 0.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(chi2_upper_tail(1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(chi2_upper_tail(nan, 2.0), std::invalid_argument);
  EXPECT_THROW(chi2_sf(1.0, -1.0), std::invalid_argument);
  EXPECT_THROW(f_upper_tail(1.0, 0.0, 3.0), std::invalid_argument);
  EXPECT_THROW(f_upper_tail(nan, 1.0, 3.0), std::invalid_argument);
  EXPECT_THROW(incomplete_beta(0.5, -1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(incomplete_gamma_q(0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(regularized_gamma_p(1.0, -1.0), std::invalid_argument);
  EXPECT_THROW(normal_quantile(0.0), std::invalid_argument);
  EXPECT_THROW(normal_quantile(1.0), std::invalid_argument);
}
