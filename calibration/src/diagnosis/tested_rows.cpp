#include "tilth/calibration/diagnosis/tested_rows.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "tilth/calibration/diagnosis/distributions.hpp"
#include "tilth/calibration/models/evaluate.hpp"
#include "tilth/calibration/uncertainty/chi2.hpp"

namespace tilth::calibration {

namespace {
// Key of a series: data set, observable, and every covariate except the series axis.
std::string series_key(const PointResult& p) {
  std::string k = p.dataset + "|" + p.observable + "|" + p.series_axis;
  for (const auto& [name, value] : p.covariates)
    if (name != p.series_axis) k += "|" + name + "=" + std::to_string(value);
  return k;
}

// The scale the fit whitened the residual with (σ² + se², models/evaluate.cpp), to undo it.
double point_scale(const PointResult& p) { return std::sqrt(p.sigma * p.sigma + p.prediction_se * p.prediction_se); }
// The scale the diagnosis tests with: σ and the prediction's run_error. Without the probed
// scatter a shear box the static stage matched reads as a 6σ miss at the diagnosis's E_c, and an
// effect that raises the shear strength "explains" that draw (the reduced reproduction ranked
// capillary first).
double test_scale(const PointResult& p) {
  const double e = run_error(p.prediction_se, p);
  return std::sqrt(p.sigma * p.sigma + e * e);
}

// Variance of the mean of m samples of an AR(1) process with marginal variance s2 and lag-1
// correlation rho, exact for finite m (the asymptotic (1+ρ)/(1−ρ) overstates short windows).
double ar1_variance_of_mean(double s2, double rho, std::size_t m) {
  const double n = static_cast<double>(m);
  if (rho == 0.0) return s2 / n;
  const double f = (1.0 + rho) / (1.0 - rho) - 2.0 * rho * (1.0 - std::pow(rho, n)) / (n * (1.0 - rho) * (1.0 - rho));
  return s2 / n * std::max(f, 1e-3);
}

// Normal score of a Student-t statistic: the z with the same two-sided tail probability. Dividing
// the mean by se·t/z instead of se makes the row an N(0, 1) variate under the null even though se
// was estimated from a few effective samples (the χ² reference of the score test needs that).
double t_to_z_ratio(double t, double dof) {
  const double a = std::max(std::fabs(t), 1e-6);  // the ratio is smooth at 0; avoid 0/0
  const double p = f_upper_tail(a * a, 1.0, dof);  // P(|T_dof| > a)
  if (!(p > 0.0)) return 1.0;                      // beyond double range: no correction possible
  const double z = -normal_quantile(0.5 * p);
  return z > 0.0 ? a / z : 1.0;
}

struct SeriesError {
  double scale = 0, rho = 0, ar1_se = 0, ar1_dof = 0, batch_se = 0;
  int batches = 0;
};

// Error of a steady-state mean from its window e (raw residuals in order along the series axis).
// Two estimates; the larger one is used (each already t-corrected, see t_to_z_ratio):
//  - AR(1): marginal variance max(stated, sample) — a short correlated window's sample variance is
//    biased low; ρ̂ bias-corrected (Kendall: (mρ̂ + 1)/(m − 3), ρ̂ is biased low by ≈ (1+3ρ)/m);
//    finite-m variance of the mean; Student t with m_eff − 1 = m(1−ρ)/(1+ρ) − 1 degrees of freedom.
//  - batch means over batches at least two correlation lengths 2(1+ρ)/(1−ρ) long (≥ 2 batches,
//    ≤ max_batches), Student t with B − 1 degrees of freedom: model-free when the batches are
//    long enough; short batches are correlated and would understate the error.
// Why (measured, ρ = 0.9, windows of 100, 6 series): ten fixed batches of 10 samples gave a 9–10%
// false-positive rate at nominal 1% (adjacent batch means correlate); the uncorrected AR(1)
// plug-in alone ≈ 3%; this rule ≈ 0.5%, ≤ nominal from ρ = 0 to 0.97 (tests/calibration/test_diag_series).
SeriesError series_error(const std::vector<double>& e, double stated_var, int max_batches) {
  SeriesError out;
  const std::size_t m = e.size();
  double mean = 0.0;
  for (double v : e) mean += v / static_cast<double>(m);
  if (m < 4) {  // too short to estimate a correlation: independent samples, stated noise
    out.ar1_se = out.scale = std::sqrt(stated_var / static_cast<double>(m));
    return out;
  }
  double c0 = 0.0, c1 = 0.0;
  for (std::size_t k = 0; k < m; ++k) c0 += (e[k] - mean) * (e[k] - mean);
  for (std::size_t k = 1; k < m; ++k) c1 += (e[k] - mean) * (e[k - 1] - mean);
  const double n = static_cast<double>(m);
  const double rho_hat = c0 > 0.0 ? c1 / c0 : 0.0;
  out.rho = std::clamp((n * rho_hat + 1.0) / (n - 3.0), -0.5, 0.99);
  const double s2 = std::max(stated_var, c0 / (n - 1.0));
  out.ar1_se = std::sqrt(ar1_variance_of_mean(s2, out.rho, m));
  out.ar1_dof = std::max(1.0, n * (1.0 - out.rho) / (1.0 + out.rho) - 1.0);
  double scale = out.ar1_se * t_to_z_ratio(mean / out.ar1_se, out.ar1_dof);

  const double rho_pos = std::max(out.rho, 0.0);
  const double length = 2.0 * (1.0 + rho_pos) / (1.0 - rho_pos);
  const int B = std::clamp(static_cast<int>(n / length), 2, std::max(2, max_batches));
  std::vector<double> means(static_cast<std::size_t>(B), 0.0);
  for (int b = 0; b < B; ++b) {
    const std::size_t lo = m * static_cast<std::size_t>(b) / static_cast<std::size_t>(B);
    const std::size_t hi = m * static_cast<std::size_t>(b + 1) / static_cast<std::size_t>(B);
    for (std::size_t k = lo; k < hi; ++k) means[static_cast<std::size_t>(b)] += e[k];
    means[static_cast<std::size_t>(b)] /= static_cast<double>(hi - lo);
  }
  double bm = 0.0, var = 0.0;
  for (double v : means) bm += v / B;
  for (double v : means) var += (v - bm) * (v - bm) / (B - 1);
  out.batches = B;
  out.batch_se = std::sqrt(var / B);
  if (out.batch_se > 0.0)
    scale = std::max(scale, out.batch_se * t_to_z_ratio(mean / out.batch_se, static_cast<double>(B - 1)));
  out.scale = scale;
  return out;
}
}  // namespace

TestedRows build_tested_rows(const FitResult& fit, const AggregationOptions& options) {
  const std::size_t n = fit.points.size();
  const std::size_t p = fit.free_parameters.size();
  if (n == 0) throw std::invalid_argument("diagnosis: the fit has no data points");
  if (fit.jacobian.size() != n)
    throw std::invalid_argument("diagnosis: fit.json jacobian has " + std::to_string(fit.jacobian.size()) +
                                " rows, expected one per point (" + std::to_string(n) + ")");
  for (std::size_t i = 0; i < n; ++i) {
    if (fit.jacobian[i].size() != p)
      throw std::invalid_argument("diagnosis: fit.json jacobian row " + std::to_string(i) + " has " +
                                  std::to_string(fit.jacobian[i].size()) + " columns, expected " +
                                  std::to_string(p) + " (free_parameters)");
    if (!(fit.points[i].sigma > 0.0))
      throw std::invalid_argument("diagnosis: fit.json points[" + std::to_string(i) + "].sigma must be > 0");
  }

  TestedRows out;
  out.n_points_ = static_cast<Eigen::Index>(n);
  std::map<std::string, std::vector<std::size_t>> series;
  std::vector<std::string> series_order;
  for (std::size_t i = 0; i < n; ++i) {
    const PointResult& pt = fit.points[i];
    if (!pt.ok) {
      ++out.n_failed_points;
      continue;
    }
    if (pt.series_axis.empty()) {
      TestedRow row;
      row.dataset = pt.dataset;
      row.observable = pt.observable;
      row.label = pt.label;
      row.covariates = pt.covariates;
      row.members = {i};
      row.scale = test_scale(pt);
      out.rows.push_back(std::move(row));
    } else {
      const std::string key = series_key(pt);
      if (!series.count(key)) series_order.push_back(key);
      series[key].push_back(i);
    }
  }
  for (const auto& key : series_order) {
    std::vector<std::size_t> idx = series[key];
    const std::string axis = fit.points[idx.front()].series_axis;
    auto x_of = [&](std::size_t i) {
      const auto it = fit.points[i].covariates.find(axis);
      return it != fit.points[i].covariates.end() ? it->second : 0.0;
    };
    std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return x_of(a) < x_of(b); });
    const double x0 = x_of(idx.front()), x1 = x_of(idx.back());
    const double cut = x1 - options.steady_fraction * (x1 - x0);
    std::vector<std::size_t> window;
    for (std::size_t i : idx)
      if (x_of(i) >= cut) window.push_back(i);
    out.n_transient_points += idx.size() - window.size();
    const std::size_t m = window.size();
    double s2 = 0.0;
    std::vector<double> e(m);
    for (std::size_t k = 0; k < m; ++k) {
      const PointResult& pt = fit.points[window[k]];
      e[k] = pt.residual * point_scale(pt);  // raw residual y − f
      s2 += test_scale(pt) * test_scale(pt);
    }
    TestedRow row;
    const PointResult& first = fit.points[window.front()];
    row.dataset = first.dataset;
    row.observable = first.observable;
    row.series_axis = axis;
    row.label = first.label + " .. (steady-state mean of " + std::to_string(m) + " samples)";
    row.covariates = first.covariates;
    row.covariates.erase(axis);
    row.members = window;
    const double stated_var = s2 / static_cast<double>(m);  // mean stated variance of one sample
    row.independent_se = std::sqrt(stated_var / static_cast<double>(m));
    const SeriesError err = series_error(e, stated_var, options.max_batches);
    row.rho = err.rho;
    row.ar1_se = err.ar1_se;
    row.ar1_dof = err.ar1_dof;
    row.batch_se = err.batch_se;
    row.batches = err.batches;
    row.scale = err.scale;
    out.rows.push_back(std::move(row));
    ++out.n_series;
  }

  // r and J through the same map as whiten(): raw values, averaged over members, divided by scale.
  Eigen::MatrixXd rawJ(n, p);
  Eigen::VectorXd rawE(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double s = point_scale(fit.points[i]);
    rawE(i) = fit.points[i].residual * s;
    for (std::size_t j = 0; j < p; ++j) rawJ(i, j) = fit.jacobian[i][j] * s;
  }
  out.r = out.whiten(rawE);
  out.J = out.whiten(rawJ);
  if (!out.r.allFinite()) throw std::invalid_argument("diagnosis: fit.json residuals contain non-finite values");
  return out;
}

Eigen::MatrixXd TestedRows::whiten(const Eigen::MatrixXd& raw) const {
  if (raw.rows() != n_points_)
    throw std::invalid_argument("diagnosis: sensitivities have " + std::to_string(raw.rows()) +
                                " rows, the fit has " + std::to_string(n_points_) + " points");
  Eigen::MatrixXd out(static_cast<Eigen::Index>(rows.size()), raw.cols());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    Eigen::RowVectorXd acc = Eigen::RowVectorXd::Zero(raw.cols());
    for (std::size_t i : rows[k].members) acc += raw.row(static_cast<Eigen::Index>(i));
    out.row(static_cast<Eigen::Index>(k)) = acc / (static_cast<double>(rows[k].members.size()) * rows[k].scale);
  }
  return out;
}

Eigen::VectorXd TestedRows::whitened_change(const FitResult& fit, const Predictions& run,
                                            const std::vector<bool>& left_out) const {
  if (run.points.size() != fit.points.size())
    throw std::invalid_argument("diagnosis: a run gave " + std::to_string(run.points.size()) +
                                " predictions, the fit has " + std::to_string(fit.points.size()) + " points");
  Eigen::MatrixXd change = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(fit.points.size()), 1);
  for (const auto& row : rows)
    for (std::size_t i : row.members) {
      const bool out = i < left_out.size() && left_out[i];
      if (run.points[i].ok && !out) change(static_cast<Eigen::Index>(i), 0) = run.points[i].value - fit.points[i].prediction;
    }
  return whiten(change).col(0);
}

std::vector<Eigen::MatrixXd> TestedRows::whiten_noise(const std::vector<Eigen::MatrixXd>& per_point) const {
  if (static_cast<Eigen::Index>(per_point.size()) != n_points_)
    throw std::invalid_argument("diagnosis: sensitivity noise has " + std::to_string(per_point.size()) +
                                " rows, the fit has " + std::to_string(n_points_) + " points");
  std::vector<Eigen::MatrixXd> out;
  out.reserve(rows.size());
  for (const auto& row : rows) {
    Eigen::MatrixXd acc = Eigen::MatrixXd::Zero(per_point.front().rows(), per_point.front().cols());
    for (std::size_t i : row.members) acc += per_point[i];
    out.push_back(acc / (static_cast<double>(row.members.size()) * row.scale * row.scale));
  }
  return out;
}

double run_error(double own_error, const PointResult& p) {
  return std::isfinite(p.scatter_se) ? std::max(own_error, p.scatter_se) : own_error;
}

}  // namespace tilth::calibration
