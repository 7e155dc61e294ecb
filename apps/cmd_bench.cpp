// tilth bench soilbin: the work of ../shared/bench/liggghts/in.soilbin (shipped as
// solver/scenarios/soilbin_liggghts.json), timed per phase, printed as JSON.
#include <iostream>
#include <string>

#include "command.hpp"
#include "tilth/solver/scenario.hpp"
#include "tilth/solver/stl.hpp"

namespace {

using nlohmann::json;

json& stage_named(json& j, const std::string& name) {
  for (auto& s : j.at("stages"))
    if (s.value("name", "") == name) return s;
  throw std::invalid_argument("scenario has no stage named \"" + name + "\"");
}

tilth::app::Registration reg{{"bench", "Benchmarks of the solver (soilbin: the LIGGGHTS in.soilbin work)", [](CLI::App& sub) {
  struct Opts {
    std::string work = "soilbin";
    std::string scenario = std::string(TILTH_SOURCE_DIR) + "/solver/scenarios/soilbin_liggghts.json";
    int threads = 2;
    long long seed = 1, settle = 25000, cut = 12500;
    double v = 1.0, c = 5.0;
    bool series = false;
    std::string out, tool_stl;
  };
  auto o = std::make_shared<Opts>();
  sub.add_option("work", o->work, "benchmark to run")->check(CLI::IsMember({"soilbin"}))->capture_default_str();
  sub.add_option("--scenario", o->scenario, "scenario file to time")->capture_default_str();
  sub.add_option("--threads", o->threads, "OpenMP threads")->check(CLI::PositiveNumber)->capture_default_str();
  sub.add_option("--seed", o->seed, "insertion seed")->check(CLI::NonNegativeNumber)->capture_default_str();
  sub.add_option("--settle-steps", o->settle, "settling steps")->check(CLI::NonNegativeNumber)->capture_default_str();
  sub.add_option("--cut-steps", o->cut, "cutting steps")->check(CLI::PositiveNumber)->capture_default_str();
  sub.add_option("--v", o->v, "tool speed [m/s]")->check(CLI::PositiveNumber)->capture_default_str();
  sub.add_option("--c", o->c, "viscous damping c [Ns/m], normal and shear")->check(CLI::NonNegativeNumber)->capture_default_str();
  sub.add_flag("--series", o->series, "include the tool force time series");
  sub.add_option("--write-tool-stl", o->tool_stl, "only write the scenario's tool mesh as an ASCII STL and exit");
  sub.add_option("--out", o->out, "directory for VTK snapshots of the final state (optional)");
  return [o]() {
    using namespace tilth::solver;
    json j = read_json_file(o->scenario);
    j["threads"] = o->threads;
    j["seed"] = o->seed;
    j["contact"]["cn"] = o->c;
    j["contact"]["cs"] = o->c;
    stage_named(j, "settle")["steps"] = o->settle;
    json& cut = stage_named(j, "cut");
    cut["steps"] = o->cut;
    cut["wall_velocity"]["tool"] = {o->v, 0.0, 0.0};
    const Scenario sc = parse_scenario(j, o->scenario);
    if (!o->tool_stl.empty()) {
      for (const auto& w : sc.walls)
        if (w.wall.name == "tool") {
          save_stl_ascii(w.wall.mesh, o->tool_stl, "tool");
          std::cout << "wrote " << o->tool_stl << "\n";
          return 0;
        }
      throw std::invalid_argument(o->scenario + ": no wall named \"tool\"");
    }
    RunSettings rs;
    rs.out_dir = o->out;
    rs.vtk_every = 0;
    const ScenarioResult r = run_scenario(sc, rs);
    json out;
    for (const auto& s : r.stages) {
      json st = {{"particle_steps_per_second", s.particle_steps_per_second}, {"wall_s", s.wall_s}, {"steps", s.steps},
                 {"rebuilds", s.rebuilds}, {"pairs", s.pairs}, {"touching_pairs", s.touching},
                 {"phase_s", {{"kick_drift", s.phases.kick_drift}, {"rebuild", s.phases.rebuild},
                              {"pair_forces", s.phases.pair_forces}, {"parts", s.phases.parts},
                              {"wall_forces", s.phases.wall_forces}, {"kick", s.phases.kick}}}};
      if (!s.record_wall.empty()) {
        st["mean_force_x_N"] = s.mean_force.x();
        st["mean_force_z_N"] = s.mean_force.z();
        st["mean_window_m"] = s.window_travel_m;
        if (o->series) st["series"] = {{"travel_m", s.travel}, {"fx_N", s.fx}, {"fz_N", s.fz}};
      }
      out[s.name] = st;
    }
    out["balls"] = r.balls;
    out["dt_s"] = r.dt;
    out["threads"] = r.threads;
    out["seed"] = r.seed;
    out["v_m_s"] = o->v;
    out["c_Ns_m"] = o->c;
    std::cout << out.dump(2) << std::endl;
    return 0;
  };
}}};

}  // namespace
