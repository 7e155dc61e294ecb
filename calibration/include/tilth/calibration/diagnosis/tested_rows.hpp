#pragma once
// The rows the diagnosis tests: a finished fit's points, with time series aggregated per test.
//
// Samples of one series (same data set, observable and covariates apart from the series axis) are
// autocorrelated, so testing them one by one would inflate every statistic. Each series becomes
// ONE row: the mean of the raw residual y − f over its steady-state window (the last
// `steady_fraction` of the series axis), with a standard error that accounts for the correlation:
// the larger of an AR(1) error (bias-corrected lag-1 autocorrelation, marginal variance at least
// the stated one, exact finite-window variance of the mean) and a batch-means error over batches
// at least two correlation lengths long; each is converted from its Student-t law (few effective
// samples) to a normal score, so a row is N(0, 1) under the null and the χ² references hold.
// (Fixed batches of 10 samples in a window of ~5 correlation times gave 9–10% false positives
// at nominal 1%: adjacent batch means are correlated and the se itself is uncertain.)
// Samples before the window (the transient) are shown in the residual plots but not tested.
// Scalar points pass through unchanged. Every quantity the tests use (r, J, and the candidates'
// Z) is built through the same linear map, so r, J and Z stay consistent.
#include <map>
#include <string>
#include <vector>

#include "tilth/calibration/diagnosis/eigen.hpp"
#include "tilth/calibration/fit/fit_result.hpp"

namespace tilth::calibration {

struct Predictions;  // models/evaluate.hpp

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
  // Series only: the error estimates behind `scale` (see series_error in tested_rows.cpp).
  double independent_se = 0.0;          // stated noise as if the samples were independent
  double rho = 0.0;                     // bias-corrected lag-1 autocorrelation of the window
  double ar1_se = 0.0, ar1_dof = 0.0;   // AR(1) error of the mean and its Student-t dof
  double batch_se = 0.0;                // batch-means error over `batches` batches
  int batches = 0;
};

struct TestedRows {
  std::vector<TestedRow> rows;
  Eigen::VectorXd r;  // whitened residuals of the rows
  Eigen::MatrixXd J;  // whitened Jacobian of the rows (columns = fit.free_parameters)
  std::size_t n_series = 0, n_transient_points = 0, n_failed_points = 0;

  // Raw per-point changes of the prediction (one column per parameter, in fit point order) →
  // whitened row sensitivities, through the same aggregation as r and J.
  Eigen::MatrixXd whiten(const Eigen::MatrixXd& raw_point_derivatives) const;
  // Per-point noise covariances of those changes → per-row covariances of the whitened rows. The
  // members of a series row come from one run, so their errors count as fully correlated.
  std::vector<Eigen::MatrixXd> whiten_noise(const std::vector<Eigen::MatrixXd>& per_point) const;
  // A run's change from the fit's prediction (`run` in fit point order), through the same
  // whitening and aggregation as r: one entry per row, so a run is weighed as the baseline was.
  // A point whose run failed, or that `left_out` marks, counts as no change; what a row holding
  // one means is the caller's to decide (the trial steps drop it, the secant keeps the small step).
  Eigen::VectorXd whitened_change(const FitResult& fit, const Predictions& run,
                                  const std::vector<bool>& left_out = {}) const;
  Eigen::Index n_points() const { return n_points_; }

  Eigen::Index n_points_ = 0;
};

// The error of one model run at point p that the diagnosis counts: `own_error` (the run's standard
// error), or, where the fit probed the prediction's scatter between specimens
// (JobDataSet::scatter_probes), that scatter if larger. A single-specimen run at another θ is
// another chaotic draw of the DEM, which its own time-series error says nothing of. The tested
// rows' scale and the sensitivity runs' noise (diagnosis.cpp) both use it.
double run_error(double own_error, const PointResult& p);

// Throws std::invalid_argument when the fit has no points, a σ ≤ 0, or a Jacobian whose size does
// not match its points and free parameters. Failed points (ok = false) are left out and counted.
TestedRows build_tested_rows(const FitResult& fit, const AggregationOptions& options = {});

}  // namespace tilth::calibration
