#pragma once
// Closed-form stand-ins for the three DEM scenarios, with the DEM's parameter and observable
// names, so the reproduction pipeline (plans, stages, ties, diagnosis, refit, report) can be run
// and tested in seconds. They are NOT the DEM and are never used to make claims about the paper:
// a plan that uses them says so in its name, and their data sets say so in their provenance.
//
// Shared soil law (bonded, Mohr–Coulomb-like): cohesion c = 0.3·pb_tau + 0.05·pb_sigma,
// friction tan φ = 0.8·mu + 0.12.
//   standin.shear_box   scenario normal_stress_Pa → peak_shear_Pa = c + σn tan φ,
//                       residual_shear_Pa = σn tan φ; series shear_stress_Pa(displacement_m) =
//                       τp tanh(x G/τp), G = E_c / (0.05 m), x over 0..10 mm (101 samples).
//   standin.triaxial    scenario confining_Pa → peak_deviator_Pa = 2(c cos φ + σ3 sin φ)/(1 − sin φ),
//                       young_modulus_Pa = 0.5 E_c (σ3 / 1e5 Pa)^0.2, poisson_ratio 0.28;
//                       series deviator_Pa(axial_strain) = q_p tanh(E ε/q_p), ε over 0..5%.
//   standin.soil_bin    scenario speed_m_s, depth_m, tool_width_m, rake_deg (+ ball_radius_m for
//                       the damping surrogate) → draft_N, vertical_N of analytic.draft_effects
//                       (PHYSICS §6 + the registered effects' surrogates) at phi_deg = φ,
//                       delta_deg = ⅔ φ, cohesion_Pa = c, adhesion_Pa = 0.1 c, gamma_kg_m3 =
//                       scenario bulk_density_kg_m3 (1850), times (E_c / 0.55e6 Pa)^0.2.
// All are deterministic (std_error 0).
namespace tilth::calibration {

// Registers standin.shear_box, standin.triaxial, standin.soil_bin (and analytic.draft_effects,
// which the soil bin stand-in calls). Idempotent.
void register_standin_simulators();

// Everything the reproduction may drive: the built-in simulators, the effects' analytic model and
// the stand-ins. The CLI and the tests call this.
void register_reproduce_simulators();

}  // namespace tilth::calibration
