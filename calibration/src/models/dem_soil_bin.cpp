// dem.soil_bin: parameters + scenario → tilth::solver::run_soil_bin → observables (see the header).
#include "tilth/calibration/models/dem_soil_bin.hpp"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "dem_effect_blocks.hpp"
#include "tilth/calibration/models/scenario_check.hpp"
#include "tilth/solver/scenarios/soil_bin.hpp"
#include "tilth/solver/version.hpp"

namespace tilth::calibration {

namespace {

using nlohmann::json;

json soil_bin_json(const SimulationRequest& req, int threads) {
  const json& sc = req.scenario;
  json j = json::object();
  for (const char* k : {"fidelity", "speed_m_s", "depth_m", "bin", "tool", "packing", "numerics", "cache_dir"})
    if (sc.contains(k)) j[k] = sc.at(k);
  if (!j.contains("cache_dir")) {
    const char* env = std::getenv("TILTH_SPECIMEN_CACHE");
    j["cache_dir"] = env && *env ? std::string(env) : (std::filesystem::temp_directory_path() / "tilth-soil-bin-specimens").string();
  }
  j["seed"] = req.seed;
  j["threads"] = threads < 1 ? 1 : threads;
  const auto& P = req.parameters;
  auto put = [&](const char* section, const char* field, const char* name) {
    auto it = P.find(name);
    if (it != P.end()) j[section][field] = it->second;
  };
  // The user's bin: soil and contact fields the scenario fixes; a parameter of the same name wins.
  if (sc.contains("soil")) j["soil"] = sc.at("soil");
  if (sc.contains("contact")) j["contact"] = sc.at("contact");
  put("contact", "kn", "kn");
  put("contact", "ks", "ks");
  put("contact", "E_c", "E_c");
  put("contact", "kappa", "kappa");
  put("contact", "mu", "mu");
  put("soil", "porosity", "porosity");
  put("soil", "density", "density");
  bool any_pb = false;
  for (const char* pb : {"pb_kn", "pb_ks", "pb_sigma", "pb_tau", "pb_lambda"})
    if (P.count(pb)) {
      any_pb = true;
      j["bonds"][pb] = P.at(pb);
    }
  bool bonds = any_pb;
  if (sc.contains("bonds") && sc.at("bonds").contains("enabled")) bonds = sc.at("bonds").at("enabled").get<bool>();
  if (bonds || any_pb) j["bonds"]["enabled"] = bonds;
  // Every effect's block, its parameters absent at the part's neutral value: an effect is on only
  // when the request sets it. A scenario may fix a block itself (a user's bin with a constant
  // contact damping: "effects": {"damping_line": {"c0": 5, "c1": 0}}); a request that sets the
  // effect's parameters wins over it.
  j["effects"] = sc.contains("effects") && sc.at("effects").is_object() ? sc.at("effects") : json::object();
  for (const auto& [part, block] : detail::dem_effect_blocks(req, "dem.soil_bin", "soil_bin"))
    if (!block.empty() || !j["effects"].contains(part)) j["effects"][part] = block;
  return j;
}

// The label a run's messages start with. Relative paths in the scenario (tool.mesh_file) resolve
// against the working directory, the same in the check as in the run: the label has no '/'.
constexpr const char* kLabel = "dem.soil_bin scenario";

}  // namespace

void check_dem_soil_bin_scenario(const SimulationRequest& req, const std::string& source) {
  try {
    (void)solver::soil_bin_spec_from_json(soil_bin_json(req, 1), kLabel);  // reads, validates, checks the pose
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what(), prefix = std::string(kLabel) + ": ";
    throw std::invalid_argument(source + ": " + (what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what));
  }
}

SimulationResult run_dem_soil_bin(const SimulationRequest& req, int threads) {
  SimulationResult out;
  out.solver_version = solver::version();
  const auto t0 = std::chrono::steady_clock::now();
  try {
    const solver::SoilBinSpec spec = solver::soil_bin_spec_from_json(soil_bin_json(req, threads), kLabel);
    const solver::SoilBinResult r = solver::run_soil_bin(spec);
    out.observables["porosity"] = {r.porosity, r.porosity_se};
    out.observables["coordination_number"] = {r.coordination, r.coordination_se};
    out.observables["sliding_fraction"] = {r.sliding, r.sliding_se};
    // The settled soil's surface above the floor (median column top) before the cut: what a bulk
    // density is read from; exact for its specimen.
    out.observables["fill_height_m"] = {r.surface_z, 0.0};
    if (!std::isnan(r.bonds_broken_fraction)) out.observables["bonds_broken_fraction"] = {r.bonds_broken_fraction, 0.0};
    // Where they broke: in the tool's path or outside it (a bin too small for the failure zone
    // breaks most of the outside bonds too; see docs/solver.md, "Soil bin").
    if (!std::isnan(r.bonds_broken_in_path)) out.observables["bonds_broken_in_path_fraction"] = {r.bonds_broken_in_path, 0.0};
    if (!std::isnan(r.bonds_broken_outside_path))
      out.observables["bonds_broken_outside_path_fraction"] = {r.bonds_broken_outside_path, 0.0};
    out.series["t_s"] = r.t;
    out.series["tip_x_m"] = r.tip_x;
    out.series["draft_N"] = r.draft;
    out.series["vertical_N"] = r.vertical;
    if (r.steady) {
      out.observables["draft_N"] = {r.draft_N, r.draft_se};
      out.observables["vertical_N"] = {r.vertical_N, r.vertical_se};
      out.ok = true;
    } else {
      out.ok = false;
      out.error = "dem.soil_bin: " + r.steady_note;
    }
  } catch (const std::exception& e) {
    out.ok = false;
    out.error = e.what();
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

void register_dem_soil_bin_simulators() {
  register_simulator("dem.soil_bin", run_dem_soil_bin);
  register_scenario_check("dem.soil_bin", check_dem_soil_bin_scenario);
}

}  // namespace tilth::calibration
