#pragma once
// Effect part `capillary` (block parameters `water`, `surface_tension`, `grain_radius_m`): liquid-bridge
// cohesion between balls from the volumetric water content.
//
// Force law (attractive, along the centre line), the closed-form fit of
//   C. D. Willett, M. J. Adams, S. A. Johnson, J. P. K. Seville, "Capillary bridges between two
//   spherical bodies", Langmuir 16 (2000) 9396-9405 (their simplified expression for small θ):
//   F = 2π R γ cos θ / (1 + 2.1 Ŝ + 10 Ŝ²),   Ŝ = (s/2) sqrt(R/V),
// with s the surface gap (s ≤ 0 counts as 0), V the bridge volume, γ the surface tension and,
// for unequal balls, the Derjaguin radius R = 2 R_a R_b/(R_a + R_b). At contact F = 2π R γ cos θ.
// Rupture distance (Lian, Thornton & Adams, J. Colloid Interface Sci. 161 (1993) 138-147):
//   s_rup = (1 + θ/2) V^{1/3}   (θ in radians).
// Hysteresis: a bridge forms when two balls touch, holds while s ≤ s_rup and is gone for good once
// s > s_rup (until the balls touch again); balls approaching from afar feel nothing.
// Bridge volume from the water content w (water volume per bulk volume): a ball of volume V_i
// occupies V_i/(1 − n) of bulk and carries w V_i/(1 − n) of water, shared equally by its Z
// bridges, so a bridge gets V = w (V_a + V_b)/((1 − n) Z) (n = specimen porosity, Z = its
// coordination number; total water = w × bulk volume when every ball has Z bridges).
// The neighbour list is widened by the largest rupture distance (interaction_range()).
// Coarse graining: a DEM ball stands for a parcel of real grains of radius r_g, far smaller (the
// paper's balls have R = 20 mm; a soil's capillary cohesion comes from its sand and silt grains).
// Scaling lengths by α = R/r_g leaves Ŝ unchanged and multiplies every cohesive force by α² (Thakur,
// Ooi & Ahmadian (2016), Scaling of discrete element model parameters for cohesionless and
// cohesive solid, Powder Technology 293: adhesive forces scale with the square of the particle
// size), so the bulk tensile strength of the packing, ∝ F/R², is the real grains' one: the coarse
// bridge force is α² × 2π r_g γ cos θ /(…) = α × the law above at the balls' own R. grain_radius
// 0 (or ≥ R) means the balls are the grains (α = 1).
#include "tilth/solver/contact_part.hpp"

namespace tilth::solver {

struct CapillaryParams {
  double water = 0.0;            // volumetric water content [-]
  double surface_tension = 0.072;  // [N/m] (water at ~20 °C)
  double contact_angle_rad = 0.0;  // θ (0: fully wetting)
  double porosity = 0.4;         // n of the specimen, for the water per ball
  double coordination = 6.0;     // Z, bridges per ball
  double grain_radius = 0.0;     // r_g of the real grains [m]; 0: the balls are the grains
};

class CapillaryBridge final : public ContactPart {
 public:
  explicit CapillaryBridge(CapillaryParams p);
  std::string name() const override { return "capillary"; }
  void attach(System& system) override;
  double interaction_range(const System& system) const override;
  void add_forces(System& system, ForceSink& sink) override;

  const CapillaryParams& params() const { return p_; }
  // The law, for tests and reports.
  double bridge_volume(double ra, double rb) const;
  double rupture_distance(double volume) const;
  double force(double ra, double rb, double gap) const;  // magnitude, 0 beyond rupture
  double coarse_grain_factor(double R) const;  // α = R/r_g (≥ 1) at Derjaguin radius R
  std::size_t bridges(const System& system) const;

 private:
  CapillaryParams p_;
  int off_ = 0;
};

}  // namespace tilth::solver
