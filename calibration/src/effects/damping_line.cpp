// damping_line: the paper's speed-dependent viscous damping, c(v) = max(0, c0 + c1 v), applied by
// dashpots in parallel with every contact and bond, normal and shear.
#include <algorithm>

#include <fmt/format.h>

#include "tilth/calibration/effects/builtin.hpp"
#include "tilth/calibration/effects/effect.hpp"

namespace tilth::calibration {

namespace {
// Analytic surrogate (fast tests only, not the DEM): the dashpots of the balls in front of the
// tool face resist their relative motion with F = c(v)·v each; their number scales with the face
// area d·w over a ball's cross-section π r² (r = scenario "ball_radius_m", default the paper's
// soil-bin 11.5 mm), of which a fraction `engaged` = 0.05 (stated, not fitted) slides against the
// tool at the tool's speed. Hence draft gains c(v)·v·0.05·d·w/(π r²): a term linear in v (c0)
// plus one in v² (c1) that grows with depth, as in the paper's under-prediction at low speed.
void damping_surrogate(SurrogateContext& ctx) {
  constexpr double kPi = 3.14159265358979323846;
  constexpr double engaged = 0.05;
  const double c0 = effect_parameter(ctx.request, "damping_c0");
  const double c1 = effect_parameter(ctx.request, "damping_c1");
  const double r = ctx.scenario.value("ball_radius_m", 0.0115);
  const double c = std::max(0.0, c0 + c1 * ctx.speed_m_s);
  const double contacts = engaged * ctx.depth_m * ctx.width_m / (kPi * r * r);
  ctx.extra_draft_N += c * ctx.speed_m_s * contacts;
}
}  // namespace

void register_damping_line_effect() {
  Effect e;
  e.name = "damping_line";
  e.description =
      "viscous damping c(v) = max(0, c0 + c1 v) in contacts and bonds, normal and shear; v = tool speed";
  e.citation =
      "the paper (000_ab363ac2c6b08a3b), section 3.9: c(v) = 31.5 - 13.6 v fitted per speed; "
      "dashpot in parallel with the linear contact as in Cundall & Strack (1979)";
  EffectParameter c0;
  c0.name = "damping_c0";
  c0.unit = "Ns/m";
  c0.lower = 0.0;
  c0.upper = 200.0;
  c0.neutral = 0.0;
  // Steps large enough that a DEM draft moves well above its run-to-run noise (about 5% at reduced
  // fidelity): c = 20 Ns/m raises the reduced bin's draft at 0.8 m/s by about 28% (measured, 8
  // seeds), c = 5 Ns/m by only ~1.3 noise SDs, which left the score test differentiating noise.
  c0.fd_step = 20.0;
  c0.meaning = "damping coefficient at zero speed (intercept of the line)";
  EffectParameter c1;
  c1.name = "damping_c1";
  c1.unit = "Ns^2/m";
  c1.lower = -100.0;
  c1.upper = 100.0;
  c1.neutral = 0.0;
  c1.fd_step = 5.0;
  // At c0 = c1 = 0 the clamp max(0, ·) has a kink: a negative c1 gives c ≡ 0 (no change), so a
  // central difference would halve the slope. Step into the region where the effect is on.
  c1.step_rule = StepRule::Forward;
  c1.meaning = "change of the damping coefficient per m/s of tool speed (slope of the line)";
  e.parameters = {c0, c1};
  e.covariates = {"speed_m_s", "depth_m"};
  e.analytic_surrogate = damping_surrogate;
  // Where the straight line is the model: c(v) ≥ 0 at every tested speed (with c0 ≥ 0, its
  // bound, c0 + c1 v ≥ 0 at the fastest suffices). There each speed's draft responds to c(v)
  // itself, linearly in (c0, c1), as the differences measured; beyond it the clamp switches the
  // dashpots off at the fast speeds and the linearised model predicts a change the DEM does not
  // make (measured: on the planted tool-friction set with probed shear-box scatter, a line with
  // c(0.8) = 0 and c1 = −11, off at every tested speed, "explained" 58 of a weighted SS of 85).
  // So the evidence (LM, p) is counted there only. A line that crosses zero inside the range (the
  // paper's, at 2.3 m/s) is piecewise: the refit may go there, so the predicted drop and the
  // start only need the line on at the slowest speed (below that it is off everywhere).
  e.domain = [](const CovariateRanges& ranges) {
    std::vector<DomainConstraint> out;
    const auto it = ranges.find("speed_m_s");
    if (it == ranges.end()) return out;
    const auto [slow, fast] = it->second;
    out.push_back({{1.0, slow}, 0.0,
                   fmt::format("c0 + c1 v >= 0 at the slowest tested speed v = {:.3g} m/s (below, the clamped line is "
                               "off at every tested speed)", slow)});
    out.push_back({{1.0, fast}, 0.0,
                   fmt::format("c0 + c1 v >= 0 at the fastest tested speed v = {:.3g} m/s, for the evidence (where "
                               "the clamped line is linear at every tested speed)", fast),
                   true});
    return out;
  };
  e.solver_part = "damping_line";
  e.solver_parameters = {{"damping_c0", "c0"}, {"damping_c1", "c1"}};
  // The line is a function of the tool's speed (the paper's eq. 6, fitted per tillage speed); the
  // paper calibrated the quasi-static tests without it, so it acts in the soil bin only.
  e.dem_scenarios = {"soil_bin"};
  register_effect(std::move(e));
}

}  // namespace tilth::calibration
