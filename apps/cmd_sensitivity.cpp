// tilth sensitivity job.json --out DIR: local elasticities at the start values (or at a finished
// fit's values with --at FITDIR) and Morris screening over the bounds; writes DIR/sensitivity.json.
#include <filesystem>
#include <iomanip>
#include <iostream>

#include "command.hpp"
#include "executor_setup.hpp"
#include "tilth/calibration/builtin_simulators.hpp"
#include "tilth/calibration/executors.hpp"
#include "tilth/calibration/fit/fit_result.hpp"
#include "tilth/calibration/sensitivity/sensitivity.hpp"

namespace {
using namespace tilth::calibration;

struct SensArgs {
  std::string job, out, at, store;
  int threads = 0, trajectories = 10, levels = 4;
  std::uint64_t seed = 0;
  bool quiet = false;
};

int run(const SensArgs& a) {
  register_builtin_simulators();
  if (tilth::app::ran_as_mpi_worker()) return 0;
  const Job job = load_job(a.job);
  ParameterMap at = job.parameters.start_values();
  if (!a.at.empty()) {
    const auto fitted = read_fit_directory(a.at).fit.values();
    for (auto& [k, v] : at)
      if (fitted.count(k)) v = fitted.at(k);
  }
  std::filesystem::create_directories(a.out);
  ExecutorOptions eo = tilth::app::executor_options(a.threads, a.quiet);
  eo.store_path = tilth::app::store_option_path(a.store, a.out);
  eo.resume = true;  // a sensitivity run reuses whatever the store already knows
  auto ex = make_executor(eo);
  const auto e = local_elasticities(job, at, *ex);
  const auto m = morris_screening(job, *ex, a.trajectories, a.levels, a.seed ? a.seed : job.seed);
  write_file_atomically((std::filesystem::path(a.out) / "sensitivity.json").string(), sensitivity_to_json(job, e, m).dump(1) + "\n");
  if (!a.quiet) {
    std::cout << "Morris screening (" << m.trajectories << " trajectories, " << m.levels << " levels; effects in σ per unit-box step)\n";
    for (std::size_t j = 0; j < m.parameters.size(); ++j)
      std::cout << "  " << std::left << std::setw(14) << m.parameters[j] << " mu* " << std::setw(11) << m.mu_star[j] << " sigma "
                << m.sigma[j] << "\n";
  }
  return 0;
}

tilth::app::Registration reg{{"sensitivity", "Compute local elasticities and Morris screening of a job's parameters",
                              [](CLI::App& sub) {
                                auto a = std::make_shared<SensArgs>();
                                sub.add_option("job", a->job, "Screen this job file (JSON)")->required()->check(CLI::ExistingFile);
                                sub.add_option("--out,-o", a->out, "Write sensitivity.json into this directory")->required();
                                sub.add_option("--at", a->at, "Take the elasticities at the fitted values of this `tilth fit` output directory");
                                sub.add_option("--trajectories,-r", a->trajectories, "Walk this many Morris trajectories")->check(CLI::Range(2, 100000));
                                sub.add_option("--levels", a->levels, "Use this many Morris grid levels (even)")->check(CLI::Range(2, 1000));
                                sub.add_option("--seed", a->seed, "Seed the trajectories with this number (default: the job's)");
                                sub.add_option("--threads,-j", a->threads, "Run this many threads (0 = all cores)");
                                sub.add_option("--store", a->store, "Keep the runs in this run-store directory (default DIR/store; 'none' = no store)");
                                sub.add_flag("--quiet,-q", a->quiet, "Print no summary");
                                return std::function<int()>([a] { return run(*a); });
                              }}};
}  // namespace
