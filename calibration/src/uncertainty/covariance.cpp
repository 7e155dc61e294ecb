// Covariance by SVD of the whitened Jacobian, with a pseudo-inverse over the identified directions
// and names for the ones that are not (CALIBRATION.md §3).
#include "tilth/calibration/uncertainty/covariance.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

// GCC 12 at -O3 -march=native reports -Wmaybe-uninitialized from inside Eigen's AVX-512 SVD
// kernels (a known false positive, not in this file's code); it must not fail -Werror.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <Eigen/Dense>

namespace tilth::calibration {

namespace {
std::string fmt_exp(double e) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", e);
  return buf;
}
std::string power(const std::string& name, double e) {
  if (std::abs(e - 1) < 0.05) return name;
  return name + "^" + fmt_exp(e);
}
}  // namespace

NullDirection name_null_direction(const std::vector<std::string>& names, const std::vector<double>& log_vector) {
  NullDirection nd;
  double norm = 0, wmax = 0;
  for (double w : log_vector) {
    norm += w * w;
    wmax = std::max(wmax, std::abs(w));
  }
  norm = std::sqrt(norm);
  std::vector<std::size_t> big;
  for (std::size_t j = 0; j < names.size(); ++j) {
    const double w = norm > 0 ? log_vector[j] / norm : 0;
    nd.log_vector[names[j]] = w;
    if (std::abs(log_vector[j]) >= 0.2 * wmax) big.push_back(j);
  }
  if (big.size() == 1) {
    nd.combination = names[big[0]];
    nd.description = names[big[0]] + ": not identified (the data do not depend on it)";
  } else if (big.size() == 2) {
    const std::size_t a = big[0], b = big[1];
    // Invariant exponents e ⊥ w: (w_b, −w_a), scaled so the first is 1.
    const double eb = -log_vector[a] / log_vector[b];
    if (std::abs(std::abs(eb) - 1) < 0.05) {
      if (eb > 0) {
        nd.combination = names[a] + "·" + names[b];
        nd.description = nd.combination + ": only the product is identified";
      } else {
        nd.combination = names[a] + "/" + names[b];
        nd.description = nd.combination + ": only the ratio is identified";
      }
    } else {
      nd.combination = names[a] + "·" + power(names[b], eb);
      nd.description = nd.combination + ": only this combination is identified, not " + names[a] + " and " + names[b] + " apart";
    }
  } else {
    std::string dir;
    for (std::size_t j : big) { if (!dir.empty()) dir += "·"; dir += power(names[j], log_vector[j] / norm); }
    nd.combination = dir;
    nd.description = "the direction " + dir + " (in ln θ) is not identified: moving along it leaves the predictions unchanged";
  }
  return nd;
}

CovarianceResult covariance_from_jacobian(const std::vector<std::vector<double>>& J_unit,
                                          const std::vector<const ParameterSpec*>& free_specs,
                                          const std::vector<double>& theta, double rank_tolerance, double variance_scale,
                                          const std::vector<double>& jacobian_noise) {
  const std::size_t p = free_specs.size();
  const std::size_t n = J_unit.size();
  CovarianceResult out;
  out.covariance.assign(p, std::vector<double>(p, 0.0));
  out.correlation.assign(p, std::vector<double>(p, 0.0));
  out.se.assign(p, std::numeric_limits<double>::quiet_NaN());
  out.se_log.assign(p, std::numeric_limits<double>::quiet_NaN());
  out.identified.assign(p, false);
  out.identifiability.n_free = static_cast<int>(p);
  if (p == 0) return out;

  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(std::max<std::size_t>(n, 1)), static_cast<Eigen::Index>(p));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < p; ++j) J(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = J_unit[i][j];
  Eigen::VectorXd s = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(p));
  Eigen::MatrixXd V;
  if (jacobian_noise.empty()) {
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullV);
    const Eigen::VectorXd s_min = svd.singularValues();
    V = svd.matrixV();
    s.head(s_min.size()) = s_min;
  } else {
    // Singular values of J are the square roots of the eigenvalues of JᵀJ; here of the corrected
    // information JᵀJ − diag(noise), in descending order like the SVD's.
    Eigen::MatrixXd F = J.transpose() * J;
    for (std::size_t j = 0; j < p; ++j) F(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(j)) -= jacobian_noise.at(j);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(F);
    const Eigen::Index np = static_cast<Eigen::Index>(p);
    V = Eigen::MatrixXd(np, np);
    for (Eigen::Index k = 0; k < np; ++k) {
      s(k) = std::sqrt(std::max(0.0, eig.eigenvalues()(np - 1 - k)));
      V.col(k) = eig.eigenvectors().col(np - 1 - k);
    }
  }
  const double smax = s.size() ? s(0) : 0.0;

  std::vector<std::string> names;
  for (const auto* sp : free_specs) names.push_back(sp->name);
  Eigen::MatrixXd cov_u = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(p), static_cast<Eigen::Index>(p));
  std::vector<double> max_null_component(p, 0.0);
  for (Eigen::Index k = 0; k < static_cast<Eigen::Index>(p); ++k) {
    out.identifiability.singular_values.push_back(s(k));
    const Eigen::VectorXd v = V.col(k);
    const double vmax = v.cwiseAbs().maxCoeff();
    const bool numerically_null = !(s(k) > rank_tolerance * smax) || s(k) <= 0;
    // The data place this direction inside the box only if its 95% half-width is smaller than the
    // box is wide along it (1/max|v_j| in unit coordinates).
    const bool too_wide = !numerically_null && 1.96 / s(k) > 1.0 / vmax;
    if (!numerically_null && !too_wide) {
      cov_u += v * v.transpose() / (s(k) * s(k));
      ++out.identifiability.rank;
      continue;
    }
    std::vector<double> w(p);
    for (std::size_t j = 0; j < p; ++j) {
      const auto& sp = *free_specs[j];
      // d ln θ / du: the direction in ln θ, where products and ratios read off directly.
      const double dln = sp.scale == Scale::log ? std::log(sp.upper) - std::log(sp.lower) : (sp.upper - sp.lower) / theta[j];
      w[j] = v(static_cast<Eigen::Index>(j)) * dln;
      max_null_component[j] = std::max(max_null_component[j], std::abs(v(static_cast<Eigen::Index>(j))));
    }
    out.identifiability.null_space.push_back(name_null_direction(names, w));
  }
  cov_u *= variance_scale;
  for (std::size_t a = 0; a < p; ++a) {
    out.identified[a] = max_null_component[a] < 0.05;
    for (std::size_t b = 0; b < p; ++b)
      out.covariance[a][b] = free_specs[a]->dtheta_du(theta[a]) * cov_u(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)) *
                             free_specs[b]->dtheta_du(theta[b]);
  }
  for (std::size_t a = 0; a < p; ++a) {
    if (!out.identified[a]) continue;
    out.se[a] = std::sqrt(std::max(0.0, out.covariance[a][a]));
    if (free_specs[a]->scale == Scale::log)
      out.se_log[a] = std::sqrt(std::max(0.0, cov_u(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(a)))) *
                      (std::log(free_specs[a]->upper) - std::log(free_specs[a]->lower));
  }
  for (std::size_t a = 0; a < p; ++a)
    for (std::size_t b = 0; b < p; ++b) {
      const double d = std::sqrt(out.covariance[a][a] * out.covariance[b][b]);
      out.correlation[a][b] = d > 0 ? out.covariance[a][b] / d : (a == b ? 1.0 : 0.0);
    }
  return out;
}

}  // namespace tilth::calibration
