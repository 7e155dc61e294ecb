#include "tilth/calibration/simulation.hpp"

#include <cstdio>
#include <mutex>
#include <stdexcept>

#include "tilth/solver/stable_hash.hpp"

namespace tilth::calibration {

namespace {
struct Registry {
  std::mutex mutex;
  std::map<std::string, Simulator> sims;
};
Registry& registry() {
  static Registry r;
  return r;
}
}  // namespace

nlohmann::json SimulationRequest::to_json() const {
  nlohmann::json j;
  j["simulator"] = simulator;
  j["scenario"] = scenario;
  j["parameters"] = parameters;  // std::map: keys sorted, so the dump is canonical
  j["seed"] = seed;
  return j;
}

SimulationRequest SimulationRequest::from_json(const nlohmann::json& j) {
  SimulationRequest r;
  r.simulator = j.at("simulator").get<std::string>();
  r.scenario = j.at("scenario");
  r.parameters = j.at("parameters").get<std::map<std::string, double>>();
  r.seed = j.at("seed").get<std::uint64_t>();
  return r;
}

std::string SimulationRequest::key(int threads_per_simulation) const {
  // nlohmann::json objects keep keys sorted, and doubles print round-trip exact, so equal
  // requests give equal dumps. The solver version is part of the key: a new solver reruns.
  std::string text = to_json().dump() + "|solver=" + TILTH_VERSION;
  if (threads_per_simulation != 1) text += "|threads=" + std::to_string(threads_per_simulation);
  return solver::hex16(solver::fnv1a(text));
}

nlohmann::json SimulationResult::to_json() const {
  nlohmann::json j;
  j["ok"] = ok;
  j["error"] = error;
  nlohmann::json obs = nlohmann::json::object();
  for (const auto& [name, o] : observables) obs[name] = {{"value", o.value}, {"std_error", o.std_error}};
  j["observables"] = obs;
  j["series"] = series;
  j["wall_s"] = wall_s;
  j["solver_version"] = solver_version;
  return j;
}

SimulationResult SimulationResult::from_json(const nlohmann::json& j) {
  SimulationResult r;
  r.ok = j.at("ok").get<bool>();
  r.error = j.value("error", "");
  for (const auto& [name, o] : j.at("observables").items())
    r.observables[name] = {o.at("value").get<double>(), o.at("std_error").get<double>()};
  if (j.contains("series")) r.series = j.at("series").get<std::map<std::string, std::vector<double>>>();
  r.wall_s = j.value("wall_s", 0.0);
  r.solver_version = j.value("solver_version", "");
  return r;
}

void register_simulator(const std::string& name, Simulator sim) {
  auto& r = registry();
  std::lock_guard lock(r.mutex);
  r.sims[name] = std::move(sim);
}

const Simulator& simulator(const std::string& name) {
  auto& r = registry();
  std::lock_guard lock(r.mutex);
  auto it = r.sims.find(name);
  if (it == r.sims.end()) throw std::invalid_argument("unknown simulator '" + name + "'");
  return it->second;
}

std::vector<std::string> simulator_names() {
  auto& r = registry();
  std::lock_guard lock(r.mutex);
  std::vector<std::string> names;
  for (const auto& [n, s] : r.sims) names.push_back(n);
  return names;
}

}  // namespace tilth::calibration
