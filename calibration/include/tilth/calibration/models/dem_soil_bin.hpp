#pragma once
// dem.soil_bin — the DEM soil bin (tilth::solver::run_soil_bin) as a calibration simulator.
//
// scenario (request.scenario; other keys are ignored): "fidelity" ("reduced" default | "paper"),
//   "speed_m_s", "depth_m" (covariates), and optionally the soil-bin file sections "bin", "tool",
//   "packing", "numerics", "soil", "contact" (fixed values; a parameter of the same name wins),
//   "effects" (fixed effect blocks; a request that sets an effect's parameters wins), "bonds":
//   {"enabled"}, and "cache_dir" (settled specimens; default $TILTH_SPECIMEN_CACHE or
//   <tmp>/tilth-soil-bin-specimens). The user's own bin: docs/solver.md, "Soil bin".
// parameters (NAMES.md; absent = the fidelity default / effect off): E_c, kn, ks, kappa, mu, porosity,
//   density, pb_kn, pb_ks, pb_sigma, pb_tau, pb_lambda (any pb_* turns bonds on unless the scenario
//   says "bonds": {"enabled": false}), and every registered effect's parameters and constants:
//   each effect with a solver part that acts in the soil bin becomes its "effects" block
//   (models/dem_effect_blocks.hpp), absent parameters at the part's neutral value (so the
//   scenario's default damping line is off unless the request sets it).
// seed: fixes the packing (common random numbers).
// observables (value ± standard error): draft_N, vertical_N (steady-state window, 10 batch means;
//   vertical positive downward), porosity, coordination_number, sliding_fraction (4 measurement
//   spheres when the tool passes them; mean ± sd/2), fill_height_m (the settled surface above the
//   floor, median column top, before the cut; exact), bonds_broken_fraction (bonds on; exact),
//   bonds_broken_in_path_fraction / bonds_broken_outside_path_fraction (the same split by whether
//   the bond lay in the slab the tool sweeps);
//   series: t_s, tip_x_m, draft_N, vertical_N.
// A run whose draft never becomes steady returns ok = false with the reason (and still carries
//   the sphere observables).
// Specimen cache: the settled packing depends only on seed, fidelity sizes (bin, radii), packing
//   (and a pour's count), porosity, density, E_c or kn/ks, kappa, mu, tension_cutoff and the thread
//   count. Everything else — bonds (installed after settling), speed, depth, tool and every effect
//   (effects act only during the cut) — reuses the cached specimen.
#include "tilth/calibration/simulation.hpp"

namespace tilth::calibration {

SimulationResult run_dem_soil_bin(const SimulationRequest& req, int threads);
// The pre-run check (register_scenario_check): the spec a run would build, validated and its tool
// pose checked against the bin; no DEM step. Throws "<source>: <field>: <what was expected>".
void check_dem_soil_bin_scenario(const SimulationRequest& req, const std::string& source);
// Registers "dem.soil_bin" and its scenario check.
void register_dem_soil_bin_simulators();

}  // namespace tilth::calibration
