// tilth bench-static: wall time of the static tests at the paper's sizes (issue 3's benchmark):
// the direct shear-box series at four normal stresses (2016 balls, Table 1) and one triaxial test
// (0.4 x 0.4 x 0.8 m, Table 2 static column). The specimen cache starts empty, so the first shear
// box and the triaxial test include generating their specimen (the other three stresses reuse the
// shear box's: same inputs and seed). Not a test: prints a table and the totals.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "tilth/solver/scenarios/shear_box.hpp"
#include "tilth/solver/scenarios/triaxial.hpp"

namespace {

tilth::app::Registration reg{{"bench-static", "Time the shear-box series (4 normal stresses) and one triaxial test at the paper's sizes", [](CLI::App& sub) {
  struct Opts {
    std::string fidelity = "paper";
    std::vector<double> stresses{20e3, 40e3, 60e3, 80e3};
    double confining = 48698.0;
    int threads = 1;  // on this shared 2-core machine 2 threads ran slower than 1 under load
    long long seed = 1;
    bool no_triaxial = false;
  };
  auto o = std::make_shared<Opts>();
  sub.add_option("--fidelity", o->fidelity, "Run at the paper's sizes (paper) or reduced ones (reduced)")->check(CLI::IsMember({"paper", "reduced"}))->capture_default_str();
  sub.add_option("--stresses", o->stresses, "Shear the box at these normal stresses [Pa]")->capture_default_str();
  sub.add_option("--confining", o->confining, "Confine the triaxial specimen at this stress [Pa]")->check(CLI::PositiveNumber)->capture_default_str();
  sub.add_option("--threads", o->threads, "Use this many OpenMP threads")->check(CLI::PositiveNumber)->capture_default_str();
  sub.add_option("--seed", o->seed, "Seed the specimens with this number")->check(CLI::NonNegativeNumber)->capture_default_str();
  sub.add_flag("--no-triaxial", o->no_triaxial, "Time only the shear-box series");
  return [o]() {
    using namespace tilth::solver;
    const auto cache = std::filesystem::temp_directory_path() / ("tilth-bench-static-" + std::to_string(o->seed));
    std::filesystem::remove_all(cache);  // time specimen generation too
    std::printf("%-10s %-9s %10s %7s %8s %9s %12s %10s %9s %s\n", "test", "fidelity", "stress[Pa]", "balls", "bonds",
                "steps", "peak[Pa]", "I", "wall[s]", "specimen");
    double series = 0.0;
    for (double sigma : o->stresses) {
      ShearBoxSpec s;
      s.fidelity = o->fidelity;
      s.normal_stress = sigma;
      s.threads = o->threads;
      s.seed = static_cast<std::uint64_t>(o->seed);
      s.cache_dir = cache.string();
      s.keep_series = false;
      const ShearBoxResult r = run_shear_box(s);
      series += r.wall_s;
      std::printf("%-10s %-9s %10.0f %7zu %8zu %9lld %12.1f %10.2e %9.2f %s\n", "shear_box", o->fidelity.c_str(), sigma,
                  r.balls, r.bonds, static_cast<long long>(r.steps), r.peak_shear, r.inertial_number, r.wall_s,
                  r.specimen_from_cache ? "cached" : "generated");
      std::fflush(stdout);
    }
    std::printf("shear-box series (%zu normal stresses, %s): %.1f s wall, %d threads\n", o->stresses.size(),
                o->fidelity.c_str(), series, o->threads);
    if (!o->no_triaxial) {
      TriaxialSpec t;
      t.fidelity = o->fidelity;
      t.confining = o->confining;
      t.threads = o->threads;
      t.seed = static_cast<std::uint64_t>(o->seed);
      t.cache_dir = cache.string();
      t.keep_series = false;
      const TriaxialResult r = run_triaxial(t);
      std::printf("%-10s %-9s %10.0f %7zu %8zu %9lld %12.1f %10.2e %9.2f %s\n", "triaxial", o->fidelity.c_str(),
                  o->confining, r.balls, r.bonds, static_cast<long long>(r.steps), r.peak_deviator, r.inertial_number,
                  r.wall_s, r.specimen_from_cache ? "cached" : "generated");
      std::printf("triaxial test (%s): %.1f s wall, %d threads\n", o->fidelity.c_str(), r.wall_s, o->threads);
    }
    std::filesystem::remove_all(cache);
    return 0;
  };
}}};

}  // namespace
