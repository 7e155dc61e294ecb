// tilth demo: a settle-and-cut run of a small cohesionless soil bin
// (solver/scenarios/demo_soilbin.json). Prints the tool force, writes result.json and VTK snapshots.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "command.hpp"
#include "tilth/solver/scenario.hpp"

namespace {

tilth::app::Registration reg{{"demo", "Settle and cut a small soil bin: print the tool force, write JSON and VTK", [](CLI::App& sub) {
  struct Opts {
    std::string out = "out/demo";
    std::string scenario = std::string(TILTH_SOURCE_DIR) + "/solver/scenarios/demo_soilbin.json";
    int threads = 0;
  };
  auto o = std::make_shared<Opts>();
  sub.add_option("--out", o->out, "Write result.json and vtk/ into this directory")->capture_default_str();
  sub.add_option("--scenario", o->scenario, "Run this scenario file")->capture_default_str();
  sub.add_option("--threads", o->threads, "Use this many OpenMP threads (default: the scenario's)")->check(CLI::NonNegativeNumber);
  return [o]() {
    using namespace tilth::solver;
    const Scenario sc = load_scenario(o->scenario);
    RunSettings rs;
    rs.out_dir = o->out;
    rs.threads = o->threads;
    std::cout << "demo: " << sc.name << " (" << o->scenario << ")\n" << std::flush;
    const ScenarioResult r = run_scenario(sc, rs);
    for (const auto& s : r.stages) {
      std::printf("  stage %-8s %7lld steps  %6.1f s  %5.2f M particle-steps/s\n", s.name.c_str(),
                  static_cast<long long>(s.steps), s.wall_s, s.particle_steps_per_second / 1e6);
      if (!s.record_wall.empty())
        std::printf("  tool force over the last %.2f m of travel: Fx = %.1f N (draft %.1f N), Fz = %.1f N\n",
                    s.window_travel_m, s.mean_force.x(), -s.mean_force.x(), s.mean_force.z());
    }
    const auto path = std::filesystem::path(o->out) / "result.json";
    std::ofstream f(path);
    f << r.to_json(true).dump(2) << "\n";
    if (!f) throw std::runtime_error("cannot write " + path.string());
    std::cout << "  wrote " << path.string() << " and " << (std::filesystem::path(o->out) / "vtk").string()
              << "/ (open balls_*.vtk, walls_*.vtk in ParaView; Glyph by 'radius')\n";
    return 0;
  };
}}};

}  // namespace
