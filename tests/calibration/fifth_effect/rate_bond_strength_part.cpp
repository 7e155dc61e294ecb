// The tutorial's file 1 (docs/effects.md, "Adding a fifth effect"): the solver part, as a user
// writes it in solver/src/effects/rate_bond_strength.cpp. Built here for the tutorial's tests.
#include <cmath>
#include <memory>

#include "fifth_effect.hpp"
#include "tilth/solver/effect_parts.hpp"

namespace tilth::solver {

namespace {
// Scales the bonds' tensile and shear strengths by 1 + beta ln(1 + v / v_ref) at the loading
// speed v, before they are installed: nothing changes in the step loop.
class RateBondStrength final : public EffectPart {
 public:
  RateBondStrength(double beta, double v_ref) : beta_(beta), v_ref_(v_ref) {}
  void set_bond_model(BondModel& bond, double speed_m_s) const override {
    const double gain = 1.0 + beta_ * std::log1p(speed_m_s / v_ref_);
    bond.sigma_c *= gain;
    bond.tau_c *= gain;
  }

 private:
  double beta_, v_ref_;
};
}  // namespace

void register_rate_bond_strength_part() {
  EffectPartType t;
  t.name = "rate_bond_strength";
  t.description = "parallel-bond strengths x (1 + beta ln(1 + v / v_ref)), v the loading speed";
  t.parameters = {{"beta", "-", 0.0, 2.0, 0.0, "strength gain per e-fold of loading rate"},
                  {"v_ref_m_s", "m/s", 1e-3, 10.0, 1.0, "reference loading speed"}};
  t.acts_in = {"soil_bin", "shear_box", "triaxial"};
  t.make = [](const EffectValues& v) { return std::make_unique<RateBondStrength>(v.at("beta"), v.at("v_ref_m_s")); };
  register_effect_part(std::move(t));
}

}  // namespace tilth::solver

