// Worker ranks: receive a task, run it in a forked child, report the outcome, until told to stop.
#include <mpi.h>

#include <stdexcept>
#include <string>

#include "forked_simulation.hpp"
#include "mpi_protocol.hpp"
#include "tilth/calibration/executors.hpp"

namespace tilth::calibration {

void run_mpi_worker() {
  if (!mpi_active()) throw std::logic_error("run_mpi_worker: not running under mpirun with more than one rank");
  if (mpi_rank() == 0) throw std::logic_error("run_mpi_worker: rank 0 is the master, not a worker");
  for (;;) {
    int tag = 0;
    const std::string text = mpi_wire::receive_text(0, MPI_ANY_TAG, nullptr, &tag);
    if (tag == mpi_wire::kTagStop) {
      // Two-step stop (mpi_protocol.hpp): say goodbye, then learn whether MPI_Finalize is safe.
      mpi_wire::send_text(0, mpi_wire::kTagBye, "");
      int final_tag = 0;
      std::string how;
      while (final_tag != mpi_wire::kTagFinal) how = mpi_wire::receive_text(0, MPI_ANY_TAG, nullptr, &final_tag);
      if (how != "finalize") mpi_wire::skip_finalize_at_exit();
      return;
    }
    if (tag != mpi_wire::kTagTask) continue;  // nothing else is ever sent to a worker
    nlohmann::json reply;
    try {
      const nlohmann::json task = nlohmann::json::parse(text);
      reply["id"] = task.at("id");
      const SimulationRequest request = SimulationRequest::from_json(task.at("request"));
      // Heartbeats tell the master this rank is alive during long simulations.
      const ForkedOutcome outcome =
          run_in_forked_child(request, task.value("threads", 1), task.value("timeout_s", 0.0),
                              [] { mpi_wire::send_text(0, mpi_wire::kTagHeartbeat, ""); },
                              task.value("heartbeat_s", 1.0));
      reply["crashed"] = outcome.crashed;
      reply["reason"] = outcome.reason;
      if (!outcome.crashed) reply["result"] = outcome.result.to_json();
    } catch (const std::exception& e) {
      // A task this worker cannot even parse is a failure of that task, not of the worker.
      reply["crashed"] = false;
      SimulationResult failed;
      failed.error = std::string("MPI worker could not read the task: ") + e.what();
      reply["result"] = failed.to_json();
    }
    mpi_wire::send_text(0, mpi_wire::kTagResult, reply.dump());
  }
}

}  // namespace tilth::calibration
