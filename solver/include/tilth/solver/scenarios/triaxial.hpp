#pragma once
// Triaxial test (paper Table 2, static column): a rectangular sample W x W x H between six servo
// walls (planes), z axial, gravity off during the test. Specimen (cached) grown to the target porosity → test contact law →
// isotropic consolidation to σ3 (all six walls servoed, local damping 0.8, until every wall is
// within 2% of σ3 for 200 steps; else an error) → bonds installed, local damping off → axial
// loading: top and bottom walls approach at ε̇ H / 2 each while the four lateral walls hold σ3.
//
// Records deviator q = σ_axial − mean lateral stress, axial strain ε_a = 1 − H/H0 and volumetric
// strain ε_v = 1 − V/V0 (compression positive). Observables: peak q (9-sample moving average,
// standard error as for the shear box: within one run only, see shear_box.hpp), Young modulus E50 = q/ε_a where q first reaches half the
// peak, Poisson ratio ν = (ε_a − ε_v) / (2 ε_a) at that point (lateral over axial strain).
//
// Fidelity: `paper` = 0.4 x 0.4 x 0.8 m, r 20–26 mm (≈1550 balls at 37.36%: the paper's 1632
// balls at this porosity would need r ≈ 19.6–25.5 mm); `reduced` = 0.25 x 0.25 x 0.5 m with the
// same radii (≈380 balls). The strain rate (0.2 /s, inertial number ≈ 2e-3) and the final axial
// strain (20%; the peak comes at 10–15%) are the same at both fidelities.
#include <cstdint>
#include <string>
#include <vector>

#include "tilth/solver/scenarios/static_test.hpp"

namespace tilth::solver {

struct TriaxialSpec : StaticTestSpec {
  double confining = 48698.0;          // σ3 [Pa]
  double strain_rate = 0.2;            // 1/s
  double max_axial_strain = 0.2;

  // Table 2's static defaults: E_c 1e6 Pa, κ 2, μ 0.6, porosity 0.3736, bond default_bond(), a
  // sample every 10 steps.
  TriaxialSpec();
  static BondModel default_bond();     // λ̄ 1, k̄n 5e6, k̄s 2.5e6 Pa/m, σ̄ 2e4, τ̄ 1e4 Pa
  void validate() const;               // std::invalid_argument "triaxial.<field>: ..."
};

struct TriaxialResult {
  std::vector<double> axial_strain, deviator, volumetric_strain, lateral_stress;
  double peak_deviator = 0.0, peak_deviator_se = 0.0, peak_strain = 0.0;
  double young_modulus = 0.0, poisson_ratio = 0.0;
  double inertial_number = 0.0, bonds_broken_fraction = 0.0;
  bool quasi_static = false;           // inertial_number < kQuasiStaticInertialLimit
  std::size_t balls = 0, bonds = 0;
  std::int64_t steps = 0;
  double dt = 0.0, wall_s = 0.0;
  bool specimen_from_cache = false;
};

TriaxialResult run_triaxial(const TriaxialSpec& spec);

}  // namespace tilth::solver
