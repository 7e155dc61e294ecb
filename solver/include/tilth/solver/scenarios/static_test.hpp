#pragma once
// What the direct shear box and the triaxial test share: the soil's physical parameters, the
// specimen method, the test control common to both, and the quasi-static criterion.
#include <cstdint>
#include <string>

#include "tilth/solver/bond.hpp"
#include "tilth/solver/effect_parts.hpp"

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
  // Effect parts by name (effect_parts.hpp): those that act in a static test (no tool). A dashpot
  // part acts at the test speed, in contacts and bonds.
  EffectBlocks effects;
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
  // `prefix` is the test's kind ("shear_box", "triaxial"), against which the effects are checked.
  void validate_common(const std::string& prefix) const;
  // Ball density used by the test (the given one, or from the bulk density and porosity).
  double ball_density() const { return density > 0.0 ? density : 1850.0 / (1.0 - porosity); }
};

}  // namespace tilth::solver
