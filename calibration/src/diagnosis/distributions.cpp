#include "tilth/calibration/diagnosis/distributions.hpp"

#include "tilth/calibration/uncertainty/chi2.hpp"  // the one incomplete-gamma implementation

#include <cmath>
#include <limits>
#include <stdexcept>

namespace tilth::calibration {

namespace {
constexpr double kEps = 1e-16;
constexpr double kTiny = 1e-300;
constexpr int kMaxIter = 10000;


// Continued fraction of the incomplete beta function (modified Lentz).
double beta_fraction(double x, double a, double b) {
  const double qab = a + b, qap = a + 1.0, qam = a - 1.0;
  double c = 1.0, d = 1.0 - qab * x / qap;
  if (std::fabs(d) < kTiny) d = kTiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m < kMaxIter; ++m) {
    const int m2 = 2 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1.0) < kEps) break;
  }
  return h;
}
}  // namespace

double incomplete_gamma_q(double a, double x) {
  if (!(a > 0.0)) throw std::invalid_argument("incomplete_gamma_q: shape a must be > 0");
  if (std::isnan(x)) throw std::invalid_argument("incomplete_gamma_q: x is NaN");
  if (x <= 0.0) return 1.0;
  return regularized_gamma_q(a, x);
}

double incomplete_beta(double x, double a, double b) {
  if (!(a > 0.0) || !(b > 0.0)) throw std::invalid_argument("incomplete_beta: a and b must be > 0");
  if (std::isnan(x)) throw std::invalid_argument("incomplete_beta: x is NaN");
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  const double front =
      std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x));
  // Use the fraction where it converges fast, the symmetry relation elsewhere.
  if (x < (a + 1.0) / (a + b + 2.0)) return front * beta_fraction(x, a, b) / a;
  return 1.0 - front * beta_fraction(1.0 - x, b, a) / b;
}

double chi2_upper_tail(double x, double k) {
  if (!(k > 0.0)) throw std::invalid_argument("chi2_upper_tail: degrees of freedom must be > 0");
  if (std::isinf(x) && x > 0) return 0.0;
  return incomplete_gamma_q(0.5 * k, 0.5 * x);
}

double f_upper_tail(double x, double d1, double d2) {
  if (!(d1 > 0.0) || !(d2 > 0.0)) throw std::invalid_argument("f_upper_tail: degrees of freedom must be > 0");
  if (std::isnan(x)) throw std::invalid_argument("f_upper_tail: x is NaN");
  if (x <= 0.0) return 1.0;
  if (std::isinf(x)) return 0.0;
  // P(F > x) = I_{d2/(d2 + d1 x)}(d2/2, d1/2); computed this way to keep tiny tails accurate.
  return incomplete_beta(d2 / (d2 + d1 * x), 0.5 * d2, 0.5 * d1);
}

}  // namespace tilth::calibration
