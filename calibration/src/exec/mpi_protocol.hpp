#pragma once
// The master–worker wire protocol: JSON text messages on MPI_COMM_WORLD.
//   master → worker  kTagTask   {"id", "request": SimulationRequest JSON, "threads", "timeout_s"}
//   worker → master  kTagResult {"id", "result": SimulationResult JSON, "crashed": bool, "reason"}
//   worker → master  kTagHeartbeat "" about every second while a simulation runs (liveness)
//   master → worker  kTagStop   "" (the job is over)
//   worker → master  kTagBye    "" (stopped; waiting for kTagFinal)
//   master → worker  kTagFinal  "finalize" | "exit" (leave run_mpi_worker; see below)
//
// Why the two-step stop: MPI_Finalize in Open MPI 4.1 is a PMIx fence over every process of the
// job. When a rank has died (survivable only under `mpirun --enable-recovery`; there is no ULFM
// here), that fence can wait on the dead process for ever (the mechanism Open MPI's developers
// describe in open-mpi/ompi#9434 for PRTE), and here it hangs intermittently (measured: 3 of 20
// runs of a 3-rank program; 6 of 20 runs of `mpi-selftest --kill-worker-once-dir`). So rank 0
// first asks every worker it has not given up on to stop and waits for each one's kTagBye (a busy
// worker's heartbeats extend its wait); only when every worker answered and no rank died does
// anybody call MPI_Finalize. Otherwise every survivor leaves without it, which
// `mpirun --enable-recovery` accepts (exit status 0, 20 of 20 runs); without --enable-recovery a
// dead rank has already ended the job.
#include <string>

namespace tilth::calibration::mpi_wire {

constexpr int kTagTask = 101;
constexpr int kTagResult = 102;
constexpr int kTagStop = 103;
constexpr int kTagHeartbeat = 104;
constexpr int kTagBye = 105;
constexpr int kTagFinal = 106;

void send_text(int dest, int tag, const std::string& text);
// Blocks for the next message from `source` (MPI_ANY_SOURCE allowed) with `tag` (MPI_ANY_TAG
// allowed); returns its text and sets the actual source and tag.
std::string receive_text(int source, int tag, int* actual_source, int* actual_tag);

// Non-blocking: if a message from `source` with `tag` is waiting, receives it and returns true.
bool try_receive_text(int source, int tag, std::string* text, int* actual_source, int* actual_tag);

// Rank 0: a worker rank that died (or fell silent) is remembered for the rest of the process:
// it gets no more messages, and at exit nobody calls MPI_Finalize.
void note_rank_dead(int rank);
bool rank_known_dead(int rank);

// Rank 0's side of shutdown (once, at exit): the kTagStop / kTagBye / kTagFinal handshake above.
// Returns true when every worker answered and no rank died, i.e. MPI_Finalize is safe.
bool stop_workers();

// A worker's side: after kTagFinal "exit" the process must leave without MPI_Finalize.
void skip_finalize_at_exit();

}  // namespace tilth::calibration::mpi_wire
