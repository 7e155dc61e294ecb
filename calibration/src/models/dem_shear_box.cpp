// dem.shear_box: the solver's direct shear box as a simulator (see models/dem_static.hpp), and the
// part it shares with dem.triaxial (run_static_simulation, also declared in dem_triaxial.cpp).
#include <chrono>
#include <functional>

#include "dem_effect_blocks.hpp"
#include "dem_static_params.hpp"
#include "tilth/calibration/models/dem_static.hpp"
#include "tilth/solver/scenarios/shear_box.hpp"
#include "tilth/solver/version.hpp"

namespace tilth::calibration {

namespace detail {

// Checks the parameter names, reads what both tests share (fidelity, bonded, specimen cache, the
// NAMES.md parameters, seed, threads) into `spec`, then calls `run` for the test's own scenario
// fields, the run and its observables. Any error becomes ok = false with its message; the wall
// time covers everything.
SimulationResult run_static_simulation(const SimulationRequest& r, const std::string& sim, int threads,
                                       solver::StaticTestSpec& spec, const std::function<void(SimulationResult&)>& run) {
  SimulationResult out;
  out.solver_version = solver::version();
  const auto t0 = std::chrono::steady_clock::now();
  try {
    check_parameter_names(r, sim);
    spec.fidelity = scenario_string(r, sim, "fidelity", "reduced");
    spec.bonded = scenario_bool(r, sim, "bonded", true);
    spec.cache_dir = specimen_cache_dir(r, sim);
    spec.E_c = param(r, "E_c", spec.E_c);
    spec.kappa = param(r, "kappa", spec.kappa);
    spec.mu = param(r, "mu", spec.mu);
    spec.porosity = param(r, "porosity", spec.porosity);
    spec.density = param(r, "density", spec.density);
    // The effects that act here (an effect whose part cannot, e.g. the tool's, is accepted and
    // changes nothing: the test has nothing for it to act on).
    spec.effects = dem_effect_blocks(r, sim, sim.substr(sim.find('.') + 1));
    read_bond(r, spec.bond);
    spec.seed = r.seed;
    spec.threads = threads < 1 ? 1 : threads;
    run(out);
    out.ok = true;
  } catch (const std::exception& e) {
    out.ok = false;
    out.error = e.what();
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace detail

SimulationResult run_dem_shear_box(const SimulationRequest& r, int threads) {
  const std::string sim = "dem.shear_box";
  solver::ShearBoxSpec s;
  return detail::run_static_simulation(r, sim, threads, s, [&](SimulationResult& out) {
    s.normal_stress = detail::scenario_number(r, sim, "normal_stress_Pa", 0.0, true);
    s.shear_velocity = detail::scenario_number(r, sim, "shear_velocity_m_s", s.shear_velocity);
    s.max_displacement = detail::scenario_number(r, sim, "max_displacement_m", s.max_displacement);
    const solver::ShearBoxResult res = solver::run_shear_box(s);
    out.observables["peak_shear_Pa"] = {res.peak_shear, res.peak_shear_se};
    out.observables["residual_shear_Pa"] = {res.residual_shear, res.residual_shear_se};
    out.observables["shear_stiffness_Pa_m"] = {res.shear_stiffness, 0.0};
    out.observables["peak_displacement_m"] = {res.peak_displacement, 0.0};
    out.observables["bonds_broken_fraction"] = {res.bonds_broken_fraction, 0.0};
    out.observables["inertial_number"] = {res.inertial_number, 0.0};
    out.series["displacement_m"] = res.displacement;
    out.series["shear_stress_Pa"] = res.shear_stress;
  });
}

void register_dem_static_simulators() {
  register_simulator("dem.shear_box", run_dem_shear_box);
  register_simulator("dem.triaxial", run_dem_triaxial);
}

}  // namespace tilth::calibration
