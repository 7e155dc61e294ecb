#pragma once
// Tail probabilities of the χ² and F distributions (named *_upper_tail so they never clash with
// uncertainty/chi2.hpp), the two reference laws of the score test. Computed by Boost.Math, which
// evaluates the complement directly, so a tail stays a number far out (p = 1e-100 is not 0) and
// ranking by p never hits ties of zero.
namespace tilth::calibration {

// P(X > x) for X ~ χ²(k), k > 0. Returns 1 for x <= 0.
double chi2_upper_tail(double x, double k);

// P(X > x) for X ~ F(d1, d2), d1, d2 > 0. Returns 1 for x <= 0.
double f_upper_tail(double x, double d1, double d2);

// Regularised incomplete gamma Q(a, x) = Γ(a, x)/Γ(a) and incomplete beta I_x(a, b).
double incomplete_gamma_q(double a, double x);
double incomplete_beta(double x, double a, double b);

}  // namespace tilth::calibration
