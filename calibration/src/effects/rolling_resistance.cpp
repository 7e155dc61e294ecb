// rolling_resistance: a rolling-friction torque between balls (type-A, constant directional torque
// M_r = −μ_r R* F_n ω_rel/|ω_rel|, Ai, Chen, Rotter & Ooi 2011), standing in for grain angularity
// that spheres lack.
#include <cmath>

#include "tilth/calibration/effects/builtin.hpp"
#include "tilth/calibration/effects/effect.hpp"

namespace tilth::calibration {

namespace {
// Analytic surrogate (fast tests only): resisting rotation raises the macroscopic friction angle,
// with a plateau once rolling is blocked (Estrada, Taboada & Radjaï 2008; Iwashita & Oda 1998).
// We take φ_eff = φ + Δφ_max (1 − exp(−μ_r / μ_s)) with Δφ_max = 12° and μ_s = 0.1 (stated values
// of the right order for spheres), so the effect reshapes every bearing-capacity factor of the
// draft equation the way a stronger soil does.
void rolling_surrogate(SurrogateContext& ctx) {
  constexpr double dphi_max_deg = 12.0, mu_s = 0.1;
  const double mu_r = effect_parameter(ctx.request, "rolling_mu_r");
  ctx.base["phi_deg"] += dphi_max_deg * (1.0 - std::exp(-mu_r / mu_s));
}
}  // namespace

void register_rolling_resistance_effect() {
  Effect e;
  e.name = "rolling_resistance";
  e.description = "rolling-friction torque between balls, M_r = mu_r R* F_n, opposing relative rotation";
  e.citation =
      "Ai, Chen, Rotter & Ooi (2011), Assessment of rolling resistance models in DEM simulations, "
      "Powder Technology 206:269-282 (type A / type C models); Iwashita & Oda (1998)";
  EffectParameter p;
  p.name = "rolling_mu_r";
  p.unit = "-";
  p.lower = 0.0;
  p.upper = 0.5;
  p.neutral = 0.0;
  p.fd_step = 0.01;
  p.meaning = "rolling-friction coefficient (torque arm as a fraction of the effective radius)";
  e.parameters = {p};
  e.covariates = {"depth_m", "normal_stress_Pa", "confining_Pa"};
  e.analytic_surrogate = rolling_surrogate;
  e.solver_part = "rolling_resistance";
  e.solver_parameters = {{"rolling_mu_r", "mu_r"}};
  register_effect(std::move(e));
}

}  // namespace tilth::calibration
