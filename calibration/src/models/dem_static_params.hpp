#pragma once
// Reading NAMES.md parameters and scenario fields for the DEM static simulators.
#include <cstdlib>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "dem_effect_blocks.hpp"
#include "tilth/calibration/simulation.hpp"
#include "tilth/solver/bond.hpp"

namespace tilth::calibration::detail {

// The soil's parameters, and every registered effect's (dem_effect_blocks.hpp passes those on).
inline void check_parameter_names(const SimulationRequest& r, const std::string& sim) {
  static const std::set<std::string> known{"E_c",   "kappa", "mu",       "pb_sigma", "pb_tau",
                                           "pb_lambda", "pb_kn", "pb_ks", "porosity", "density"};
  for (const auto& [name, value] : r.parameters)
    if (!known.count(name) && !is_effect_input(name)) throw std::invalid_argument(sim + ": unknown parameter '" + name + "'");
}

inline double param(const SimulationRequest& r, const std::string& name, double fallback) {
  auto it = r.parameters.find(name);
  return it == r.parameters.end() ? fallback : it->second;
}

inline double scenario_number(const SimulationRequest& r, const std::string& sim, const std::string& name, double fallback,
                              bool required = false) {
  if (r.scenario.is_object() && r.scenario.contains(name)) {
    if (!r.scenario.at(name).is_number()) throw std::invalid_argument(sim + ": scenario." + name + ": expected a number");
    return r.scenario.at(name).get<double>();
  }
  if (required) throw std::invalid_argument(sim + ": scenario." + name + ": required field is missing");
  return fallback;
}

inline std::string scenario_string(const SimulationRequest& r, const std::string& sim, const std::string& name,
                                   const std::string& fallback) {
  if (r.scenario.is_object() && r.scenario.contains(name)) {
    if (!r.scenario.at(name).is_string()) throw std::invalid_argument(sim + ": scenario." + name + ": expected a string");
    return r.scenario.at(name).get<std::string>();
  }
  return fallback;
}

inline bool scenario_bool(const SimulationRequest& r, const std::string& sim, const std::string& name, bool fallback) {
  if (r.scenario.is_object() && r.scenario.contains(name)) {
    if (!r.scenario.at(name).is_boolean()) throw std::invalid_argument(sim + ": scenario." + name + ": expected true or false");
    return r.scenario.at(name).get<bool>();
  }
  return fallback;
}

inline std::string specimen_cache_dir(const SimulationRequest& r, const std::string& sim) {
  std::string d = scenario_string(r, sim, "cache_dir", "");
  if (!d.empty()) return d;
  if (const char* e = std::getenv("TILTH_SPECIMEN_CACHE")) return e;
  return (std::filesystem::temp_directory_path() / "tilth-specimens").string();
}

inline void read_bond(const SimulationRequest& r, tilth::solver::BondModel& b) {
  b.sigma_c = param(r, "pb_sigma", b.sigma_c);
  b.tau_c = param(r, "pb_tau", b.tau_c);
  b.lambda = param(r, "pb_lambda", b.lambda);
  b.kn = param(r, "pb_kn", b.kn);
  b.ks = param(r, "pb_ks", b.ks);
}

}  // namespace tilth::calibration::detail
