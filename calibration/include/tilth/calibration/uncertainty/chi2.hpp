#pragma once
// χ² distribution without Boost: regularised incomplete gamma by series / continued fraction
// (Numerical Recipes §6.2 scheme).
namespace tilth::calibration {
double regularized_gamma_p(double a, double x);  // P(a, x)
double regularized_gamma_q(double a, double x);  // Q(a, x) = 1 − P(a, x)
double chi2_cdf(double x, double dof);           // P(χ²_dof ≤ x)
double chi2_sf(double x, double dof);            // p-value P(χ²_dof ≥ x)
double normal_quantile(double p);                // inverse standard normal CDF (Acklam + Newton)
}  // namespace tilth::calibration
