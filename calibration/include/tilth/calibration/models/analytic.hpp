#pragma once
// Fast analytic models for first guesses and for testing the engine quickly.
//
// analytic.draft — Reece/McKyes universal earthmoving equation (PHYSICS.md §6), horizontal draft
//   H = F sin(α+δ) + c_a d w cot α, F minimised over the failure-plane angle β.
//   parameters: phi_deg, delta_deg, cohesion_Pa, adhesion_Pa, gamma_kg_m3, surcharge_Pa
//               (all but phi_deg and gamma_kg_m3 default to 0)
//   scenario:   depth_m, speed_m_s (covariates), tool_width_m (default 0.228), rake_deg (default 25)
//   observables: draft_N (std_error 0: deterministic), vertical_N (= F cos(α+δ) − c_a d w)
// analytic.shear — Mohr–Coulomb shear box: peak τ = c + σ tan φ; also a series
//   τ(x) = τ_peak tanh(x / x0) over displacement x (scenario "x0_m", default 0.002 m; samples
//   "displacement_max_m" default 0.01 m, 101 samples).
//   parameters: cohesion_Pa, phi_deg; scenario: normal_stress_Pa
//   observables: peak_shear_Pa; series: displacement_m, shear_stress_Pa
#include "tilth/calibration/simulation.hpp"

namespace tilth::calibration {

struct DraftInputs {
  double phi_deg = 30, delta_deg = 0, cohesion_Pa = 0, adhesion_Pa = 0, gamma_kg_m3 = 1600,
         surcharge_Pa = 0;
  double depth_m = 0.25, speed_m_s = 0, width_m = 0.228, rake_deg = 25;
};
struct DraftOutputs {
  double draft_N = 0, vertical_N = 0, beta_rad = 0, F_N = 0;
};
// Throws std::invalid_argument on inputs outside the model's domain (φ ≤ 0, d ≤ 0, ...).
DraftOutputs universal_earthmoving_draft(const DraftInputs& in);

SimulationResult run_analytic_draft(const SimulationRequest& req, int threads);
SimulationResult run_analytic_shear(const SimulationRequest& req, int threads);

// Registers "analytic.draft" and "analytic.shear".
void register_analytic_simulators();

}  // namespace tilth::calibration
