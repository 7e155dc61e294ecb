#pragma once
// Peak, residual and their standard errors from a sampled load curve y(x) (shear box τ(δ),
// triaxial q(ε)). Shared by the shear box and the triaxial test.
//  - peak: the maximum of a 9-sample centred moving average (so one noisy sample does not set it);
//    its standard error: std of (raw − smoothed) over the curve / 3 (the average of 9 samples);
//  - residual: mean over the last 25% of x; its standard error from 4 batch means of that window;
//  - secant stiffness at half the peak: y/x where the smoothed curve first reaches peak/2.
#include <algorithm>
#include <cmath>
#include <vector>

namespace tilth::solver::detail {

struct CurveStats {
  double peak = 0.0, peak_se = 0.0, peak_x = 0.0, residual = 0.0, residual_se = 0.0, secant_half_peak = 0.0;
};

inline CurveStats curve_stats(const std::vector<double>& x, const std::vector<double>& y) {
  CurveStats s;
  const std::size_t n = y.size();
  if (n == 0) return s;
  std::vector<double> sm(n);
  const std::size_t hw = 4;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i >= hw ? i - hw : 0, b = std::min(n - 1, i + hw);
    double sum = 0.0;
    for (std::size_t k = a; k <= b; ++k) sum += y[k];
    sm[i] = sum / static_cast<double>(b - a + 1);
  }
  std::size_t ip = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (sm[i] > sm[ip]) ip = i;
  s.peak = sm[ip];
  s.peak_x = x[ip];
  double ss = 0.0;
  for (std::size_t i = 0; i < n; ++i) ss += (y[i] - sm[i]) * (y[i] - sm[i]);
  s.peak_se = std::sqrt(ss / static_cast<double>(n)) / 3.0;
  const double x_end = x.back(), x0 = 0.75 * x_end;
  std::vector<double> win;
  for (std::size_t i = 0; i < n; ++i)
    if (x[i] >= x0) win.push_back(y[i]);
  if (!win.empty()) {
    double m = 0.0;
    for (double v : win) m += v;
    s.residual = m / static_cast<double>(win.size());
    const std::size_t nb = 4, per = win.size() / nb;
    if (per > 0) {
      double bm2 = 0.0;
      for (std::size_t b = 0; b < nb; ++b) {
        double bm = 0.0;
        for (std::size_t k = b * per; k < (b + 1) * per; ++k) bm += win[k];
        bm /= static_cast<double>(per);
        bm2 += (bm - s.residual) * (bm - s.residual);
      }
      s.residual_se = std::sqrt(bm2 / static_cast<double>(nb - 1) / static_cast<double>(nb));
    }
  }
  for (std::size_t i = 0; i <= ip; ++i)
    if (sm[i] >= 0.5 * s.peak && x[i] > 0.0) {
      s.secant_half_peak = sm[i] / x[i];
      break;
    }
  return s;
}

}  // namespace tilth::solver::detail
