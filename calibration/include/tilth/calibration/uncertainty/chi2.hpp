#pragma once
// χ² and normal distribution functions of the fit's goodness of fit and intervals (Boost.Math
// underneath). Bad arguments throw std::invalid_argument.
namespace tilth::calibration {
double regularized_gamma_p(double a, double x);  // P(a, x); a > 0, x >= 0
double regularized_gamma_q(double a, double x);  // Q(a, x) = 1 − P(a, x); a > 0, x >= 0
double chi2_cdf(double x, double dof);           // P(χ²_dof ≤ x)
double chi2_sf(double x, double dof);            // p-value P(χ²_dof ≥ x)
double normal_quantile(double p);                // inverse standard normal CDF, p in (0, 1)
}  // namespace tilth::calibration
