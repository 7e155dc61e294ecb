#pragma once
// Test fixtures that wrap a registered simulator: a run delegated to another model, a failed run
// with its reason, and a chaotic stand-in for a DEM run (every parameter change a new draw).
#include <cmath>
#include <functional>
#include <random>
#include <string>

#include "tilth/calibration/simulation.hpp"

namespace tilth::calibration::testing {

// `r` run by the registered simulator `sim` instead of the one it names.
inline SimulationResult run_as(const std::string& sim, const SimulationRequest& r, int threads) {
  SimulationRequest q = r;
  q.simulator = sim;
  return simulator(sim)(q, threads);
}

// What a simulator returns when a run fails (a DEM cut with no steady state, a blown-up solver).
inline SimulationResult failed_run(const std::string& why) {
  SimulationResult bad;
  bad.ok = false;
  bad.error = why;
  return bad;
}

// `r` on `sim`, each observable times (1 + rel·N(0, 1)) with a draw seeded by the whole request:
// the same request gives the same answer, any change a new draw (like a chaotic DEM run). With
// report_se the observables state that scatter as their standard error.
inline SimulationResult chaotic_run(const std::string& sim, const SimulationRequest& r, int threads, double rel, bool report_se) {
  SimulationResult res = run_as(sim, r, threads);
  std::seed_seq seq{static_cast<std::uint64_t>(std::hash<std::string>{}(r.to_json().dump())), r.seed};
  std::mt19937_64 rng(seq);
  std::normal_distribution<double> N(0.0, 1.0);
  for (auto& [name, o] : res.observables) {
    const double f = o.value;
    o.value = f * (1.0 + rel * N(rng));
    if (report_se) o.std_error = rel * std::fabs(f);
  }
  return res;
}

}  // namespace tilth::calibration::testing
