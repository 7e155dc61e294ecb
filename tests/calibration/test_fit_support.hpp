#pragma once
// Helpers shared by the calibration-core tests: temporary directories, synthetic data sets made
// with the analytic models, and job files.
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>

#include <nlohmann/json.hpp>
#include <unistd.h>

#include "scratch_dir.hpp"
#include "tilth/calibration/builtin_simulators.hpp"
#include "tilth/calibration/executors.hpp"
#include "tilth/calibration/simulation.hpp"

namespace tilth::calibration::testing {

namespace fs = std::filesystem;

inline fs::path temp_dir(const std::string& name) {
  const fs::path d = tilth::testing_support::scratch_path(name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

inline void write_json(const fs::path& p, const nlohmann::json& j) {
  std::ofstream(p) << j.dump(2);
}

// A specimen's scatter in closed form, −3..3 by seed: the "chaotic" part of the replicate tests'
// simulators, so a mean over seeds is known exactly.
inline double seed_draw(std::uint64_t seed) { return static_cast<double>(static_cast<int>(seed % 7) - 3); }

inline std::unique_ptr<Executor> executor(int threads = 2) {
  ExecutorOptions o;
  o.threads = threads;
  o.quiet = true;
  return make_executor(o);
}

// Gaussian noise of relative size `rel` on a value: deterministic per seed.
struct Noise {
  std::mt19937_64 rng;
  std::normal_distribution<double> normal{0.0, 1.0};
  explicit Noise(std::uint64_t seed) : rng(seed) {}
  double operator()() { return normal(rng); }
};

inline nlohmann::json provenance_synthetic(std::uint64_t seed, double noise, const nlohmann::json& params) {
  return {{"type", "synthetic"}, {"source", "test generator"}, {"command", "in-test"}, {"parameters", params},
          {"seed", seed}, {"noise", noise}};
}

// Soil-bin draft points from analytic.draft at `truth`, relative noise `rel` (σ = rel · value).
inline nlohmann::json draft_dataset(const std::map<std::string, double>& truth, std::uint64_t seed, double rel,
                                    const std::vector<double>& depths = {0.1, 0.2, 0.3},
                                    const std::vector<double>& speeds = {0.8, 1.5, 2.8, 4.1}) {
  Noise noise(seed);
  nlohmann::json pts = nlohmann::json::array();
  for (double d : depths)
    for (double v : speeds) {
      SimulationRequest r;
      r.simulator = "analytic.draft";
      r.parameters = truth;
      r.scenario = {{"depth_m", d}, {"speed_m_s", v}};
      const double f = simulator("analytic.draft")(r, 1).observables.at("draft_N").value;
      const double sigma = rel * f;
      pts.push_back({{"observable", "draft_N"}, {"value", f + sigma * noise()}, {"sigma", sigma},
                     {"covariates", {{"depth_m", d}, {"speed_m_s", v}}}});
    }
  return {{"kind", "soil_bin"}, {"provenance", provenance_synthetic(seed, rel, truth)},
          {"units", {{"draft_N", "N"}, {"depth_m", "m"}, {"speed_m_s", "m/s"}}}, {"points", pts}};
}

// The analytic twin: draft data at `truth` (relative noise 2%, seed data_seed) and a job that fits
// φ, c and γ from starts 50% off with `simulator` and `optimiser`, δ held at 20°. Returns the job
// file's path.
inline fs::path write_twin_job(const fs::path& dir, const std::map<std::string, double>& truth, const nlohmann::json& optimiser,
                               std::uint64_t data_seed, const std::string& simulator = "analytic.draft") {
  write_json(dir / "bin.json", draft_dataset(truth, data_seed, 0.02));
  write_json(dir / "job.json",
             {{"simulator", simulator},
              {"datasets", {"bin.json"}},
              {"parameters",
               {{"phi_deg", {{"bounds", {15, 45}}, {"start", 42.0}}},
                {"cohesion_Pa", {{"bounds", {200, 5e4}}, {"scale", "log"}, {"start", 2000.0}}},
                {"gamma_kg_m3", {{"bounds", {600, 3000}}, {"scale", "log"}, {"start", 850.0}}},
                {"delta_deg", 20.0}}},
              {"optimiser", optimiser},
              {"seed", 7}});
  return dir / "job.json";
}

// A simulator wrapper that counts its calls (to prove that bad input runs no simulation).
inline std::atomic<int>& counted_calls() {
  static std::atomic<int> n{0};
  return n;
}
inline void register_counting(const std::string& name, const std::string& inner) {
  register_simulator(name, [inner](const SimulationRequest& r, int t) {
    ++counted_calls();
    SimulationRequest q = r;
    q.simulator = inner;
    return simulator(inner)(q, t);
  });
}

}  // namespace tilth::calibration::testing
