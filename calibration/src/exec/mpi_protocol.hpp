#pragma once
// The master–worker wire protocol: JSON text messages on MPI_COMM_WORLD.
//   master → worker  kTagTask   {"id", "request": SimulationRequest JSON, "threads", "timeout_s"}
//   worker → master  kTagResult {"id", "result": SimulationResult JSON, "crashed": bool, "reason"}
//   worker → master  kTagHeartbeat "" about every second while a simulation runs (liveness)
//   master → worker  kTagStop   "" (leave run_mpi_worker)
#include <string>

namespace tilth::calibration::mpi_wire {

constexpr int kTagTask = 101;
constexpr int kTagResult = 102;
constexpr int kTagStop = 103;
constexpr int kTagHeartbeat = 104;

void send_text(int dest, int tag, const std::string& text);
// Blocks for the next message from `source` (MPI_ANY_SOURCE allowed) with `tag` (MPI_ANY_TAG
// allowed); returns its text and sets the actual source and tag.
std::string receive_text(int source, int tag, int* actual_source, int* actual_tag);

// Non-blocking: if a message from `source` with `tag` is waiting, receives it and returns true.
bool try_receive_text(int source, int tag, std::string* text, int* actual_source, int* actual_tag);

// Rank 0's side of shutdown: tells every worker to stop (once). Called at exit.
void stop_workers();

}  // namespace tilth::calibration::mpi_wire
