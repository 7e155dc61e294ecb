// dem.triaxial: the solver's triaxial test as a simulator (see models/dem_static.hpp).
#include <chrono>

#include "dem_static_params.hpp"
#include "tilth/calibration/models/dem_static.hpp"
#include "tilth/solver/scenarios/triaxial.hpp"
#include "tilth/solver/version.hpp"

namespace tilth::calibration {

SimulationResult run_dem_triaxial(const SimulationRequest& r, int threads) {
  const std::string sim = "dem.triaxial";
  SimulationResult out;
  out.solver_version = solver::version();
  const auto t0 = std::chrono::steady_clock::now();
  try {
    detail::check_parameter_names(r, sim);
    solver::TriaxialSpec s;
    s.confining = detail::scenario_number(r, sim, "confining_Pa", 0.0, true);
    s.fidelity = detail::scenario_string(r, sim, "fidelity", "reduced");
    s.strain_rate = detail::scenario_number(r, sim, "strain_rate_1_s", s.strain_rate);
    s.max_axial_strain = detail::scenario_number(r, sim, "max_axial_strain", s.max_axial_strain);
    s.bonded = detail::scenario_bool(r, sim, "bonded", true);
    s.cache_dir = detail::specimen_cache_dir(r, sim);
    s.E_c = detail::param(r, "E_c", s.E_c);
    s.kappa = detail::param(r, "kappa", s.kappa);
    s.mu = detail::param(r, "mu", s.mu);
    s.porosity = detail::param(r, "porosity", s.porosity);
    s.density = detail::param(r, "density", s.density);
    s.damping_c0 = detail::param(r, "damping_c0", 0.0);
    s.damping_c1 = detail::param(r, "damping_c1", 0.0);
    detail::read_bond(r, s.bond);
    s.seed = r.seed;
    s.threads = threads < 1 ? 1 : threads;
    const solver::TriaxialResult res = solver::run_triaxial(s);
    out.observables["peak_deviator_Pa"] = {res.peak_deviator, res.peak_deviator_se};
    out.observables["young_modulus_Pa"] = {res.young_modulus, 0.0};
    out.observables["poisson_ratio"] = {res.poisson_ratio, 0.0};
    out.observables["bonds_broken_fraction"] = {res.bonds_broken_fraction, 0.0};
    out.observables["inertial_number"] = {res.inertial_number, 0.0};
    out.series["axial_strain"] = res.axial_strain;
    out.series["deviator_Pa"] = res.deviator;
    out.series["volumetric_strain"] = res.volumetric_strain;
    out.ok = true;
  } catch (const std::exception& e) {
    out.ok = false;
    out.error = e.what();
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace tilth::calibration
