#include "tilth/solver/contact_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "tilth/solver/types.hpp"

namespace tilth::solver {

double deformability_kn(double E, double r1, double r2) {
  const double r = r2 > 0.0 ? std::min(r1, r2) : r1;
  const double L = r2 > 0.0 ? r1 + r2 : r1;
  return kPi * r * r * E / L;
}

double ContactModel::normal_stiffness(double r1, double r2) const {
  return stiffness == StiffnessMode::Fixed ? kn : deformability_kn(E, r1, r2);
}

double ContactModel::shear_stiffness(double r1, double r2) const {
  return stiffness == StiffnessMode::Fixed ? ks : deformability_kn(E, r1, r2) / kappa;
}

double ContactModel::max_normal_stiffness(double r, bool wall) const {
  if (stiffness == StiffnessMode::Fixed) return kn;
  // kn(r, r2) peaks at r2 = r for ball pairs; against a wall L = r.
  return wall ? deformability_kn(E, r, 0.0) : deformability_kn(E, r, r);
}

void ContactModel::validate(const std::string& where) const {
  auto positive = [&](double v, const char* field) {
    if (!(v > 0.0) || !std::isfinite(v))
      throw std::invalid_argument(where + "." + field + ": must be > 0 (got " + std::to_string(v) + ")");
  };
  auto non_negative = [&](double v, const char* field) {
    if (!(v >= 0.0) || !std::isfinite(v))
      throw std::invalid_argument(where + "." + field + ": must be >= 0 (got " + std::to_string(v) + ")");
  };
  if (stiffness == StiffnessMode::Fixed) {
    positive(kn, "kn");
    positive(ks, "ks");
  } else {
    positive(E, "E_c");
    positive(kappa, "kappa");
  }
  non_negative(mu, "mu");
  if (damping == DampingMode::Absolute) {
    non_negative(cn, "cn");
    non_negative(cs, "cs");
  } else if (damping == DampingMode::CriticalRatio) {
    non_negative(beta_n, "beta_n");
    non_negative(beta_s, "beta_s");
    if (beta_n >= 1.0 || beta_s >= 1.0)
      throw std::invalid_argument(where + ".beta: critical damping ratio must be < 1");
  }
}

double damping_ratio_for_restitution(double e) {
  if (!(e > 0.0 && e <= 1.0)) throw std::invalid_argument("restitution must be in (0, 1]");
  if (e == 1.0) return 0.0;
  const double l = std::log(e);
  return -l / std::sqrt(kPi * kPi + l * l);
}

void set_absolute_damping(ContactModel& law, double c) {
  if (!(c >= 0.0)) throw std::invalid_argument("damping: c must be >= 0 Ns/m (got " + std::to_string(c) + ")");
  if (c > 0.0) {
    law.damping = DampingMode::Absolute;
    law.cn = law.cs = c;
  } else {
    law.damping = DampingMode::None;
    law.cn = law.cs = 0.0;
  }
}

}  // namespace tilth::solver
