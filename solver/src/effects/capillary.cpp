// Capillary bridges: Willett et al. (2000) force, Lian et al. (1993) rupture (see the header).
#include "tilth/solver/effects/capillary.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "tilth/solver/effect_parts.hpp"
#include "tilth/solver/system.hpp"

namespace tilth::solver {

CapillaryBridge::CapillaryBridge(CapillaryParams p) : p_(p) {
  if (!(p_.water >= 0.0 && p_.water < 1.0)) throw std::invalid_argument("capillary water: must be in [0, 1) (got " + std::to_string(p_.water) + ")");
  if (!(p_.surface_tension > 0.0)) throw std::invalid_argument("capillary surface_tension: must be > 0 N/m");
  if (!(p_.contact_angle_rad >= 0.0 && p_.contact_angle_rad < kPi / 2)) throw std::invalid_argument("capillary contact angle: must be in [0, pi/2)");
  if (!(p_.porosity > 0.0 && p_.porosity < 1.0)) throw std::invalid_argument("capillary porosity: must be in (0, 1)");
  if (!(p_.coordination > 0.0)) throw std::invalid_argument("capillary coordination: must be > 0");
  if (!(p_.grain_radius >= 0.0)) throw std::invalid_argument("capillary grain_radius_m: must be >= 0 m (0: the balls are the grains)");
}

void CapillaryBridge::attach(System& system) { off_ = system.pairs().add_field("capillary_bridge", 1, /*odd=*/false); }

double CapillaryBridge::bridge_volume(double ra, double rb) const {
  const double v = 4.0 / 3.0 * kPi * (ra * ra * ra + rb * rb * rb);
  return p_.water * v / ((1.0 - p_.porosity) * p_.coordination);
}

double CapillaryBridge::rupture_distance(double volume) const {
  return (1.0 + 0.5 * p_.contact_angle_rad) * std::cbrt(volume);
}

double CapillaryBridge::force(double ra, double rb, double gap) const {
  const double V = bridge_volume(ra, rb);
  if (!(V > 0.0) || gap > rupture_distance(V)) return 0.0;
  const double R = 2.0 * ra * rb / (ra + rb);
  const double s = std::max(gap, 0.0);
  const double sh = 0.5 * s * std::sqrt(R / V);
  return coarse_grain_factor(R) * 2.0 * kPi * R * p_.surface_tension * std::cos(p_.contact_angle_rad) / (1.0 + 2.1 * sh + 10.0 * sh * sh);
}

double CapillaryBridge::coarse_grain_factor(double R) const {
  return p_.grain_radius > 0.0 ? std::max(1.0, R / p_.grain_radius) : 1.0;
}

double CapillaryBridge::interaction_range(const System& system) const {
  if (!(p_.water > 0.0)) return 0.0;
  double rmax = 0.0;
  for (double r : system.balls.r) rmax = std::max(rmax, r);
  return rupture_distance(bridge_volume(rmax, rmax));
}

std::size_t CapillaryBridge::bridges(const System& system) const {
  std::size_t n = 0;
  const PairList& P = system.pairs();
  for (std::size_t p = 0; p < P.size(); ++p) n += P.extra_of(p)[off_] != 0.0;
  return n;
}

void CapillaryBridge::add_forces(System& sys, ForceSink& sink) {
  if (!(p_.water > 0.0)) return;
  PairList& P = sys.pairs();
  const Balls& B = sys.balls;
  const int off = off_;
  sys.parallel_for_pairs([&](int tid, std::size_t p) {
    double* bridge = P.extra_of(p) + off;
    const std::uint32_t a = P.a[p], b = P.b[p];
    const Vec3 d = B.x[b] - B.x[a];
    const double dist = d.norm();
    const double gap = dist - B.r[a] - B.r[b];
    if (gap < 0.0) *bridge = 1.0;  // forms on contact
    if (*bridge == 0.0) return;
    const double F = force(B.r[a], B.r[b], gap);
    if (F == 0.0) {  // beyond rupture: gone until the balls touch again
      *bridge = 0.0;
      P.flags[p] &= static_cast<std::uint8_t>(~pair_flag::kPartState);
      return;
    }
    P.flags[p] |= pair_flag::kPartState;
    const Vec3 Fb = (-F / dist) * d;  // pulls b towards a
    sink.add_force(tid, b, Fb);
    sink.add_force(tid, a, -Fb);
  });
}

namespace {
// The effect part: adds the CapillaryBridge ContactPart when water > 0, with the specimen's porosity.
class CapillaryEffect final : public EffectPart {
 public:
  explicit CapillaryEffect(CapillaryParams p) : p_(p) {}
  void add_contact_parts(System& system, const EffectSite& site) const override {
    if (!(p_.water > 0.0)) return;
    CapillaryParams p = p_;
    p.porosity = site.porosity;
    system.add_part(std::make_unique<CapillaryBridge>(p));
  }

 private:
  CapillaryParams p_;
};
}  // namespace

void register_capillary_part() {
  EffectPartType t;
  t.name = "capillary";
  t.description = "liquid-bridge cohesion between balls from the volumetric water content (Willett et al. 2000)";
  // Water below 0.45: at most the pore volume of the packings the scenarios make (porosity < 0.45).
  t.parameters = {{"water", "-", 0.0, 0.45, 0.0, "volumetric water content (water volume per bulk volume)"},
                  {"surface_tension", "N/m", 1e-4, 1.0, 0.072, "surface tension of the liquid (water at ~20 C: 0.072)"},
                  {"grain_radius_m", "m", 0.0, 0.1, 2.5e-4, "radius of the real grains behind a ball (0: the balls are the grains)"}};
  t.acts_in = {"soil_bin", "shear_box", "triaxial", "generic"};
  t.make = [](const EffectValues& v) {
    CapillaryParams p;
    p.water = v.at("water");
    p.surface_tension = v.at("surface_tension");
    p.grain_radius = v.at("grain_radius_m");
    return std::make_unique<CapillaryEffect>(p);
  };
  register_effect_part(std::move(t));
}

}  // namespace tilth::solver
