#pragma once
// Shared by the diagnosis tests: synthetic soil-bin draft data generated IN the test (seeded,
// written to a temporary directory with a synthetic provenance block), a job fitting them with
// analytic.draft_effects, and the fit directory the diagnosis reads.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "scratch_dir.hpp"
#include "tilth/calibration/builtin_simulators.hpp"
#include "tilth/calibration/diagnosis/diagnosis.hpp"
#include "tilth/calibration/effects/analytic_surrogate.hpp"
#include "tilth/calibration/effects/effect.hpp"
#include "tilth/calibration/executors.hpp"
#include "tilth/calibration/fit/fit.hpp"
#include "tilth/calibration/fit/fit_result.hpp"
#include "tilth/calibration/fit/job.hpp"
#include "tilth/calibration/simulation.hpp"

namespace diagtest {

using tilth::calibration::SimulationRequest;

inline void register_all() {
  tilth::calibration::register_builtin_simulators();
  tilth::calibration::register_effect_simulators();
}

// The "soil": parameters of the baseline analytic model (a sandy loam of the right order).
inline std::map<std::string, double> soil() {
  return {{"phi_deg", 32.0}, {"delta_deg", 20.0}, {"cohesion_Pa", 3000.0}, {"adhesion_Pa", 400.0},
          {"gamma_kg_m3", 1700.0}, {"surcharge_Pa", 0.0}};
}

// Speed AND depth vary, so effects acting along different covariates can be told apart.
inline const std::vector<double> kSpeeds = {0.8, 1.4, 2.1, 2.8, 3.5, 4.1};
inline const std::vector<double> kDepths = {0.10, 0.175, 0.25, 0.325, 0.40};

inline std::filesystem::path temp_dir(const std::string& name) {
  return tilth::testing_support::scratch_dir("diag_" + name);
}

// A tool-force model: request → observables (draft_N, vertical_N). Default: a registered simulator.
using Model = std::function<std::map<std::string, double>(const SimulationRequest&)>;
inline Model registered(const std::string& simulator) {
  return [simulator](const SimulationRequest& r) {
    SimulationRequest q = r;
    q.simulator = simulator;
    const auto res = tilth::calibration::simulator(simulator)(q, 1);
    if (!res.ok) throw std::runtime_error("data generation failed: " + res.error);
    std::map<std::string, double> out;
    for (const auto& [k, o] : res.observables) out[k] = o.value;
    return out;
  };
}

// Writes a soil_bin data set: draft and vertical force (a two-axis dynamometer) at every
// (speed, depth) with relative noise `noise` (σ stated as noise × the noise-free value).
inline std::string write_draft_data(const std::filesystem::path& dir, const std::map<std::string, double>& truth,
                                    std::uint64_t seed, double noise = 0.02, const Model& model = registered("analytic.draft_effects"),
                                    const std::string& name = "bin") {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  nlohmann::json points = nlohmann::json::array();
  for (double d : kDepths)
    for (double v : kSpeeds) {
      SimulationRequest r;
      r.simulator = "analytic.draft_effects";
      r.scenario = {{"speed_m_s", v}, {"depth_m", d}, {"tool_width_m", 0.228}, {"rake_deg", 25.0}};
      r.parameters = truth;
      const auto f = model(r);
      for (const char* obs : {"draft_N", "vertical_N"}) {
        const double sigma = noise * std::fabs(f.at(obs));
        points.push_back({{"observable", obs},
                          {"value", f.at(obs) + sigma * N(rng)},
                          {"sigma", sigma},
                          {"covariates", {{"speed_m_s", v}, {"depth_m", d}}}});
      }
    }
  nlohmann::json doc = {
      {"kind", "soil_bin"},
      {"name", name},
      {"provenance",
       {{"type", "synthetic"},
        {"source", "generated in the diagnosis test (tests/calibration), never a measurement"},
        {"command", "diagtest::write_draft_data"},
        {"parameters", truth},
        {"seed", seed},
        {"noise", noise}}},
      {"units", {{"draft_N", "N"}, {"vertical_N", "N"}, {"speed_m_s", "m/s"}, {"depth_m", "m"}}},
      {"scenario", {{"tool_width_m", 0.228}, {"rake_deg", 25.0}}},
      {"points", points}};
  const auto path = dir / (name + ".json");
  std::ofstream(path) << doc.dump(2);
  return path.string();
}

// A job on that data set: the soil's static parameters fixed (from a static stage), `free` fitted
// from a start 20% off the truth.
inline std::string write_job(const std::filesystem::path& dir, const std::string& data,
                             const std::vector<std::string>& free, const std::string& simulator = "analytic.draft_effects",
                             const std::map<std::string, double>& base = soil()) {
  const std::map<std::string, std::pair<double, double>> bounds = {
      {"phi_deg", {20.0, 45.0}},    {"delta_deg", {5.0, 35.0}},       {"cohesion_Pa", {0.0, 10000.0}},
      {"adhesion_Pa", {0.0, 3000.0}}, {"gamma_kg_m3", {1000.0, 2500.0}}, {"surcharge_Pa", {0.0, 5000.0}}};
  nlohmann::json params = nlohmann::json::object();
  for (const auto& [name, value] : base) {
    if (std::find(free.begin(), free.end(), name) != free.end())
      params[name] = {{"bounds", {bounds.at(name).first, bounds.at(name).second}}, {"start", value * 1.2}};
    else
      params[name] = value;
  }
  nlohmann::json job = {{"name", "draft"},
                        {"simulator", simulator},
                        {"datasets", {data}},
                        {"parameters", params},
                        {"optimiser", {{"method", "bobyqa"}, {"max_evaluations", 400}, {"xtol", 1e-7}}},
                        {"seed", 7}};
  const auto path = dir / "job.json";
  std::ofstream(path) << job.dump(2);
  return path.string();
}

// A test-only effect with one parameter (registered once; a second call is a no-op). `source`
// names the test file that registers it, for `tilth effects` and the findings.
struct OneParameter {
  OneParameter(std::string name_, std::string parameter_, std::string source_, double lower_, double upper_,
               double neutral_, double step_, tilth::calibration::StepRule rule_ = tilth::calibration::StepRule::Auto)
      : name(std::move(name_)), parameter(std::move(parameter_)), source(std::move(source_)), lower(lower_),
        upper(upper_), neutral(neutral_), step(step_), rule(rule_) {}
  std::string name, parameter, source;
  double lower = 0.0, upper = 1.0, neutral = 0.0, step = 0.05;
  tilth::calibration::StepRule rule = tilth::calibration::StepRule::Auto;
  std::vector<std::string> covariates = {"speed_m_s", "depth_m"};
  tilth::calibration::AnalyticSurrogate surrogate;  // optional
  std::string citation;                             // optional: the law it follows
};
inline void register_one_parameter_effect(const OneParameter& o) {
  using namespace tilth::calibration;
  if (has_effect(o.name)) return;
  Effect e;
  e.name = o.name;
  e.description = "test only (" + o.source + ")";
  e.citation = o.citation.empty() ? "none: a constructed law (" + o.source + ")" : o.citation;
  EffectParameter p;
  p.name = o.parameter;
  p.unit = "-";
  p.lower = o.lower;
  p.upper = o.upper;
  p.neutral = o.neutral;
  p.fd_step = o.step;
  p.step_rule = o.rule;
  p.meaning = "strength";
  e.parameters = {p};
  e.covariates = o.covariates;
  e.analytic_surrogate = o.surrogate;
  register_effect(std::move(e));
}

// For test models built on the analytic draft: the analytic.draft result of `r` with the test-only
// parameters `own` taken out (they are the test model's, not the analytic model's).
inline tilth::calibration::SimulationResult analytic_draft_without(const SimulationRequest& r, int threads,
                                                                   const std::vector<std::string>& own) {
  SimulationRequest q = r;
  q.simulator = "analytic.draft";
  for (const auto& name : own) q.parameters.erase(name);
  return tilth::calibration::simulator("analytic.draft")(q, threads);
}

// The index of the grid value nearest x (a scenario's speed or depth in kSpeeds / kDepths).
inline std::size_t index_of(const std::vector<double>& grid, double x) {
  std::size_t best = 0;
  for (std::size_t k = 1; k < grid.size(); ++k)
    if (std::fabs(grid[k] - x) < std::fabs(grid[best] - x)) best = k;
  return best;
}

inline std::unique_ptr<tilth::calibration::Executor> executor() {
  tilth::calibration::ExecutorOptions o;
  o.threads = 2;
  o.quiet = true;
  return tilth::calibration::make_executor(o);
}

struct Fitted {
  tilth::calibration::Job job;
  tilth::calibration::FitResult fit;
};
inline Fitted fit_job(const std::string& job_path, tilth::calibration::Executor& exec) {
  Fitted f{tilth::calibration::load_job(job_path), {}};
  f.fit = tilth::calibration::run_fit(f.job, exec);
  return f;
}

// The diagnosis of a fit, with its ranking and findings printed for the test log.
inline tilth::calibration::Diagnosis diagnose_printed(const Fitted& f, tilth::calibration::Executor& exec,
                                                      const tilth::calibration::DiagnosisOptions& opt) {
  tilth::calibration::Diagnosis d = tilth::calibration::diagnose(f.job, f.fit, exec, opt);
  std::cout << tilth::calibration::diagnosis_summary_text(d);
  for (const auto& s : d.findings) std::cout << "  " << s << "\n";
  return d;
}

}  // namespace diagtest
