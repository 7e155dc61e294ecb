// The score test's reference laws, from Boost.Math. What stays here is the argument checking the
// callers rely on (std::invalid_argument for a bad shape or NaN, 1 or 0 at the ends of the range).
#include "tilth/calibration/diagnosis/distributions.hpp"

#include <cmath>
#include <stdexcept>

#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/special_functions/beta.hpp>

#include "tilth/calibration/uncertainty/chi2.hpp"  // the χ² functions, shared with the fit

namespace tilth::calibration {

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
  return boost::math::ibeta(a, b, x);
}

double chi2_upper_tail(double x, double k) { return chi2_sf(x, k); }

double f_upper_tail(double x, double d1, double d2) {
  if (!(d1 > 0.0) || !(d2 > 0.0)) throw std::invalid_argument("f_upper_tail: degrees of freedom must be > 0");
  if (std::isnan(x)) throw std::invalid_argument("f_upper_tail: x is NaN");
  if (x <= 0.0) return 1.0;
  if (std::isinf(x)) return 0.0;
  return boost::math::cdf(boost::math::complement(boost::math::fisher_f_distribution<double>(d1, d2), x));
}

}  // namespace tilth::calibration
