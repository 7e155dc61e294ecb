// capillary: liquid-bridge cohesion from water content, the moisture effect of the paper's title.
#include <cmath>

#include "tilth/calibration/effects/builtin.hpp"
#include "tilth/calibration/effects/effect.hpp"

namespace tilth::calibration {

namespace {
// Analytic surrogate (fast tests only): an apparent cohesion from pendular bridges.
//  - bridge force at contact between equal spheres of radius R, perfectly wetting (θ = 0):
//    F_b = 2π R γ_s (Willett, Adans, Johnson & Seville 2000, separation 0);
//  - tensile strength of the packing (Rumpf 1962): σ_t = (1 − n)/(π n) · k · F_b / (2R)², with
//    porosity n (request "porosity", default 0.4) and coordination k = 6;
//  - the share of contacts holding a bridge rises with water content w and falls again towards
//    the funicular regime: χ(w) = (w/w_p) exp(1 − w/w_p), w_p = 0.1 (stated);
//  - Mohr–Coulomb: apparent cohesion c_cap = χ σ_t tan φ, added to the soil cohesion.
// The grain radius is scenario "grain_radius_m", else the constant capillary_grain_radius_m
// (0.25 mm, a medium sand): capillary cohesion of real soil comes from its fine grains, not from
// the DEM's coarse balls. The DEM scales its bridges to the same grains (coarse graining,
// solver/include/tilth/solver/effects/capillary.hpp), so both see the same bulk tensile strength.
void capillary_surrogate(SurrogateContext& ctx) {
  constexpr double kPi = 3.14159265358979323846;
  constexpr double w_p = 0.1, k = 6.0;
  const double w = effect_parameter(ctx.request, "capillary_water");
  if (w <= 0.0) return;
  const double gamma_s = effect_constant(ctx.request, "capillary", "capillary_surface_tension");
  const double R = ctx.scenario.value("grain_radius_m", effect_constant(ctx.request, "capillary", "capillary_grain_radius_m"));
  const auto np = ctx.request.find("porosity");
  const double n = np != ctx.request.end() ? np->second : 0.4;
  const double Fb = 2.0 * kPi * R * gamma_s;
  const double sigma_t = (1.0 - n) / (kPi * n) * k * Fb / (4.0 * R * R);
  const double chi = (w / w_p) * std::exp(1.0 - w / w_p);
  ctx.base["cohesion_Pa"] += chi * sigma_t * std::tan(ctx.base.at("phi_deg") * kPi / 180.0);
}
}  // namespace

void register_capillary_effect() {
  Effect e;
  e.name = "capillary";
  e.description =
      "liquid-bridge (pendular) cohesion between balls from the volumetric water content; bridge "
      "volume shared among contacts, force law with rupture distance";
  e.citation =
      "Willett, Adans, Johnson & Seville (2000), Capillary bridges between two spherical bodies, "
      "Langmuir 16:9396-9405 (force law); Lian, Thornton & Adams (1993), rupture distance "
      "s_c = (1 + theta/2) V^(1/3); coarse graining: cohesive forces scale with the square of the size ratio, Thakur, Ooi & "
      "Ahmadian (2016), Powder Technology 293";
  EffectParameter p;
  p.name = "capillary_water";
  p.unit = "-";
  p.lower = 0.0;
  p.upper = 0.4;
  p.neutral = 0.0;
  p.fd_step = 0.005;
  p.meaning = "volumetric water content (fraction of the bulk volume)";
  e.parameters = {p};
  e.constants = {{"capillary_surface_tension", 0.072}, {"capillary_grain_radius_m", 2.5e-4}};
  e.covariates = {"depth_m", "normal_stress_Pa", "confining_Pa"};
  e.analytic_surrogate = capillary_surrogate;
  e.solver_part = "capillary";
  e.solver_parameters = {{"capillary_water", "water"},
                         {"capillary_surface_tension", "surface_tension"},
                         {"capillary_grain_radius_m", "grain_radius_m"}};
  register_effect(std::move(e));
}

}  // namespace tilth::calibration
