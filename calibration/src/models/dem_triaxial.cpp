// dem.triaxial: the solver's triaxial test as a simulator (see models/dem_static.hpp).
#include <functional>

#include "dem_static_params.hpp"
#include "tilth/calibration/models/dem_static.hpp"
#include "tilth/solver/scenarios/triaxial.hpp"

namespace tilth::calibration {

namespace detail {
// Defined in dem_shear_box.cpp: what dem.shear_box and dem.triaxial share.
SimulationResult run_static_simulation(const SimulationRequest& r, const std::string& sim, int threads,
                                       solver::StaticTestSpec& spec, const std::function<void(SimulationResult&)>& run);
}  // namespace detail

SimulationResult run_dem_triaxial(const SimulationRequest& r, int threads) {
  const std::string sim = "dem.triaxial";
  solver::TriaxialSpec s;
  return detail::run_static_simulation(r, sim, threads, s, [&](SimulationResult& out) {
    s.confining = detail::scenario_number(r, sim, "confining_Pa", 0.0, true);
    s.strain_rate = detail::scenario_number(r, sim, "strain_rate_1_s", s.strain_rate);
    s.max_axial_strain = detail::scenario_number(r, sim, "max_axial_strain", s.max_axial_strain);
    const solver::TriaxialResult res = solver::run_triaxial(s);
    out.observables["peak_deviator_Pa"] = {res.peak_deviator, res.peak_deviator_se};
    out.observables["young_modulus_Pa"] = {res.young_modulus, 0.0};
    out.observables["poisson_ratio"] = {res.poisson_ratio, 0.0};
    out.observables["bonds_broken_fraction"] = {res.bonds_broken_fraction, 0.0};
    out.observables["inertial_number"] = {res.inertial_number, 0.0};
    out.series["axial_strain"] = res.axial_strain;
    out.series["deviator_Pa"] = res.deviator;
    out.series["volumetric_strain"] = res.volumetric_strain;
  });
}

}  // namespace tilth::calibration
