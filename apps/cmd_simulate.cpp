// tilth simulate SCENARIO.json: runs a solver scenario file (schema: docs/solver.md): a generic
// scenario (balls, walls, stages), a static test ("kind": "shear_box" / "triaxial") or a soil bin
// ("kind": "soil_bin").
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "command.hpp"
#include "tilth/solver/scenario.hpp"
#include "tilth/solver/scenarios/soil_bin.hpp"
#include "tilth/solver/scenarios/static_scenario.hpp"

namespace {

// DIR/result.json (the directory is created).
void write_result(const std::string& out_dir, const nlohmann::json& result) {
  std::filesystem::create_directories(out_dir);
  const auto path = std::filesystem::path(out_dir) / "result.json";
  std::ofstream f(path);
  f << result.dump(2) << "\n";
  if (!f) throw std::runtime_error("cannot write " + path.string());
}

tilth::app::Registration reg{{"simulate", "Run a DEM scenario file (JSON) and write its results", [](CLI::App& sub) {
  struct Opts {
    std::string scenario, out, checkpoint;
    int threads = 0;
    long long vtk_every = -1;
    bool series = false;
  };
  auto o = std::make_shared<Opts>();
  sub.add_option("scenario", o->scenario, "Run this scenario file (JSON)")->required();
  sub.add_option("--out", o->out, "Write result.json and vtk/ snapshots into this directory");
  sub.add_option("--threads", o->threads, "Use this many OpenMP threads (default: the scenario's)")->check(CLI::NonNegativeNumber);
  sub.add_option("--vtk-every", o->vtk_every, "Write a VTK snapshot every this many steps (default: the scenario's; 0 = none)")
      ->check(CLI::NonNegativeNumber);
  sub.add_option("--checkpoint", o->checkpoint, "Write an HDF5 checkpoint of the final state to this file");
  sub.add_flag("--series", o->series, "Include the recorded force series in the printed JSON");
  return [o]() {
    using namespace tilth::solver;
    const nlohmann::json j = read_json_file(o->scenario);
    if (is_static_scenario(j)) {
      // Shear box / triaxial: curves as CSV and result.json in --out; progress and the σ–τ line on stderr.
      if (!o->checkpoint.empty() || o->vtk_every > 0)
        throw std::invalid_argument(o->scenario + ": --checkpoint and --vtk-every do not apply to a " +
                                    j.at("kind").get<std::string>() + " scenario");
      const StaticScenario sc = parse_static_scenario(j, o->scenario);
      StaticRunSettings st;
      st.out_dir = o->out;
      st.threads = o->threads;
      st.with_series = o->series;
      std::cout << run_static_scenario(sc, st, &std::cerr).dump(2) << std::endl;
      return 0;
    }
    if (j.is_object() && j.contains("kind") && j.at("kind") == "soil_bin") {
      // Soil bin: settle (or load the cached specimen) and cut; draft over the steady state.
      if (!o->checkpoint.empty() || o->vtk_every > 0)
        throw std::invalid_argument(o->scenario + ": --checkpoint and --vtk-every do not apply to a soil_bin scenario");
      nlohmann::json spec_json = j;  // --threads overrides the file's
      if (o->threads > 0) spec_json["threads"] = o->threads;
      const SoilBinResult r = run_soil_bin(soil_bin_spec_from_json(spec_json, o->scenario));
      if (!o->out.empty()) write_result(o->out, r.to_json(true));
      std::cout << r.to_json(o->series).dump(2) << std::endl;
      if (!r.steady) {
        std::cerr << o->scenario << ": the draft reached no steady state (" << r.steady_note << "); it is not averaged\n";
        return 3;
      }
      return 0;
    }
    const Scenario sc = parse_scenario(j, o->scenario);
    RunSettings rs;
    rs.out_dir = o->out;
    rs.threads = o->threads;
    rs.vtk_every = o->vtk_every;
    rs.checkpoint_path = o->checkpoint;
    const ScenarioResult r = run_scenario(sc, rs);
    if (!o->out.empty()) write_result(o->out, r.to_json(true));
    std::cout << r.to_json(o->series).dump(2) << std::endl;
    return 0;
  };
}}};

}  // namespace
