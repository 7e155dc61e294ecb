#include "tilth/calibration/diagnosis/secant_prediction.hpp"

#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "tilth/calibration/diagnosis/score_test.hpp"

namespace tilth::calibration {

SecantPrediction secant_prediction(const Diagnosis& d, const Candidate& c, const FitResult& baseline,
                                   const Predictions& at_one_step) {
  const Eigen::Index n = d.rows.r.size();
  if (at_one_step.points.size() != baseline.points.size()) {
    SecantPrediction out;
    out.reason = "the one-step run does not match the diagnosis's rows";
    return out;
  }
  // A tested point whose run failed (a cut without a steady state) says nothing of the law there:
  // its row keeps the small step's signature, and the update acts on the other rows alone.
  std::vector<bool> row_failed(static_cast<std::size_t>(n), false);
  std::string first_failure;
  for (std::size_t k = 0; k < row_failed.size(); ++k)
    for (std::size_t i : d.rows.rows[k].members) {
      const Prediction& p = at_one_step.points[i];
      if (p.ok) continue;
      row_failed[k] = true;
      if (first_failure.empty())
        first_failure = fmt::format("{} ({}): {}", baseline.points[i].label, baseline.points[i].dataset, p.error);
    }
  return secant_prediction_from_change(d, c, d.rows.whitened_change(baseline, at_one_step), row_failed,
                                       first_failure);
}

SecantPrediction secant_prediction_from_change(const Diagnosis& d, const Candidate& c, Eigen::VectorXd dR,
                                               const std::vector<bool>& row_failed, const std::string& first_failure,
                                               FailedRows failed_rows) {
  SecantPrediction out;
  out.first_failure = first_failure;
  const Eigen::Index q = static_cast<Eigen::Index>(c.parameters.size());
  const Eigen::Index n = d.rows.r.size();
  if (q == 0 || c.Z.cols() != q || c.Z.rows() != n || dR.size() != n ||
      row_failed.size() != static_cast<std::size_t>(n)) {
    out.reason = "the one-step run does not match the diagnosis's rows";
    return out;
  }
  Eigen::VectorXd gamma(q), metric(q);
  for (Eigen::Index j = 0; j < q; ++j) {
    const CandidateParameter& p = c.parameters[static_cast<std::size_t>(j)];
    gamma(j) = p.start - p.neutral;
    const double width = p.upper - p.lower;
    metric(j) = width > 0.0 ? 1.0 / (width * width) : 1.0;
  }
  const double gDg = gamma.dot(metric.cwiseProduct(gamma));
  if (!(gDg > 0.0)) {
    out.reason = "the one-step start is the neutral value";
    return out;
  }
  const Eigen::VectorXd small_step = c.Z * gamma;
  for (Eigen::Index k = 0; k < n; ++k)
    if (row_failed[static_cast<std::size_t>(k)]) {
      dR(k) = small_step(k);
      ++out.rows_kept;
    }
  if (out.rows_kept == n) {
    out.reason = "the one-step run failed on every tested row (" + out.first_failure + ")";
    return out;
  }
  const Eigen::VectorXd w = metric.cwiseProduct(gamma) / gDg;
  const Eigen::MatrixXd Z_secant = c.Z + (dR - small_step) * w.transpose();
  if (!Z_secant.allFinite()) {
    out.reason = "the one-step run's change is not finite";
    return out;
  }
  ScoreTestOptions so;
  so.sigma2 = d.sigma2;
  so.nu_threshold = d.options.nu_threshold;
  // Left out, a failed row goes with its residual: r, J and the secant's signature on the rest.
  const bool subset = failed_rows == FailedRows::leave_out && out.rows_kept > 0;
  const Eigen::Index m = subset ? n - out.rows_kept : n;
  Eigen::VectorXd r(m);
  Eigen::MatrixXd J(m, d.rows.J.cols()), Z(m, q);
  for (Eigen::Index k = 0, i = 0; k < n; ++k) {
    if (subset && row_failed[static_cast<std::size_t>(k)]) continue;
    r(i) = d.rows.r(k);
    J.row(i) = d.rows.J.row(k);
    Z.row(i) = Z_secant.row(k);
    ++i;
  }
  const ScoreTest t = score_test(r, ResidualProjector(J), Z, so, {}, c.restriction);
  out.available = true;
  out.predicted_drop = t.predicted_drop;
  out.delta_bic = t.delta_bic;
  return out;
}

}  // namespace tilth::calibration
