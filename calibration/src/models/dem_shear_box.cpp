// dem.shear_box: the solver's direct shear box as a simulator (see models/dem_static.hpp).
#include <chrono>

#include "dem_static_params.hpp"
#include "tilth/calibration/models/dem_static.hpp"
#include "tilth/solver/scenarios/shear_box.hpp"
#include "tilth/solver/version.hpp"

namespace tilth::calibration {

SimulationResult run_dem_shear_box(const SimulationRequest& r, int threads) {
  const std::string sim = "dem.shear_box";
  SimulationResult out;
  out.solver_version = solver::version();
  const auto t0 = std::chrono::steady_clock::now();
  try {
    detail::check_parameter_names(r, sim);
    solver::ShearBoxSpec s;
    s.normal_stress = detail::scenario_number(r, sim, "normal_stress_Pa", 0.0, true);
    s.fidelity = detail::scenario_string(r, sim, "fidelity", "reduced");
    s.shear_velocity = detail::scenario_number(r, sim, "shear_velocity_m_s", s.shear_velocity);
    s.max_displacement = detail::scenario_number(r, sim, "max_displacement_m", s.max_displacement);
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
    const solver::ShearBoxResult res = solver::run_shear_box(s);
    out.observables["peak_shear_Pa"] = {res.peak_shear, res.peak_shear_se};
    out.observables["residual_shear_Pa"] = {res.residual_shear, res.residual_shear_se};
    out.observables["shear_stiffness_Pa_m"] = {res.shear_stiffness, 0.0};
    out.observables["peak_displacement_m"] = {res.peak_displacement, 0.0};
    out.observables["bonds_broken_fraction"] = {res.bonds_broken_fraction, 0.0};
    out.observables["inertial_number"] = {res.inertial_number, 0.0};
    out.series["displacement_m"] = res.displacement;
    out.series["shear_stress_Pa"] = res.shear_stress;
    out.ok = true;
  } catch (const std::exception& e) {
    out.ok = false;
    out.error = e.what();
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

void register_dem_static_simulators() {
  register_simulator("dem.shear_box", run_dem_shear_box);
  register_simulator("dem.triaxial", run_dem_triaxial);
}

}  // namespace tilth::calibration
