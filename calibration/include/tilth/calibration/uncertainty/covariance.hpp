#pragma once
// Covariance and identifiability from the whitened Jacobian (CALIBRATION.md §3).
// Work in unit-box coordinates (scale-aware: log parameters in ln θ), SVD J = U S Vᵀ.
// A direction v_k is NOT identified when s_k ≤ rank_tolerance·s_max, or when its 95% half-width
// 1.96/s_k exceeds the width of the unit box along v_k (1/max_j |v_kj|): the data cannot place
// it inside the bounds. Cov_u = pseudo-inverse of JᵀJ over the identified directions, then
// Cov_θ = D Cov_u D with D = diag(dθ/du). Null directions are named in ln θ space:
// ±(1,1)-like → "a/b: only the ratio is identified"; (1,−1)-like → "a·b: only the product is identified".
#include <string>
#include <vector>

#include "tilth/calibration/fit/fit_result.hpp"
#include "tilth/calibration/params/parameters.hpp"

namespace tilth::calibration {

struct CovarianceResult {
  std::vector<std::vector<double>> covariance;   // physical units
  std::vector<std::vector<double>> correlation;
  std::vector<double> se;                        // NaN where not identified
  std::vector<double> se_log;                    // se of ln θ (log-scaled parameters), else NaN
  std::vector<bool> identified;
  Identifiability identifiability;
};

// J_unit: rows = whitened residual (or prediction) derivatives, cols = ∂/∂u_j of the free params.
// jacobian_noise (optional, one entry per column): the expected Σ_i ε_ij² that scatter in the
// model's own predictions adds to column j of JᵀJ when J comes from differences of a chaotic
// simulator (each run a fresh draw). It is subtracted from the information's diagonal (the usual
// errors-in-variables bias correction); a direction left with no information is unidentified.
CovarianceResult covariance_from_jacobian(const std::vector<std::vector<double>>& J_unit,
                                          const std::vector<const ParameterSpec*>& free_specs,
                                          const std::vector<double>& theta, double rank_tolerance,
                                          double variance_scale, const std::vector<double>& jacobian_noise = {});

// "E_c·mu", "pb_sigma/pb_tau", "E_c^0.50·mu^-0.25·..." from a direction in ln θ space.
NullDirection name_null_direction(const std::vector<std::string>& names, const std::vector<double>& log_vector);

}  // namespace tilth::calibration
