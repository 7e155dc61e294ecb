#pragma once
// Runs one simulation in a forked child process, so a simulation that crashes (abort, segfault,
// SIGKILL, out-of-memory kill) or hangs past a timeout takes down only the child.
#include <string>

#include "tilth/calibration/simulation.hpp"

namespace tilth::calibration {

struct ForkedOutcome {
  SimulationResult result;  // meaningful when !crashed
  bool crashed = false;     // the child died, hung past the timeout or sent garbage
  std::string reason;       // e.g. "killed by signal 6 (Aborted)"
};

// timeout_s <= 0: wait as long as it takes. The caller must not have started OpenMP threads
// (libgomp is not fork-safe); MPI worker ranks never run simulations in-process.
ForkedOutcome run_in_forked_child(const SimulationRequest& request, int threads, double timeout_s);

}  // namespace tilth::calibration
