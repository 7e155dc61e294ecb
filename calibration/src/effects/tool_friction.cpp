// tool_friction: a ball–tool friction coefficient separate from the ball–ball one.
#include <cmath>

#include "tilth/calibration/effects/builtin.hpp"
#include "tilth/calibration/effects/effect.hpp"

namespace tilth::calibration {

namespace {
// Analytic surrogate (fast tests only): the soil–tool friction angle of the draft equation follows
// the ball–tool friction, tan δ_eff = ratio · tan δ (Coulomb friction on the tool face).
void tool_friction_surrogate(SurrogateContext& ctx) {
  constexpr double kPi = 3.14159265358979323846;
  const double ratio = effect_parameter(ctx.request, "tool_mu_ratio");
  const double delta = ctx.base["delta_deg"] * kPi / 180.0;
  ctx.base["delta_deg"] = std::atan(ratio * std::tan(delta)) * 180.0 / kPi;
}
}  // namespace

void register_tool_friction_effect() {
  Effect e;
  e.name = "tool_friction";
  e.description = "ball-tool Coulomb friction tool_mu = tool_mu_ratio * mu, separate from ball-ball mu";
  e.citation =
      "Coulomb friction on the tool wall as in Cundall & Strack (1979); soil-metal friction angle "
      "delta of Reece (1964) / McKyes (1985) earthmoving equation";
  EffectParameter p;
  p.name = "tool_mu_ratio";
  p.unit = "-";
  // Bounds from the physics, not from a data set: against the paper's ball-ball mu 0.6, 0.2 is a
  // tool mu of 0.12, near the slickest soil-tool contacts (PTFE-coated tools, roughly 0.1-0.2;
  // soil on steel is roughly 0.2-0.6, the soil-metal angle delta of McKyes 1985), and 2.5 a tool
  // rougher than the soil itself.
  p.lower = 0.2;
  p.upper = 2.5;
  p.neutral = 1.0;
  // Backward first, and far: measured with `tilth synthesize` on the planted soil-bin spec
  // (docs/measurements.md, planted DEM diagnoses), a tool 4 times smoother (ratio 0.25)
  // lowers the DEM draft by 13–19% and halves the vertical force, while a rougher one (2.5)
  // changes the draft by −5% to +3%, within the scatter: on a rough tool the balls stick and roll
  // instead of sliding, so the response has a kink at neutral. A central ±0.05 straddles it and
  // was within the noise (LM 0.2 on the planted set). The rougher side is measured only when the
  // smoother side's estimate asks for it (StepRule::BackwardFirst).
  p.fd_step = 0.5;
  p.step_rule = StepRule::BackwardFirst;
  p.meaning = "ball-tool friction as a multiple of the ball-ball friction mu";
  e.parameters = {p};
  e.covariates = {"depth_m", "speed_m_s"};
  e.analytic_surrogate = tool_friction_surrogate;
  e.solver_part = "tool_friction";
  e.solver_parameters = {{"tool_mu_ratio", "mu_ratio"}};
  register_effect(std::move(e));
}

}  // namespace tilth::calibration
