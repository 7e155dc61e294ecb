#pragma once
// Executors: how a batch of SimulationRequests gets run.
//
//   auto exec = make_executor({.threads = 0, .store_path = out_dir + "/store", .resume = resume});
//   std::vector<SimulationResult> results = exec->run(batch);   // request order
//
// Every executor answers known requests from the run store (if one is given), runs the rest and
// records each finished run in the store as soon as it finishes, so an interrupted job restarted
// with resume=true redoes no finished run. A simulator that throws, or returns a non-finite
// observable, gives ok=false with the reason; the batch goes on.
//
// Backends:
//  - local: a thread pool. Many requests → one thread per simulation; few requests → the threads
//    are split among them (the `threads` argument of the Simulator).
//  - MPI master–worker, chosen automatically on rank 0 when launched under `mpirun -np N` (N > 1).
//
// ── MPI: every program that calls make_executor must start like this ─────────────────────────
//   int main(...) / command action:
//     if (tilth::calibration::mpi_active() && tilth::calibration::mpi_rank() != 0) {
//       tilth::calibration::register_builtin_simulators();   // workers run simulators by name
//       tilth::calibration::run_mpi_worker();                // returns when the master says stop
//       return 0;
//     }
//     ... rank 0 (or a plain run) does the real work with make_executor(...) ...
// MPI is initialised lazily, and only when the process was launched by mpirun (environment
// variable OMPI_COMM_WORLD_SIZE > 1): a plain run never touches MPI. MPI_Finalize runs at exit;
// at exit rank 0 also tells the workers to stop, so a master that fails early never strands them.
// Fault tolerance, two levels:
//  1. Workers run each simulation in a forked child process: a simulation that crashes (abort,
//     segfault, SIGKILL, out of memory) or overruns task_timeout_s kills only the child; the
//     master re-sends the task (to another worker when there is one) up to `max_attempts` times,
//     then records it as failed. Works with any mpirun.
//  2. A worker rank that dies outright (node lost, rank killed) stops sending its once-a-second
//     heartbeat; after worker_timeout_s the master re-sends its task elsewhere and never uses
//     that rank again. Open MPI 4 kills the whole job when a rank dies unless launched with
//     `mpirun --enable-recovery ...` (tested on this machine): use it for long cluster jobs.
//     After a rank death the survivors exit without MPI_Finalize, whose fence would hang
//     (src/exec/mpi_protocol.hpp says why and how the stop handshake decides).
#include <cstddef>
#include <memory>
#include <string>

#include "tilth/calibration/simulation.hpp"

namespace tilth::calibration {

struct ExecutorOptions {
  int threads = 0;                  // total threads of the local pool; 0 = hardware concurrency
  std::string store_path;           // run-store directory; empty = no store (no cache, no resume)
  bool resume = false;              // reuse an existing non-empty store (else that is an error)
  bool quiet = false;               // no messages on stderr (corrupt store entries, MPI notes)
  int threads_per_simulation = 0;   // pin threads per simulation (0 = automatic split; MPI: 1)
  int max_attempts = 3;             // MPI: a crashed simulation is tried this often in total
  double task_timeout_s = 0.0;      // MPI: kill a simulation running longer than this; 0 = never
  double worker_timeout_s = 60.0;   // MPI: a busy worker silent this long (no heartbeat) is dead
};

// The local pool, or the MPI master on rank 0 under mpirun. Throws std::runtime_error when the
// store exists with runs and resume is false (message says: pass --resume or choose another dir).
std::unique_ptr<Executor> make_executor(const ExecutorOptions& options);

// Threads each of `requests` simulations gets from a pool of `threads` (0 = hardware):
// max(1, threads / requests). Deterministic, so the same batch always uses the same split.
int threads_per_simulation(int threads, std::size_t requests);

// ── MPI ──────────────────────────────────────────────────────────────────────────────────────
bool mpi_active();   // launched under mpirun with more than one rank (initialises MPI lazily)
int mpi_rank();      // 0 when MPI is not active
int mpi_size();      // 1 when MPI is not active
// Worker loop for ranks 1..N-1: receive a request, run simulator(name) in a forked child, send
// the result back; returns when the master says stop. Throws if called when !mpi_active() or on rank 0.
void run_mpi_worker();

}  // namespace tilth::calibration
