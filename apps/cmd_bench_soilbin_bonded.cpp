// tilth bench-soilbin-bonded: the bonded soil bin (issue 4) at a fidelity, one cut per speed, with
// wall time and particle-steps per second per speed (the settling, done once and cached, is timed
// separately). `tilth bench soilbin` (cmd_bench.cpp) is the LIGGGHTS in.soilbin comparison; this is
// the paper's scenario.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "tilth/solver/scenarios/soil_bin.hpp"

namespace {

tilth::app::Registration reg{{"bench-soilbin-bonded", "Benchmark of the bonded soil bin: wall time and particle-steps/s per speed", [](CLI::App& sub) {
  struct Opts {
    std::string fidelity = "paper", damping = "paper", cache;
    std::vector<double> speeds{0.8, 1.1, 1.5, 2.1, 2.8, 4.1};
    int threads = 2;
    long long seed = 1;
    double depth = 0.25;
    bool bonds = true;
  };
  auto o = std::make_shared<Opts>();
  sub.add_option("--fidelity", o->fidelity, "paper or reduced")->check(CLI::IsMember({"paper", "reduced"}))->capture_default_str();
  sub.add_option("--speeds", o->speeds, "tool speeds [m/s]")->capture_default_str();
  sub.add_option("--depth", o->depth, "working depth [m]")->capture_default_str();
  sub.add_option("--damping", o->damping, "damping law: paper (c = max(0, 31.5 - 13.6 v)) or off")->check(CLI::IsMember({"paper", "off"}))->capture_default_str();
  sub.add_option("--bonds", o->bonds, "parallel bonds on (the paper's final values)")->capture_default_str();
  sub.add_option("--threads", o->threads, "OpenMP threads")->check(CLI::PositiveNumber)->capture_default_str();
  sub.add_option("--seed", o->seed, "packing seed")->check(CLI::NonNegativeNumber)->capture_default_str();
  sub.add_option("--cache-dir", o->cache, "settled-specimen cache (default: a fresh temporary directory, so settling is timed)");
  return [o]() {
    using namespace tilth::solver;
    std::string cache = o->cache;
    if (cache.empty()) {
      cache = (std::filesystem::temp_directory_path() / ("tilth-bench-soilbin-" + std::to_string(o->seed))).string();
      std::filesystem::remove_all(cache);
    }
    double total = 0.0;
    std::printf("%-8s %8s %7s %10s %12s %14s %10s %s\n", "v[m/s]", "balls", "steps", "cut_s", "settle_s", "pstep/s", "draft_N", "steady");
    for (double v : o->speeds) {
      nlohmann::json j = {{"fidelity", o->fidelity}, {"speed_m_s", v}, {"depth_m", o->depth}, {"seed", o->seed},
                          {"threads", o->threads}, {"cache_dir", cache}, {"damping", o->damping},
                          {"bonds", {{"enabled", o->bonds}}}};
      const SoilBinSpec s = soil_bin_spec_from_json(j, "bench-soilbin-bonded");
      const SoilBinResult r = run_soil_bin(s);
      const double ps = static_cast<double>(r.balls) * static_cast<double>(r.cut_steps) / r.cut_wall_s;
      total += r.cut_wall_s + (r.specimen_from_cache ? 0.0 : r.settle_wall_s);
      std::printf("%-8.2f %8zu %7lld %10.2f %12.2f %14.3e %10.1f %s\n", v, r.balls, static_cast<long long>(r.cut_steps), r.cut_wall_s,
                  r.specimen_from_cache ? 0.0 : r.settle_wall_s, ps, r.steady ? r.draft_N : 0.0, r.steady ? "yes" : r.steady_note.c_str());
      std::fflush(stdout);
    }
    std::printf("total wall time (settling once + all cuts): %.1f s, threads %d, fidelity %s\n", total, o->threads, o->fidelity.c_str());
    return 0;
  };
}}};

}  // namespace
