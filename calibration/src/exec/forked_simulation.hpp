#pragma once
// Runs one simulation in a forked child process, so a simulation that crashes (abort, segfault,
// SIGKILL, out-of-memory kill) or hangs past a timeout takes down only the child.
#include <functional>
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
// `heartbeat` (may be empty) is called about every `heartbeat_s` seconds while the child runs.
ForkedOutcome run_in_forked_child(const SimulationRequest& request, int threads, double timeout_s,
                                  const std::function<void()>& heartbeat = {}, double heartbeat_s = 1.0);

}  // namespace tilth::calibration
