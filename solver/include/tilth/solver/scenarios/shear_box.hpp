#pragma once
// Direct shear box (paper Table 1): two half boxes L x L x (2 x H/2) (200 x 200 x (2 x 40) mm), a
// servo top plate holding the normal stress σ_n, the lower half moved in +x at a constant rate.
//
// Procedure: specimen (cached, see specimen.hpp) grown in the whole box → test contact law (E_c,
// κ, μ) → consolidation under σ_n with local damping 0.8 until the plate stress is within 2% of σ_n
// for 200 steps (limit `consolidation_steps`, else an error: the servo cannot hold σ_n) → bonds
// installed (gap < install_gap x r_min), local damping off → shear to `max_displacement` with the
// plate still servoed. τ = (x force of the balls on the upper half's walls and plate) / L².
//
// Observables: peak τ (max of a 9-sample moving average) and residual τ (mean over the last 25% of
// the displacement). Standard errors: the peak's from the sample-to-sample fluctuation (std of raw
// − smoothed τ over the run, / 3 for the 9-sample average); the residual's from 4 batch means of
// its window. Both reflect the noise WITHIN one run only (one packing): they leave out the
// seed-to-seed (packing) noise, which is far larger (reduced box at 60 kPa: within-run peak SE
// 0.13 kPa, seeds 1 and 2 differ by 8.9 kPa). So do not use peak_shear_se as the error of a peak.
// For an honest error bar run several seeds: the static scenario files (static_scenario.hpp,
// "seeds": [...]) report the mean over seeds with the seed-to-seed SE.
// Quasi-static check: inertial number I = γ̇ d̄ sqrt(ρ/σ_n) with γ̇ = v / (10 d̄) (a shear band ten
// diameters thick), reported with quasi_static = I < kQuasiStaticInertialLimit (static_test.hpp).
//
// Fidelity: `paper` = 2016 balls (the paper's count; at 40% porosity they need r 5.156–6.961 mm
// with the paper's r_max/r_min = 1.35 — the paper's r 2.55–3.45 mm would need about 17 000
// balls), `reduced` = r 7.5–10.1 mm (658 balls). Physics, rates and displacements are the same.
#include <cstdint>
#include <string>
#include <vector>

#include "tilth/solver/scenarios/static_test.hpp"

namespace tilth::solver {

struct ShearBoxSpec : StaticTestSpec {
  double normal_stress = 50e3;        // σ_n [Pa]
  double shear_velocity = 0.1;        // m/s, lower half (inertial number ≈ 2.5e-3 at 50 kPa)
  double max_displacement = 0.03;     // m (the peak comes at 15–20 mm)

  // Table 1's defaults: E_c 2.2e6 Pa, κ 2, μ 0.6, porosity 0.40, bond default_bond(), a sample
  // every 20 steps.
  ShearBoxSpec();
  static BondModel default_bond();    // λ̄ 0.5, k̄n 2e6, k̄s 1e6 Pa/m, σ̄ 2e4, τ̄ 1e4 Pa
  void validate() const;              // std::invalid_argument "shear_box.<field>: ..."
};

struct ShearBoxResult {
  std::vector<double> displacement, shear_stress, normal_stress, dilation;  // samples
  double peak_shear = 0.0, peak_shear_se = 0.0, peak_displacement = 0.0;
  double residual_shear = 0.0, residual_shear_se = 0.0;
  double shear_stiffness = 0.0;       // secant τ/δ at half the peak [Pa/m]
  double inertial_number = 0.0;
  bool quasi_static = false;          // inertial_number < kQuasiStaticInertialLimit
  double bonds_broken_fraction = 0.0;
  std::size_t balls = 0, bonds = 0;
  std::int64_t steps = 0;
  double dt = 0.0, wall_s = 0.0;
  bool specimen_from_cache = false;
};

ShearBoxResult run_shear_box(const ShearBoxSpec& spec);

// Mohr–Coulomb line τ = c + σ tan φ through (σ_i, τ_i ± se_i) by weighted least squares.
struct MohrCoulombFit {
  double cohesion = 0.0, cohesion_se = 0.0;       // Pa
  double phi_deg = 0.0, phi_se_deg = 0.0;          // friction angle
  double slope = 0.0, slope_se = 0.0;
};
MohrCoulombFit fit_mohr_coulomb(const std::vector<double>& sigma, const std::vector<double>& tau,
                                const std::vector<double>& tau_se);

}  // namespace tilth::solver
