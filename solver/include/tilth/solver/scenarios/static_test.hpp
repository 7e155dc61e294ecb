#pragma once
// What the direct shear box and the triaxial test share: the soil's physical parameters, the
// specimen method, the test control common to both, and the quasi-static criterion.
#include <cstdint>
#include <string>

#include "tilth/solver/bond.hpp"

namespace tilth::solver {

// Quasi-static criterion of the static tests: inertial number I = γ̇ d̄ sqrt(ρ/σ) below this.
// 1e-2 is the upper end of the quasi-static regime (GDR MiDi 2004: rate-independent friction for
// I ≲ 1e-2; 1e-3 is the strict end). Checked in the tests by halving the rate as well: the shear
// box's peak moves by less than 10% (tests/solver/test_shear_box_trends.cpp).
inline constexpr double kQuasiStaticInertialLimit = 1e-2;

struct StaticTestSpec {
  std::string fidelity = "reduced";   // "reduced" or "paper"
  // Physical parameters (NAMES.md); the defaults are set by each test from its table.
  double E_c = 1e6, kappa = 2.0, mu = 0.6, porosity = 0.4;
  double density = 0.0;               // ball density; 0 = 1850 / (1 − porosity) (the tables' bulk 1850)
  bool bonded = true;
  BondModel bond;
  double damping_c0 = 0.0, damping_c1 = 0.0;  // damping_line effect at the test speed (contacts + bonds)
  // Ball–ball effects of the registry (as in the soil bin, NAMES.md): rolling_resistance and
  // capillary. There is no tool here, so tool_friction has nothing to act on.
  double rolling_mu_r = 0.0;
  double capillary_water = 0.0, capillary_surface_tension = 0.072;
  double capillary_grain_radius = 2.5e-4;  // real grains behind a ball (coarse graining; capillary.hpp)
  // Specimen: "grow" (radius growth to the target porosity) or "pour" (poured and settled under
  // gravity, then closed by the lid): see specimen.hpp.
  std::string specimen_method = "grow";
  std::int64_t consolidation_steps = 40000;
  std::int64_t sample_every = 10;
  std::uint64_t seed = 1;
  int threads = 1;
  std::string cache_dir;              // specimen cache (empty: none)
  bool keep_series = true;

  // A bond with stiffness per area k̄n, k̄s [Pa/m], strengths σ̄, τ̄ [Pa] and radius multiplier λ̄.
  static BondModel per_area_bond(double kn, double ks, double sigma_c, double tau_c, double lambda);
  // The checks common to both tests; throws std::invalid_argument "<prefix>.<field>: ...".
  void validate_common(const std::string& prefix) const;
  // Ball density used by the test (the given one, or from the bulk density and porosity).
  double ball_density() const { return density > 0.0 ? density : 1850.0 / (1.0 - porosity); }
};

}  // namespace tilth::solver
