// `tilth synthesize SPEC.json --out FILE`: a synthetic data set (stand-in for a measurement) from a
// simulator at stated parameters with seeded noise; provenance type "synthetic". Spec format:
// calibration/include/tilth/calibration/reproduce/synthesize.hpp.
#include <filesystem>
#include <iostream>
#include <string>

#include "command.hpp"
#include "executor_setup.hpp"
#include "tilth/calibration/data/dataset.hpp"
#include "tilth/calibration/executors.hpp"
#include "tilth/calibration/fit/fit_result.hpp"
#include "tilth/calibration/reproduce/standin.hpp"
#include "tilth/calibration/reproduce/synthesize.hpp"

namespace {

using namespace tilth::calibration;

struct Args {
  std::string spec, out, store;
  int threads = 0;
  bool quiet = false;
};

int run(const Args& a) {
  register_reproduce_simulators();
  if (tilth::app::ran_as_mpi_worker()) return 0;
  const nlohmann::json spec = read_json_file(a.spec);
  // The command as the user typed it (program name normalised), recorded in the provenance; no
  // time stamp or absolute path enters the file, so the same spec gives the same bytes.
  std::string command = "tilth synthesize " + a.spec + " --out " + a.out;
  if (a.threads) command += " --threads " + std::to_string(a.threads);
  if (!a.store.empty()) command += " --store " + a.store;
  if (a.quiet) command += " --quiet";
  ExecutorOptions eo = tilth::app::executor_options(a.threads, a.quiet);
  // One thread per simulation: a DEM run's last bits depend on its thread count, so the data file
  // must not depend on how many cores the machine that regenerates it has.
  eo.threads_per_simulation = 1;
  if (!a.store.empty()) {
    eo.store_path = a.store;
    eo.resume = true;  // a synthesis store is a cache: reuse it freely
  }
  auto exec = make_executor(eo);
  const SynthesisResult r = synthesize(spec, a.spec, command, *exec);
  const auto parent = std::filesystem::path(a.out).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  write_file_atomically(a.out, dataset_file_text(r.dataset));
  // Said even with --quiet: the file holds fewer specimens than its spec asked for at these points.
  for (const auto& line : r.dropped) std::cerr << "tilth synthesize: " << a.out << ": " << line << "\n";
  if (!a.quiet)
    std::cerr << "tilth synthesize: " << a.out << ": " << r.dataset["points"].size() << " entries from " << r.simulations
              << " simulation requests (" << exec->simulations_run() << " run, " << exec->cache_hits()
              << " from the store); provenance type synthetic\n";
  return 0;
}

const tilth::app::Registration reg{{"synthesize", "Generate a synthetic data set (provenance: synthetic) from a spec",
                                    [](CLI::App& sub) {
                                      auto a = std::make_shared<Args>();
                                      sub.add_option("spec", a->spec, "Follow this synthesis spec (JSON, tilth.synthesis_spec/1)")
                                          ->required()
                                          ->check(CLI::ExistingFile);
                                      sub.add_option("--out", a->out, "Write the data set to this file")->required();
                                      sub.add_option("--threads", a->threads, "Run this many threads in the local pool (0 = all cores)");
                                      sub.add_option("--store", a->store, "Use this run-store directory as a cache");
                                      sub.add_flag("--quiet", a->quiet, "Print no summary on stderr (points that left a model seed out are still named)");
                                      return [a] { return run(*a); };
                                    }}};

}  // namespace
