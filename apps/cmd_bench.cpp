// tilth bench WORK: solver benchmarks.
//  - soilbin: the work of tests/bench/liggghts/in.soilbin (shipped as
//    solver/scenarios/soilbin_liggghts.json), timed per phase, printed as JSON
//    (tests/bench/compare_liggghts.sh runs it next to LIGGGHTS).
//  - soilbin-bonded: the paper's bonded soil bin (issue 4), one cut per speed at a fidelity
//    (default paper, 0.8 ... 4.1 m/s), wall time and particle-steps/s per speed; then, unless
//    --no-reduced, one speed at reduced fidelity timed from a fresh settle (settle + cut).
//  - scaling: the soilbin work at several ball counts, and 1 against N threads
//    (cmd_bench_scaling.cpp).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "bench_scaling.hpp"
#include "command.hpp"
#include "tilth/solver/scenario.hpp"
#include "tilth/solver/scenarios/soil_bin.hpp"
#include "tilth/solver/stl.hpp"

namespace {

using nlohmann::json;

json& stage_named(json& j, const std::string& name) {
  for (auto& s : j.at("stages"))
    if (s.value("name", "") == name) return s;
  throw std::invalid_argument("scenario has no stage named \"" + name + "\"");
}

struct BondedOpts {
  std::string fidelity = "paper", damping = "paper", cache;
  std::vector<double> speeds{0.8, 1.1, 1.5, 2.1, 2.8, 4.1};
  double depth = 0.25, reduced_speed = 2.1;
  bool bonds = true, no_reduced = false;
};

// A fresh settled-specimen cache (so settling is timed) unless the user gave one.
std::string bench_cache(const std::string& given, const std::string& tag, long long seed) {
  if (!given.empty()) return given;
  const auto dir = std::filesystem::temp_directory_path() / ("tilth-bench-" + tag + "-" + std::to_string(seed));
  std::filesystem::remove_all(dir);
  return dir.string();
}

// One cut per speed; returns the wall time of settling (once, if not cached) plus all cuts.
double bonded_series(const BondedOpts& o, const std::string& fidelity, const std::vector<double>& speeds, int threads,
                     long long seed, const std::string& cache) {
  using namespace tilth::solver;
  double total = 0.0;
  std::printf("%-9s %-8s %8s %7s %9s %10s %12s %10s %8s %8s %s\n", "fidelity", "v[m/s]", "balls", "steps", "cut_s",
              "settle_s", "pstep/s", "draft_N", "se_N", "broken", "steady");
  for (double v : speeds) {
    nlohmann::json j = {{"fidelity", fidelity}, {"speed_m_s", v}, {"depth_m", o.depth}, {"seed", seed},
                        {"threads", threads}, {"cache_dir", cache}, {"effects", {{"damping_line", o.damping}}},
                        {"bonds", {{"enabled", o.bonds}}}};
    const SoilBinSpec s = soil_bin_spec_from_json(j, "bench soilbin-bonded");
    const SoilBinResult r = run_soil_bin(s);
    const double ps = static_cast<double>(r.balls) * static_cast<double>(r.cut_steps) / r.cut_wall_s;
    const double settle = r.specimen_from_cache ? 0.0 : r.settle_wall_s;
    total += r.cut_wall_s + settle;
    const double broken = std::isnan(r.bonds_broken_fraction) ? 0.0 : r.bonds_broken_fraction;
    if (r.steady)
      std::printf("%-9s %-8.2f %8zu %7lld %9.2f %10.2f %12.3e %10.1f %8.1f %8.3f yes\n", fidelity.c_str(), v, r.balls,
                  static_cast<long long>(r.cut_steps), r.cut_wall_s, settle, ps, r.draft_N, r.draft_se, broken);
    else
      std::printf("%-9s %-8.2f %8zu %7lld %9.2f %10.2f %12.3e %10s %8s %8.3f no: %s\n", fidelity.c_str(), v, r.balls,
                  static_cast<long long>(r.cut_steps), r.cut_wall_s, settle, ps, "-", "-", broken, r.steady_note.c_str());
    std::fflush(stdout);
  }
  std::printf("%s total wall time (settling once + %zu cut%s): %.1f s, threads %d\n", fidelity.c_str(), speeds.size(),
              speeds.size() == 1 ? "" : "s", total, threads);
  return total;
}

tilth::app::Registration reg{{"bench", "Time the solver on a benchmark (soilbin: the LIGGGHTS in.soilbin work; soilbin-bonded: the paper's bonded soil bin per speed; scaling: the soilbin work at several ball counts)", [](CLI::App& sub) {
  struct Opts {
    std::string work = "soilbin";
    std::string scenario = std::string(TILTH_SOURCE_DIR) + "/solver/scenarios/soilbin_liggghts.json";
    int threads = 2;
    long long seed = 1, settle = 25000, cut = 12500;
    double v = 1.0, c = 5.0;
    bool series = false;
    std::string out, tool_stl;
    BondedOpts bonded;
    tilth::app::ScalingOpts scaling;
  };
  auto o = std::make_shared<Opts>();
  sub.add_option("work", o->work, "Run this benchmark: soilbin (the LIGGGHTS in.soilbin work), soilbin-bonded (the paper's bonded bin) or scaling (the soilbin work at several ball counts)")
      ->check(CLI::IsMember({"soilbin", "soilbin-bonded", "scaling"}))->capture_default_str();
  sub.add_option("--scenario", o->scenario, "Time this scenario file")->capture_default_str();
  sub.add_option("--threads", o->threads, "Use this many OpenMP threads")->check(CLI::PositiveNumber)->capture_default_str();
  sub.add_option("--seed", o->seed, "Seed the particle insertion with this number")->check(CLI::NonNegativeNumber)->capture_default_str();
  CLI::Option* settle_opt = sub.add_option("--settle-steps", o->settle, "Settle for this many steps (scaling: default 4000)")->check(CLI::NonNegativeNumber)->capture_default_str();
  CLI::Option* cut_opt = sub.add_option("--cut-steps", o->cut, "Cut for this many steps (scaling: default 1000)")->check(CLI::PositiveNumber)->capture_default_str();
  sub.add_option("--v", o->v, "Move the tool at this speed [m/s]")->check(CLI::PositiveNumber)->capture_default_str();
  sub.add_option("--c", o->c, "Set the viscous damping c [Ns/m], normal and shear")->check(CLI::NonNegativeNumber)->capture_default_str();
  sub.add_flag("--series", o->series, "Include the tool force time series");
  sub.add_option("--write-tool-stl", o->tool_stl, "Write the scenario's tool mesh as an ASCII STL to this file and exit");
  sub.add_option("--out", o->out, "Write VTK snapshots of the final state to this directory");
  auto& b = o->bonded;
  const std::string only = " (soilbin-bonded only)";
  sub.add_option("--fidelity", b.fidelity, "Run at the paper's sizes (paper) or reduced ones (reduced)" + only)->check(CLI::IsMember({"paper", "reduced"}))->capture_default_str();
  sub.add_option("--speeds", b.speeds, "Cut at these tool speeds [m/s], each > 0" + only)->capture_default_str();
  sub.add_option("--depth", b.depth, "Cut at this working depth [m]" + only)->capture_default_str();
  sub.add_option("--damping", b.damping, "Use this damping law: paper (c = max(0, 31.5 - 13.6 v)) or off" + only)
      ->check(CLI::IsMember({"paper", "off"}))->capture_default_str();
  sub.add_option("--bonds", b.bonds, "Switch the parallel bonds on (the paper's final values) or off" + only)->capture_default_str();
  sub.add_option("--cache-dir", b.cache, "Keep settled specimens in this directory (default: a fresh temporary one, so settling is timed)" + only);
  sub.add_option("--reduced-speed", b.reduced_speed, "Time the one-speed reduced-fidelity run at this speed [m/s]" + only)
      ->check(CLI::PositiveNumber)->capture_default_str();
  sub.add_flag("--no-reduced", b.no_reduced, "Skip the one-speed reduced-fidelity timing" + only);
  tilth::app::add_scaling_options(sub, o->scaling);
  return [o, settle_opt, cut_opt]() {
    using namespace tilth::solver;
    if (o->work == "scaling") {
      // The step counts are shared with soilbin, whose defaults are a full settle and cut.
      tilth::app::ScalingOpts so = o->scaling;
      if (settle_opt->count() > 0) so.settle = o->settle;
      if (cut_opt->count() > 0) so.cut = o->cut;
      return tilth::app::run_bench_scaling(so, o->scenario, o->threads, o->seed, o->v, o->c);
    }
    if (o->work == "soilbin-bonded") {
      const BondedOpts& bo = o->bonded;
      bonded_series(bo, bo.fidelity, bo.speeds, o->threads, o->seed, bench_cache(bo.cache, "soilbin-" + bo.fidelity, o->seed));
      // The reduced one-speed timing always settles afresh (its own cache), so it is settle + cut.
      if (!bo.no_reduced && bo.fidelity != "reduced")
        bonded_series(bo, "reduced", {bo.reduced_speed}, o->threads, o->seed, bench_cache("", "soilbin-reduced", o->seed));
      return 0;
    }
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
