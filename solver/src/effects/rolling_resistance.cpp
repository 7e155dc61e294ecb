// Rolling resistance, Ai et al. (2011) type C (see the header for the model and its citation).
#include "tilth/solver/effects/rolling_resistance.hpp"

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "tilth/solver/effect_parts.hpp"
#include "tilth/solver/system.hpp"

namespace tilth::solver {

RollingResistance::RollingResistance(RollingResistanceParams p) : p_(p) {
  if (!(p_.mu_r >= 0.0)) throw std::invalid_argument("rolling_resistance mu_r: must be >= 0 (got " + std::to_string(p_.mu_r) + ")");
  if (!(p_.eta_r >= 0.0)) throw std::invalid_argument("rolling eta_r: must be >= 0 (got " + std::to_string(p_.eta_r) + ")");
}

void RollingResistance::attach(System& system) { off_ = system.pairs().add_field("rolling_moment", 3, /*odd=*/true); }

void RollingResistance::add_forces(System& sys, ForceSink& sink) {
  if (!(p_.mu_r > 0.0)) return;
  PairList& P = sys.pairs();
  const Balls& B = sys.balls;
  const double dt = sys.dt();
  const double mu_r = p_.mu_r, eta = p_.eta_r;
  const int off = off_;
  sys.parallel_for_pairs([&](int tid, std::size_t p) {
    double* M = P.extra_of(p) + off;
    if (!(P.flags[p] & pair_flag::kTouching) || !(P.fn[p] > 0.0)) {
      if (M[0] != 0.0 || M[1] != 0.0 || M[2] != 0.0) {
        M[0] = M[1] = M[2] = 0.0;
        P.flags[p] &= static_cast<std::uint8_t>(~pair_flag::kPartState);
      }
      return;
    }
    const std::uint32_t a = P.a[p], b = P.b[p];
    const double ra = B.r[a], rb = B.r[b];
    const Vec3 n = (B.x[b] - B.x[a]).normalized();
    const double rstar = ra * rb / (ra + rb);
    const double kr = 2.25 * sys.pair_kn(a, b) * mu_r * mu_r * rstar * rstar;
    const Vec3 wrel = B.w[b] - B.w[a];
    const Vec3 wt = wrel - wrel.dot(n) * n;
    // Rotate last step's moment into the new tangent plane, keeping its magnitude.
    Vec3 Mk(M[0], M[1], M[2]);
    const double mn = Mk.dot(n);
    if (mn != 0.0) {
      const double m0 = Mk.squaredNorm();
      Mk -= mn * n;
      const double m1 = Mk.squaredNorm();
      if (m1 > 0.0) Mk *= std::sqrt(m0 / m1);
    }
    Mk -= (kr * dt) * wt;
    const double mmax = mu_r * rstar * P.fn[p];
    const double m2 = Mk.squaredNorm();
    Vec3 Mt;
    if (m2 > mmax * mmax) {
      Mk *= mmax / std::sqrt(m2);  // fully mobilised: plastic, no dashpot
      Mt = Mk;
    } else {
      const double Ia = B.inv_I[a] > 0.0 ? 1.0 / B.inv_I[a] + B.m[a] * ra * ra : 0.0;
      const double Ib = B.inv_I[b] > 0.0 ? 1.0 / B.inv_I[b] + B.m[b] * rb * rb : 0.0;
      const double Ir = (Ia > 0.0 && Ib > 0.0) ? 1.0 / (1.0 / Ia + 1.0 / Ib) : (Ia > 0.0 ? Ia : Ib);
      Mt = Mk - (eta * 2.0 * std::sqrt(Ir * kr)) * wt;
    }
    M[0] = Mk.x();
    M[1] = Mk.y();
    M[2] = Mk.z();
    P.flags[p] |= pair_flag::kPartState;
    sink.add_torque(tid, b, Mt);
    sink.add_torque(tid, a, -Mt);
  });
}

namespace {
// The effect part: adds the RollingResistance ContactPart when mu_r > 0.
class RollingResistanceEffect final : public EffectPart {
 public:
  explicit RollingResistanceEffect(RollingResistanceParams p) : p_(p) {}
  void add_contact_parts(System& system, const EffectSite& /*site*/) const override {
    if (p_.mu_r > 0.0) system.add_part(std::make_unique<RollingResistance>(p_));
  }

 private:
  RollingResistanceParams p_;
};
}  // namespace

void register_rolling_resistance_part() {
  EffectPartType t;
  t.name = "rolling_resistance";
  t.description = "rolling-friction torque between touching balls (Ai et al. 2011, type C)";
  t.parameters = {{"mu_r", "-", 0.0, 1.0, 0.0, "rolling-friction coefficient (torque arm as a fraction of R*)"},
                  {"eta_r", "-", 0.0, 1.0, 0.3, "viscous ratio of the rolling dashpot (Ai et al. use 0.3)"}};
  t.acts_in = {"soil_bin", "shear_box", "triaxial", "generic"};
  t.make = [](const EffectValues& v) {
    return std::make_unique<RollingResistanceEffect>(RollingResistanceParams{v.at("mu_r"), v.at("eta_r")});
  };
  register_effect_part(std::move(t));
}

}  // namespace tilth::solver
