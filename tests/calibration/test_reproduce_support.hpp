#pragma once
// Shared by the reproduction tests: a scratch copy of experiments_data (paper/ and a reference/
// directory whose stand-in data are synthesized in-process from the committed specs), with the
// committed stand-in plan pointing at them (checksums refreshed).
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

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

// The report's statement of resolution against the paper's 5%: each row's half-width over the
// paper's value and the information factor (rel / 0.05)², recomputed from its interval; and the
// finding names exactly the parameters whose LAST row is coarser than 5%. Returns their names.
inline std::vector<std::string> check_resolution_statement(const nlohmann::json& report) {
  std::map<std::string, const nlohmann::json*> last;
  for (const auto& p : report["parameters"]) {
    const auto& rel = p["half_width_vs_paper"];
    const std::string stage = p["stage"].get<std::string>();
    const bool fitted = stage != "tied" && stage != "held" && p["identified"].get<bool>() && p["paper"].is_number();
    EXPECT_EQ(rel.is_number(), fitted) << p.dump();
    if (rel.is_number()) {
      const double half = 0.5 * (p["interval"][1].get<double>() - p["interval"][0].get<double>());
      EXPECT_NEAR(rel.get<double>(), half / std::fabs(p["paper"].get<double>()), 1e-12) << p.dump();
      if (rel.get<double>() > 0.05) {
        EXPECT_NEAR(p["information_for_5pct"].get<double>(), std::pow(rel.get<double>() / 0.05, 2), 1e-9) << p.dump();
      } else {
        EXPECT_TRUE(p["information_for_5pct"].is_null()) << p.dump();
      }
    }
    last[p["name"].get<std::string>()] = &p;
  }
  std::string finding;
  for (const auto& f : report["findings"])
    if (f.get<std::string>().rfind("These data resolve ", 0) == 0) finding = f.get<std::string>();
  std::vector<std::string> coarse;
  for (const auto& [name, p] : last) {
    const bool is_coarse = (*p)["information_for_5pct"].is_number();
    if (is_coarse) coarse.push_back(name);
    // A final value more than 5% off the paper's yet inside its interval is a miss the data cannot
    // resolve, and the finding must say so; one outside its interval is a miss the report's table flags.
    const auto& off = (*p)["relative_to_paper"];
    if (off.is_number() && std::fabs(off.get<double>()) > 0.05 && (*p)["planted_in_interval"] == true) {
      EXPECT_TRUE(is_coarse) << name << " is " << off.get<double>() * 100 << "% off inside its interval, unexplained";
    }
    EXPECT_EQ(finding.find(" " + name + (is_coarse ? "" : " ")) != std::string::npos, is_coarse)
        << name << " in: " << finding;
  }
  EXPECT_EQ(finding.empty(), coarse.empty()) << finding;
  return coarse;
}

}  // namespace reprotest
