#pragma once
// DEM static tests as simulators (solver/include/tilth/solver/scenarios/{shear_box,triaxial}.hpp).
//
// dem.shear_box — direct shear box at one normal stress.
//   scenario: normal_stress_Pa (covariate, required), fidelity ("reduced" | "paper", default
//             reduced), optional shear_velocity_m_s, max_displacement_m, bonded (default true),
//             cache_dir (specimen cache; default $TILTH_SPECIMEN_CACHE, else <tmp>/tilth-specimens)
//   observables: peak_shear_Pa, residual_shear_Pa (standard errors: see shear_box.hpp),
//             shear_stiffness_Pa_m, peak_displacement_m, bonds_broken_fraction, inertial_number
//   series: displacement_m, shear_stress_Pa
// dem.triaxial — triaxial test at one confining stress.
//   scenario: confining_Pa (covariate, required), fidelity, optional strain_rate_1_s,
//             max_axial_strain, bonded, cache_dir
//   observables: peak_deviator_Pa, young_modulus_Pa, poisson_ratio, bonds_broken_fraction,
//             inertial_number; series: axial_strain, deviator_Pa, volumetric_strain
//
// Parameters (NAMES.md; absent = the paper's Table 1 / Table 2 value): E_c, kappa, mu, pb_sigma,
// pb_tau, pb_lambda, pb_kn, pb_ks, porosity, density, and every registered effect's parameters
// and constants: an effect whose solver part acts in the test (Effect::solver_part,
// Effect::dem_scenarios) is passed on as its block (models/dem_effect_blocks.hpp); the others are
// accepted and change nothing (e.g. the tool's: the static tests have no tool). Any other name is
// an error naming it.
//
// Common random numbers: the request seed fixes the packing. The settled specimen depends only on
// the geometry, radii, porosity, density and seed — it is generated with the Table's E_c, not the
// fitted one, and frictionless — so it is reused from the cache across changes of E_c, kappa, mu,
// the bond parameters and damping. Stiffness does change a settled packing in principle (overlaps
// of ~1% of a radius under self-weight); that small dependence is given up for common random
// numbers, and the test's own consolidation re-equilibrates the packing with the fitted E_c.
#include "tilth/calibration/simulation.hpp"

namespace tilth::calibration {

SimulationResult run_dem_shear_box(const SimulationRequest& req, int threads);
SimulationResult run_dem_triaxial(const SimulationRequest& req, int threads);
// Registers "dem.shear_box" and "dem.triaxial".
void register_dem_static_simulators();

}  // namespace tilth::calibration
