#pragma once
// Small builders shared by the solver tests (header only; not a test executable).
#include <cmath>

#include "tilth/solver/system.hpp"

namespace tilth::solver::testing {

inline ContactModel linear(double kn, double ks, double mu) {
  ContactModel c;
  c.kn = kn;
  c.ks = ks;
  c.mu = mu;
  return c;
}

inline ContactModel with_ratio(ContactModel c, double beta_n, double beta_s) {
  c.damping = DampingMode::CriticalRatio;
  c.beta_n = beta_n;
  c.beta_s = beta_s;
  return c;
}

inline double sphere_mass(double r, double rho) { return rho * 4.0 / 3.0 * kPi * r * r * r; }

// Records a contact's duration and extreme overlap by watching a gap function each step.
struct ImpactRecorder {
  double t_start = -1.0, t_end = -1.0, max_overlap = 0.0, prev_gap = 1.0, prev_t = 0.0;
  template <class Gap>
  void sample(double t, Gap gap_now) {
    const double g = gap_now;
    if (prev_gap > 0.0 && g <= 0.0 && t_start < 0.0) t_start = prev_t + (t - prev_t) * prev_gap / (prev_gap - g);
    if (prev_gap <= 0.0 && g > 0.0 && t_start >= 0.0 && t_end < 0.0) t_end = prev_t + (t - prev_t) * (-prev_gap) / (g - prev_gap);
    if (-g > max_overlap) max_overlap = -g;
    prev_gap = g;
    prev_t = t;
  }
  double duration() const { return t_end - t_start; }
};

}  // namespace tilth::solver::testing
