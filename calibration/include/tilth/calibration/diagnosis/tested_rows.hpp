#pragma once
// The rows the diagnosis tests: a finished fit's points, with time series aggregated per test.
//
// Samples of one series (same data set, observable and covariates apart from the series axis) are
// autocorrelated, so testing them one by one would inflate every statistic. Each series becomes
// ONE row: the mean of the raw residual y − f over its steady-state window (the last
// `steady_fraction` of the series axis), with a standard error from batch means over that window
// (B = min(10, ⌊m/2⌋) contiguous batches) or from an AR(1) fit of the window (lag-1
// autocorrelation ρ̂: sample error × √((1+ρ̂)/(1−ρ̂)), whichever is larger), floored at the independent-noise value
// sqrt(mean s²/m) so a short, smooth window never claims more precision than its samples have.
// Samples before the window (the transient) are shown in the residual plots but not tested.
// Scalar points pass through unchanged. Every quantity the tests use (r, J, and the candidates'
// Z) is built through the same linear map, so r, J and Z stay consistent.
#include <map>
#include <string>
#include <vector>

#include "tilth/calibration/diagnosis/eigen.hpp"
#include "tilth/calibration/fit/fit_result.hpp"

namespace tilth::calibration {

struct AggregationOptions {
  double steady_fraction = 0.5;  // share of the series axis range counted as steady state
  int max_batches = 10;
};

struct TestedRow {
  std::string dataset, observable, label;
  std::map<std::string, double> covariates;  // without the series axis for an aggregated series
  std::string series_axis;                   // "" for a scalar point
  std::vector<std::size_t> members;          // fit point indices averaged (1 for a scalar point)
  double scale = 1.0;                        // whitening: s (scalar) or the batch-means se
  double batch_se = 0.0, independent_se = 0.0;  // series only: the two candidate errors
};

struct TestedRows {
  std::vector<TestedRow> rows;
  Eigen::VectorXd r;  // whitened residuals of the rows
  Eigen::MatrixXd J;  // whitened Jacobian of the rows (columns = fit.free_parameters)
  std::size_t n_series = 0, n_transient_points = 0, n_failed_points = 0;

  // Raw per-point changes of the prediction (one column per parameter, in fit point order) →
  // whitened row sensitivities, through the same aggregation as r and J.
  Eigen::MatrixXd whiten(const Eigen::MatrixXd& raw_point_derivatives) const;
  Eigen::Index n_points() const { return n_points_; }

  Eigen::Index n_points_ = 0;
};

// Throws std::invalid_argument when the fit has no points, a σ ≤ 0, or a Jacobian whose size does
// not match its points and free parameters. Failed points (ok = false) are left out and counted.
TestedRows build_tested_rows(const FitResult& fit, const AggregationOptions& options = {});

}  // namespace tilth::calibration
