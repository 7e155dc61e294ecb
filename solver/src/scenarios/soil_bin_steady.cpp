// Soil-bin observables: MSER-5 steady-state detection and batch means.
#include <algorithm>
#include <cmath>

#include "tilth/solver/scenarios/soil_bin.hpp"

namespace tilth::solver {

void batch_means(const std::vector<double>& y, std::size_t first, int batches, double& mean, double& se) {
  const std::size_t n = y.size() > first ? y.size() - first : 0;
  mean = 0.0;
  se = 0.0;
  if (n == 0) return;
  const std::size_t b = std::max<std::size_t>(1, std::min<std::size_t>(static_cast<std::size_t>(batches), n));
  const std::size_t len = n / b;
  std::vector<double> m(b, 0.0);
  for (std::size_t k = 0; k < b; ++k) {
    for (std::size_t i = 0; i < len; ++i) m[k] += y[first + k * len + i];
    m[k] /= static_cast<double>(len);
    mean += m[k];
  }
  mean /= static_cast<double>(b);
  if (b < 2) return;
  double var = 0.0;
  for (double v : m) var += (v - mean) * (v - mean);
  var /= static_cast<double>(b - 1);
  se = std::sqrt(var / static_cast<double>(b));
}

SteadyWindow detect_steady_state(const std::vector<double>& y) {
  SteadyWindow w;
  constexpr std::size_t kBatch = 5, kMinBatches = 20;
  const std::size_t nb = y.size() / kBatch;
  if (nb < 2 * kMinBatches) {
    w.note = "too few force samples (" + std::to_string(y.size()) + ") to detect a steady state";
    return w;
  }
  std::vector<double> z(nb, 0.0);
  for (std::size_t k = 0; k < nb; ++k) {
    for (std::size_t i = 0; i < kBatch; ++i) z[k] += y[k * kBatch + i];
    z[k] /= static_cast<double>(kBatch);
  }
  // MSER: d* = argmin_d  sum_{k>=d} (z_k - mean_d)^2 / (n - d)^2 over d <= n/2 (White 1997's
  // MSER-5; truncating more than half the run leaves too little to average).
  std::size_t best = 0;
  double best_v = 1e300;
  for (std::size_t d = 0; d <= nb / 2 && d + kMinBatches <= nb; ++d) {
    double s = 0.0, s2 = 0.0;
    for (std::size_t k = d; k < nb; ++k) {
      s += z[k];
      s2 += z[k] * z[k];
    }
    const double m = static_cast<double>(nb - d);
    const double v = (s2 - s * s / m) / (m * m);
    if (v < best_v) {
      best_v = v;
      best = d;
    }
  }
  // Is what is left steady? Regress 10 batch means of the window on their index: a slope whose
  // t-statistic exceeds 5.04 (two-sided p < 0.001 with 8 degrees of freedom) means the force is
  // still drifting. The earlier rule (MSER's minimum beyond half the run) flagged about one
  // reduced-fidelity DEM cut in ten whose force was merely noisy; a trend test asks the question
  // directly and errs at the stated rate.
  constexpr int kTrendBatches = 10;
  constexpr double kTrendT = 5.04;
  const std::size_t first = best * kBatch;
  const std::size_t len = (y.size() - first) / kTrendBatches;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  std::vector<double> bm(kTrendBatches, 0.0);
  for (int k = 0; k < kTrendBatches; ++k) {
    for (std::size_t i = 0; i < len; ++i) bm[k] += y[first + static_cast<std::size_t>(k) * len + i];
    bm[k] /= static_cast<double>(len);
    sx += k;
    sy += bm[k];
    sxx += static_cast<double>(k) * k;
    sxy += k * bm[k];
  }
  const double n = kTrendBatches;
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  const double icpt = (sy - slope * sx) / n;
  double sse = 0.0;
  for (int k = 0; k < kTrendBatches; ++k) sse += (bm[k] - icpt - slope * k) * (bm[k] - icpt - slope * k);
  const double se_slope = std::sqrt(sse / (n - 2.0) / (sxx - sx * sx / n));
  const double t = se_slope > 0.0 ? slope / se_slope : (slope != 0.0 ? 1e300 : 0.0);
  if (std::fabs(t) > kTrendT) {
    w.note = "no steady state: the force keeps changing (after MSER truncation at " + std::to_string(first) + " of " +
             std::to_string(y.size()) + " samples it still drifts by " + std::to_string(slope * (n - 1.0)) +
             " over the window, trend t = " + std::to_string(t) + ")";
    w.first = first;
    return w;
  }
  w.steady = true;
  w.first = best * kBatch;
  batch_means(y, w.first, 10, w.mean, w.se);
  return w;
}

}  // namespace tilth::solver
