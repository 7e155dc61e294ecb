#include "tilth/calibration/diagnosis/tested_rows.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tilth::calibration {

namespace {
// Key of a series: data set, observable, and every covariate except the series axis.
std::string series_key(const PointResult& p) {
  std::string k = p.dataset + "|" + p.observable + "|" + p.series_axis;
  for (const auto& [name, value] : p.covariates)
    if (name != p.series_axis) k += "|" + name + "=" + std::to_string(value);
  return k;
}

double point_scale(const PointResult& p) { return std::sqrt(p.sigma * p.sigma + p.prediction_se * p.prediction_se); }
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
      row.scale = point_scale(pt);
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
      s2 += point_scale(pt) * point_scale(pt);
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
    row.independent_se = std::sqrt(s2 / static_cast<double>(m)) / std::sqrt(static_cast<double>(m));
    const int B = std::min<int>(options.max_batches, static_cast<int>(m / 2));
    if (B >= 2) {
      std::vector<double> means(B, 0.0);
      for (int b = 0; b < B; ++b) {
        const std::size_t lo = m * b / B, hi = m * (b + 1) / B;
        for (std::size_t k = lo; k < hi; ++k) means[b] += e[k];
        means[b] /= static_cast<double>(hi - lo);
      }
      double mean = 0.0;
      for (double v : means) mean += v / B;
      double var = 0.0;
      for (double v : means) var += (v - mean) * (v - mean) / (B - 1);
      row.batch_se = std::sqrt(var / B);
    }
    // Short windows make batch means underestimate the error when the correlation time is long;
    // an AR(1) estimate (lag-1 autocorrelation ρ̂) inflates the sample error by √((1+ρ̂)/(1−ρ̂)).
    double mean_e = 0.0;
    for (double v : e) mean_e += v / static_cast<double>(m);
    double c0 = 0.0, c1 = 0.0;
    for (std::size_t k = 0; k < m; ++k) c0 += (e[k] - mean_e) * (e[k] - mean_e);
    for (std::size_t k = 1; k < m; ++k) c1 += (e[k] - mean_e) * (e[k - 1] - mean_e);
    const double rho = c0 > 0.0 ? std::clamp(c1 / c0, 0.0, 0.99) : 0.0;
    const double ar1_se =
        m > 1 ? std::sqrt(c0 / static_cast<double>(m - 1) / static_cast<double>(m) * (1.0 + rho) / (1.0 - rho)) : 0.0;
    row.scale = std::max({row.batch_se, ar1_se, row.independent_se});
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

}  // namespace tilth::calibration
