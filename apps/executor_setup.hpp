#pragma once
// The start every simulating sub-command shares (fit, sensitivity, diagnose, synthesize,
// reproduce): MPI worker ranks leave for the worker loop, and the executor options come from the
// common --threads / --quiet / --store flags.
#include <filesystem>
#include <string>

#include "tilth/calibration/executors.hpp"

namespace tilth::app {

// Under mpirun, ranks other than 0 only run the simulations rank 0 sends them. Call after the
// simulators are registered (workers run them by name); true when this process was such a worker
// and has been told to stop, so the command returns 0 at once.
inline bool ran_as_mpi_worker() {
  if (!calibration::mpi_active() || calibration::mpi_rank() == 0) return false;
  calibration::run_mpi_worker();
  return true;
}

// The local pool's threads and whether the executor may print; store and resume are each
// command's own choice.
inline calibration::ExecutorOptions executor_options(int threads, bool quiet) {
  calibration::ExecutorOptions eo;
  eo.threads = threads;
  eo.quiet = quiet;
  return eo;
}

// The run store of a command writing into `out` with a `--store` option: as given, OUT/store
// when not given, none (empty path) for "none".
inline std::string store_option_path(const std::string& store, const std::string& out) {
  if (store == "none") return "";
  return store.empty() ? (std::filesystem::path(out) / "store").string() : store;
}

}  // namespace tilth::app
