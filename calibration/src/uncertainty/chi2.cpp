// Thin wrappers over Boost.Math: what stays here is the argument checking the callers rely on.
#include "tilth/calibration/uncertainty/chi2.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/special_functions/gamma.hpp>

namespace tilth::calibration {

namespace {
void check_gamma_arguments(const char* name, double a, double x) {
  if (!(a > 0) || !(x >= 0)) throw std::invalid_argument(std::string(name) + ": need a > 0, x >= 0");
}
void check_dof(const char* name, double dof) {
  if (!(dof > 0)) throw std::invalid_argument(std::string(name) + ": degrees of freedom must be > 0");
}
boost::math::chi_squared_distribution<double> chi2(double dof) { return boost::math::chi_squared_distribution<double>(dof); }
}  // namespace

double regularized_gamma_p(double a, double x) {
  check_gamma_arguments("regularized_gamma_p", a, x);
  return std::isinf(x) ? 1.0 : boost::math::gamma_p(a, x);
}

double regularized_gamma_q(double a, double x) {
  check_gamma_arguments("regularized_gamma_q", a, x);
  return std::isinf(x) ? 0.0 : boost::math::gamma_q(a, x);
}

double chi2_cdf(double x, double dof) {
  check_dof("chi2_cdf", dof);
  if (std::isnan(x)) throw std::invalid_argument("chi2_cdf: x is NaN");
  if (x <= 0) return 0.0;
  return std::isinf(x) ? 1.0 : boost::math::cdf(chi2(dof), x);
}

double chi2_sf(double x, double dof) {
  check_dof("chi2_sf", dof);
  if (std::isnan(x)) throw std::invalid_argument("chi2_sf: x is NaN");
  if (x <= 0) return 1.0;
  return std::isinf(x) ? 0.0 : boost::math::cdf(boost::math::complement(chi2(dof), x));
}

double normal_quantile(double p) {
  if (!(p > 0 && p < 1)) throw std::invalid_argument("normal_quantile: p must be in (0, 1)");
  return boost::math::quantile(boost::math::normal_distribution<double>(), p);
}

}  // namespace tilth::calibration
