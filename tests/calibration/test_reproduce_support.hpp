#pragma once
// Shared by the reproduction tests: a scratch copy of experiments_data (paper/ and a reference/
// directory whose stand-in data are synthesized in-process from the committed specs), with the
// committed stand-in plan pointing at them (checksums refreshed).
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "scratch_dir.hpp"
#include "tilth/calibration/data/dataset.hpp"
#include "tilth/calibration/executors.hpp"
#include "tilth/calibration/reproduce/pipeline.hpp"
#include "tilth/calibration/reproduce/plan.hpp"
#include "tilth/calibration/reproduce/sha256.hpp"
#include "tilth/calibration/reproduce/standin.hpp"
#include "tilth/calibration/reproduce/synthesize.hpp"

namespace reprotest {

namespace fs = std::filesystem;

inline fs::path source(const std::string& rel) { return fs::path(TILTH_SOURCE_DIR) / rel; }

inline fs::path temp_dir(const std::string& name) { return tilth::testing_support::scratch_dir("repro_" + name); }

inline std::unique_ptr<tilth::calibration::Executor> executor(const std::string& store = "", bool resume = false) {
  tilth::calibration::ExecutorOptions o;
  o.threads = 2;
  o.quiet = true;
  o.store_path = store;
  o.resume = resume;
  return tilth::calibration::make_executor(o);
}

// <dir>/paper/parameters.json, <dir>/reference/standin_*.json (synthesized) and
// <dir>/reference/reproduce_standin.json; returns the plan path.
inline std::string scratch_standin(const fs::path& dir) {
  using namespace tilth::calibration;
  register_reproduce_simulators();
  fs::create_directories(dir / "paper");
  fs::create_directories(dir / "reference");
  fs::copy_file(source("experiments_data/paper/parameters.json"), dir / "paper" / "parameters.json");
  auto exec = executor();
  for (const char* name : {"standin_shear_box", "standin_triaxial", "standin_soil_bin"}) {
    const std::string spec = "experiments_data/reference/specs/" + std::string(name) + ".json";
    const auto r = synthesize(read_json_file(source(spec).string()), spec, "test", *exec);
    std::ofstream(dir / "reference" / (std::string(name) + ".json")) << dataset_file_text(r.dataset);
  }
  const std::string plan = (dir / "reference" / "reproduce_standin.json").string();
  fs::copy_file(source("experiments_data/reference/reproduce_standin.json"), plan);
  refresh_plan_checksums(plan);
  return plan;
}

// Runs a plan quietly with its run store and report under <dir>/out.
inline tilth::calibration::Reproduction run_plan(const std::string& plan_path, const fs::path& dir) {
  using namespace tilth::calibration;
  const auto plan = load_plan(plan_path);
  auto exec = executor((dir / "out" / "store").string());
  ReproduceOptions o;
  o.out_dir = (dir / "out").string();
  o.progress.quiet = true;
  return run_reproduction(plan, *exec, o);
}

// One pipeline run in a fresh temporary directory; `plan_in` returns the plan's path (it may
// first write a scratch plan and data into the directory).
struct PlanRun {
  fs::path dir;
  tilth::calibration::Reproduction r;
};
template <class PlanIn>
PlanRun run_in_temp(const std::string& name, PlanIn plan_in) {
  PlanRun x;
  x.dir = temp_dir(name);
  x.r = run_plan(plan_in(x.dir), x.dir);
  return x;
}

// The report's row of a parameter in the first stage whose name starts with `stage_prefix`.
inline const nlohmann::json& report_row(const nlohmann::json& report, const std::string& name,
                                        const std::string& stage_prefix) {
  for (const auto& p : report["parameters"])
    if (p["name"] == name && p["stage"].get<std::string>().rfind(stage_prefix, 0) == 0) return p;
  throw std::runtime_error("no report row " + name + " / " + stage_prefix);
}

}  // namespace reprotest
