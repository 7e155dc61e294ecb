// Closed-form stand-ins for dem.shear_box, dem.triaxial and dem.soil_bin (see standin.hpp).
#include "tilth/calibration/reproduce/standin.hpp"

#include <cmath>
#include <stdexcept>

#include "tilth/calibration/builtin_simulators.hpp"
#include "tilth/calibration/effects/analytic_surrogate.hpp"
#include "tilth/calibration/simulation.hpp"

namespace tilth::calibration {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr char kVersion[] = "standin-1";

double param(const SimulationRequest& r, const char* name) {
  const auto it = r.parameters.find(name);
  if (it == r.parameters.end()) throw std::invalid_argument(std::string("stand-in needs parameter '") + name + "'");
  if (!std::isfinite(it->second)) throw std::invalid_argument(std::string("parameter '") + name + "' is not finite");
  return it->second;
}
double scenario_number(const SimulationRequest& r, const char* key, double fallback) {
  if (!r.scenario.contains(key)) return fallback;
  if (!r.scenario.at(key).is_number()) throw std::invalid_argument(std::string("scenario field '") + key + "' must be a number");
  return r.scenario.at(key).get<double>();
}

struct Soil {
  double c = 0, tan_phi = 0, phi = 0;
};
Soil soil(const SimulationRequest& r) {
  Soil s;
  const double tau = param(r, "pb_tau"), mu = param(r, "mu");
  const auto sig = r.parameters.find("pb_sigma");
  const double sigma = sig == r.parameters.end() ? 2.0 * tau : sig->second;
  if (tau < 0 || sigma < 0 || mu <= 0) throw std::invalid_argument("stand-in needs pb_tau, pb_sigma >= 0 and mu > 0");
  s.c = 0.3 * tau + 0.05 * sigma;
  s.tan_phi = 0.8 * mu + 0.12;
  s.phi = std::atan(s.tan_phi);
  return s;
}

template <class F>
SimulationResult guarded(const SimulationRequest& req, F&& body) {
  SimulationResult res;
  res.solver_version = kVersion;
  try {
    body(res);
    res.ok = true;
  } catch (const std::exception& e) {
    res.ok = false;
    res.error = e.what();
    res.observables.clear();
  }
  (void)req;
  return res;
}

std::vector<double> linspace(double a, double b, int n) {
  std::vector<double> x(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) x[static_cast<std::size_t>(i)] = a + (b - a) * i / (n - 1);
  return x;
}

SimulationResult shear_box(const SimulationRequest& req, int) {
  return guarded(req, [&](SimulationResult& res) {
    const Soil s = soil(req);
    const double sn = scenario_number(req, "normal_stress_Pa", NAN);
    if (!(sn >= 0)) throw std::invalid_argument("standin.shear_box needs scenario normal_stress_Pa >= 0");
    const double peak = s.c + sn * s.tan_phi;
    res.observables["peak_shear_Pa"] = {peak, 0.0};
    res.observables["residual_shear_Pa"] = {sn * s.tan_phi, 0.0};
    const double G = param(req, "E_c") / 0.05;
    auto x = linspace(0.0, 0.01, 101);
    std::vector<double> tau(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) tau[i] = peak * std::tanh(x[i] * G / peak);
    res.series["displacement_m"] = x;
    res.series["shear_stress_Pa"] = tau;
  });
}

SimulationResult triaxial(const SimulationRequest& req, int) {
  return guarded(req, [&](SimulationResult& res) {
    const Soil s = soil(req);
    const double s3 = scenario_number(req, "confining_Pa", NAN);
    if (!(s3 > 0)) throw std::invalid_argument("standin.triaxial needs scenario confining_Pa > 0");
    const double sp = std::sin(s.phi);
    const double qp = 2.0 * (s.c * std::cos(s.phi) + s3 * sp) / (1.0 - sp);
    const double E = 0.5 * param(req, "E_c") * std::pow(s3 / 1e5, 0.2);
    res.observables["peak_deviator_Pa"] = {qp, 0.0};
    res.observables["young_modulus_Pa"] = {E, 0.0};
    res.observables["poisson_ratio"] = {0.28, 0.0};
    auto e = linspace(0.0, 0.05, 101);
    std::vector<double> q(e.size());
    for (std::size_t i = 0; i < e.size(); ++i) q[i] = qp * std::tanh(E * e[i] / qp);
    res.series["axial_strain"] = e;
    res.series["deviator_Pa"] = q;
  });
}

SimulationResult soil_bin(const SimulationRequest& req, int threads) {
  return guarded(req, [&](SimulationResult& res) {
    const Soil s = soil(req);
    SimulationRequest a = req;
    a.simulator = "analytic.draft_effects";
    const double phi_deg = s.phi * 180.0 / kPi;
    a.parameters["phi_deg"] = phi_deg;
    a.parameters["delta_deg"] = 2.0 / 3.0 * phi_deg;
    a.parameters["cohesion_Pa"] = s.c;
    a.parameters["adhesion_Pa"] = 0.1 * s.c;
    a.parameters["gamma_kg_m3"] = scenario_number(req, "bulk_density_kg_m3", 1850.0);
    const SimulationResult inner = run_analytic_draft_effects(a, threads);
    if (!inner.ok) throw std::runtime_error(inner.error);
    const double stiffness = std::pow(param(req, "E_c") / 0.55e6, 0.2);
    for (const auto& [k, o] : inner.observables) res.observables[k] = {o.value * stiffness, 0.0};
  });
}

}  // namespace

void register_standin_simulators() {
  register_effect_simulators();
  register_simulator("standin.shear_box", shear_box);
  register_simulator("standin.triaxial", triaxial);
  register_simulator("standin.soil_bin", soil_bin);
}

void register_reproduce_simulators() {
  register_builtin_simulators();
  register_standin_simulators();
}

}  // namespace tilth::calibration
