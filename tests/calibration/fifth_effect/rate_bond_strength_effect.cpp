// The tutorial's file 2 (docs/effects.md, "Adding a fifth effect"): the calibration effect, as a
// user writes it in calibration/src/effects/rate_bond_strength.cpp. Built here for the tutorial's
// tests.
#include <cmath>

#include "fifth_effect.hpp"
#include "tilth/calibration/effects/effect.hpp"

namespace tilth::calibration {

// Bonds (and the cohesion they give the soil) are stronger when loaded faster: logarithmic rate
// strengthening, σ̄(ε̇) = σ̄ (1 + β ln(1 + ε̇/ε̇_ref)), as in rate-and-state friction (Dieterich 1979)
// and rate-dependent cemented sands. In the soil bin the loading rate scales with tool speed.
void register_rate_bond_strength_effect() {
  Effect e;
  e.name = "rate_bond_strength";
  e.description = "parallel-bond strengths grow with loading rate: x (1 + beta ln(1 + v / 1 m/s))";
  e.citation = "Dieterich (1979), J. Geophys. Res. 84:2161 (logarithmic rate strengthening)";
  EffectParameter beta;
  beta.name = "bond_rate_beta";
  beta.unit = "-";
  beta.lower = 0.0;
  beta.upper = 2.0;  // the solver part's valid range
  beta.neutral = 0.0;  // β = 0: rate-independent bonds, the model without the effect
  // A DEM draft moves by its own scatter between any two parameter sets, so the step must move
  // the strengths by several percent: 0.1 is x1.06 at 0.8 m/s, x1.15 at 3.5 m/s.
  beta.fd_step = 0.1;
  beta.meaning = "strength gain per e-fold of loading rate";
  e.parameters = {beta};
  e.covariates = {"speed_m_s", "depth_m"};
  // Analytic surrogate (fast tests only): the soil's cohesion follows the bond strength.
  e.analytic_surrogate = [](SurrogateContext& ctx) {
    const double b = effect_parameter(ctx.request, "bond_rate_beta");
    ctx.base["cohesion_Pa"] *= 1.0 + b * std::log1p(ctx.speed_m_s / 1.0);
  };
  // In the DEM: the solver part of file 1, our bond_rate_beta setting its beta.
  e.solver_part = "rate_bond_strength";
  e.solver_parameters = {{"bond_rate_beta", "beta"}};
  register_effect(std::move(e));
}

}  // namespace tilth::calibration
