// Analytic models (PHYSICS.md §6 and Mohr–Coulomb): microseconds per call, deterministic, so the
// engine's tests can run hundreds of fits.
#include "tilth/calibration/models/analytic.hpp"

#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace tilth::calibration {

namespace {
constexpr double kG = 9.81;
constexpr double kDeg = std::numbers::pi / 180.0;

double cot(double x) { return std::cos(x) / std::sin(x); }

// F(β) per PHYSICS §6; NaN where the wedge is not admissible (D ≤ 0, non-positive factors).
double earthmoving_force(const DraftInputs& in, double beta) {
  const double a = in.rake_deg * kDeg, phi = in.phi_deg * kDeg, delta = in.delta_deg * kDeg;
  const double d = in.depth_m, w = in.width_m;
  const double cbp = cot(beta + phi);
  const double D = std::cos(a + delta) + std::sin(a + delta) * cbp;
  if (!(D > 0) || beta + phi >= std::numbers::pi) return std::nan("");
  const double Ng = (cot(a) + cot(beta)) / (2 * D);
  const double Nc = (1 + cot(beta) * cbp) / D;
  const double Nca = (1 - cot(a) * cbp) / D;
  const double Nq = (cot(a) + cot(beta)) / D;
  const double Na = (std::tan(beta) + cbp) / ((1 + std::tan(beta) * cot(a)) * D);
  const double F = (in.gamma_kg_m3 * kG * d * d * Ng + in.cohesion_Pa * d * Nc + in.adhesion_Pa * d * Nca +
                    in.surcharge_Pa * d * Nq + in.gamma_kg_m3 * in.speed_m_s * in.speed_m_s * d * Na) * w;
  return std::isfinite(F) && F > 0 ? F : std::nan("");
}

double param(const SimulationRequest& r, const char* name, double fallback, bool required) {
  auto it = r.parameters.find(name);
  if (it != r.parameters.end()) return it->second;
  if (required) throw std::invalid_argument(std::string("missing parameter '") + name + "'");
  return fallback;
}

double scenario(const SimulationRequest& r, const char* name, double fallback, bool required) {
  if (r.scenario.is_object() && r.scenario.contains(name) && r.scenario.at(name).is_number())
    return r.scenario.at(name).get<double>();
  if (required) throw std::invalid_argument(std::string("scenario has no '") + name + "'");
  return fallback;
}

template <class F>
SimulationResult guarded(F&& body) {
  const auto t0 = std::chrono::steady_clock::now();
  SimulationResult res;
  try {
    body(res);
    res.ok = true;
  } catch (const std::exception& e) {
    res = SimulationResult{};
    res.ok = false;
    res.error = e.what();
  }
  res.solver_version = "analytic-1";
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}
}  // namespace

DraftOutputs universal_earthmoving_draft(const DraftInputs& in) {
  if (!(in.phi_deg > 0 && in.phi_deg < 60)) throw std::invalid_argument("phi_deg must be in (0, 60)");
  if (!(in.delta_deg >= 0 && in.delta_deg < 60)) throw std::invalid_argument("delta_deg must be in [0, 60)");
  if (!(in.rake_deg > 0 && in.rake_deg < 90)) throw std::invalid_argument("rake_deg must be in (0, 90)");
  if (!(in.depth_m > 0) || !(in.width_m > 0)) throw std::invalid_argument("depth_m and tool_width_m must be > 0");
  if (!(in.gamma_kg_m3 > 0)) throw std::invalid_argument("gamma_kg_m3 must be > 0");
  if (in.cohesion_Pa < 0 || in.adhesion_Pa < 0 || in.surcharge_Pa < 0)
    throw std::invalid_argument("cohesion_Pa, adhesion_Pa and surcharge_Pa must be >= 0");
  // Coarse scan for the admissible minimum, then golden section on the bracketing cell. F is
  // minimised, so the draft is insensitive (to first order) to the remaining error in β.
  const double lo = 0.5 * kDeg, hi = 89.5 * kDeg;
  const int n = 356;
  double best = std::numeric_limits<double>::infinity();
  int ib = -1;
  for (int i = 0; i <= n; ++i) {
    const double F = earthmoving_force(in, lo + (hi - lo) * i / n);
    if (std::isfinite(F) && F < best) {
      best = F;
      ib = i;
    }
  }
  if (ib < 0) throw std::invalid_argument("no admissible failure plane for these parameters");
  double a = lo + (hi - lo) * std::max(0, ib - 1) / n, b = lo + (hi - lo) * std::min(n, ib + 1) / n;
  const double g = (std::sqrt(5.0) - 1) / 2;
  auto f = [&](double beta) {
    const double F = earthmoving_force(in, beta);
    return std::isfinite(F) ? F : std::numeric_limits<double>::infinity();
  };
  double x1 = b - g * (b - a), x2 = a + g * (b - a), f1 = f(x1), f2 = f(x2);
  for (int it = 0; it < 100 && b - a > 1e-12; ++it) {
    if (f1 < f2) {
      b = x2; x2 = x1; f2 = f1; x1 = b - g * (b - a); f1 = f(x1);
    } else {
      a = x1; x1 = x2; f1 = f2; x2 = a + g * (b - a); f2 = f(x2);
    }
  }
  DraftOutputs out;
  out.beta_rad = 0.5 * (a + b);
  out.F_N = earthmoving_force(in, out.beta_rad);
  if (!std::isfinite(out.F_N)) throw std::invalid_argument("failure-plane search did not converge");
  const double ad = (in.rake_deg + in.delta_deg) * kDeg;
  const double ca_term = in.adhesion_Pa * in.depth_m * in.width_m;
  out.draft_N = out.F_N * std::sin(ad) + ca_term * cot(in.rake_deg * kDeg);
  out.vertical_N = out.F_N * std::cos(ad) - ca_term;
  return out;
}

SimulationResult run_analytic_draft(const SimulationRequest& req, int /*threads*/) {
  return guarded([&](SimulationResult& res) {
    DraftInputs in;
    in.phi_deg = param(req, "phi_deg", 0, true);
    in.gamma_kg_m3 = param(req, "gamma_kg_m3", 0, true);
    in.delta_deg = param(req, "delta_deg", 0, false);
    in.cohesion_Pa = param(req, "cohesion_Pa", 0, false);
    in.adhesion_Pa = param(req, "adhesion_Pa", 0, false);
    in.surcharge_Pa = param(req, "surcharge_Pa", 0, false);
    in.depth_m = scenario(req, "depth_m", 0, true);
    in.speed_m_s = scenario(req, "speed_m_s", 0, false);
    in.width_m = scenario(req, "tool_width_m", 0.228, false);
    in.rake_deg = scenario(req, "rake_deg", 25, false);
    const DraftOutputs out = universal_earthmoving_draft(in);
    res.observables["draft_N"] = {out.draft_N, 0.0};
    res.observables["vertical_N"] = {out.vertical_N, 0.0};
  });
}

SimulationResult run_analytic_shear(const SimulationRequest& req, int /*threads*/) {
  return guarded([&](SimulationResult& res) {
    const double c = param(req, "cohesion_Pa", 0, false);
    const double phi = param(req, "phi_deg", 0, true);
    if (!(phi >= 0 && phi < 89)) throw std::invalid_argument("phi_deg must be in [0, 89)");
    const double sn = scenario(req, "normal_stress_Pa", 0, true);
    const double x0 = scenario(req, "x0_m", 0.002, false);
    const double xmax = scenario(req, "displacement_max_m", 0.01, false);
    if (!(x0 > 0) || !(xmax > 0)) throw std::invalid_argument("x0_m and displacement_max_m must be > 0");
    const double peak = c + sn * std::tan(phi * kDeg);
    res.observables["peak_shear_Pa"] = {peak, 0.0};
    std::vector<double> xs(101), ts(101);
    for (int i = 0; i <= 100; ++i) {
      xs[i] = xmax * i / 100.0;
      ts[i] = peak * std::tanh(xs[i] / x0);
    }
    res.series["displacement_m"] = xs;
    res.series["shear_stress_Pa"] = ts;
  });
}

void register_analytic_simulators() {
  register_simulator("analytic.draft", run_analytic_draft);
  register_simulator("analytic.shear", run_analytic_shear);
}

}  // namespace tilth::calibration
