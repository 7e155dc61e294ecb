// Lazy MPI start-up: MPI is initialised the first time mpi_active() is asked, and only when the
// process was launched by mpirun, so a plain `tilth fit` never loads MPI's runtime.
#include <mpi.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "mpi_protocol.hpp"
#include "tilth/calibration/executors.hpp"

namespace tilth::calibration {

namespace {
struct MpiState {
  std::once_flag once;
  bool active = false;
  int rank = 0;
  int size = 1;
  bool workers_stopped = false;
  bool finalize_is_safe = true;   // false once a rank died or a worker was told to skip it
  std::set<int> dead;             // rank 0: worker ranks given up on
};
MpiState& state() {
  static MpiState s;
  return s;
}

bool launched_by_mpirun() {
  const char* size = std::getenv("OMPI_COMM_WORLD_SIZE");
  return size != nullptr && std::atoi(size) > 1;
}

void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) {
    char msg[MPI_MAX_ERROR_STRING];
    int len = 0;
    MPI_Error_string(rc, msg, &len);
    throw std::runtime_error(std::string("MPI: ") + what + " failed: " + std::string(msg, static_cast<std::size_t>(len)));
  }
}

void shutdown_at_exit() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (finalized) return;
  bool finalize = state().finalize_is_safe;
  try {
    if (state().rank == 0) finalize = mpi_wire::stop_workers() && finalize;
  } catch (...) {
    finalize = false;  // the handshake itself failed: a fence now could wait for ever
  }
  // After a rank died, MPI_Finalize's fence can hang (see mpi_protocol.hpp): leave without it.
  if (!finalize) {
    std::fflush(nullptr);
    return;
  }
  MPI_Finalize();
}

void initialise() {
  MpiState& s = state();
  if (!launched_by_mpirun()) return;
  // Workers fork a child per simulation (the child never calls MPI); silence Open MPI's warning.
  setenv("OMPI_MCA_mpi_warn_on_fork", "0", 0);
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (!initialised) {
    int provided = 0;
    check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided), "MPI_Init_thread");
  }
  // Return errors instead of aborting, so a failed call becomes an exception with a message.
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  MPI_Comm_rank(MPI_COMM_WORLD, &s.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &s.size);
  s.active = s.size > 1;
  std::atexit(shutdown_at_exit);
}
}  // namespace

bool mpi_active() {
  std::call_once(state().once, initialise);
  return state().active;
}

int mpi_rank() { return mpi_active() ? state().rank : 0; }
int mpi_size() { return mpi_active() ? state().size : 1; }

namespace mpi_wire {

void send_text(int dest, int tag, const std::string& text) {
  check(MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, dest, tag, MPI_COMM_WORLD), "MPI_Send");
}

std::string receive_text(int source, int tag, int* actual_source, int* actual_tag) {
  MPI_Status status;
  check(MPI_Probe(source, tag, MPI_COMM_WORLD, &status), "MPI_Probe");
  int count = 0;
  check(MPI_Get_count(&status, MPI_CHAR, &count), "MPI_Get_count");
  std::string text(static_cast<std::size_t>(count), '\0');
  check(MPI_Recv(text.data(), count, MPI_CHAR, status.MPI_SOURCE, status.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
        "MPI_Recv");
  if (actual_source) *actual_source = status.MPI_SOURCE;
  if (actual_tag) *actual_tag = status.MPI_TAG;
  return text;
}

bool try_receive_text(int source, int tag, std::string* text, int* actual_source, int* actual_tag) {
  int flag = 0;
  MPI_Status status;
  check(MPI_Iprobe(source, tag, MPI_COMM_WORLD, &flag, &status), "MPI_Iprobe");
  if (!flag) return false;
  int count = 0;
  check(MPI_Get_count(&status, MPI_CHAR, &count), "MPI_Get_count");
  text->assign(static_cast<std::size_t>(count), '\0');
  check(MPI_Recv(text->data(), count, MPI_CHAR, status.MPI_SOURCE, status.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
        "MPI_Recv");
  if (actual_source) *actual_source = status.MPI_SOURCE;
  if (actual_tag) *actual_tag = status.MPI_TAG;
  return true;
}

void note_rank_dead(int rank) {
  state().dead.insert(rank);
  state().finalize_is_safe = false;
}

bool rank_known_dead(int rank) { return state().dead.count(rank) > 0; }

bool stop_workers() {
  MpiState& s = state();
  if (!s.active || s.rank != 0 || s.workers_stopped) return s.finalize_is_safe;
  s.workers_stopped = true;
  using Clock = std::chrono::steady_clock;
  // A live worker answers within milliseconds when idle and sends a heartbeat every second when
  // busy, so 5 s without a word means the rank is gone.
  const auto patience = std::chrono::seconds(5);
  std::vector<int> waiting;
  for (int r = 1; r < s.size; ++r)
    if (!rank_known_dead(r)) {
      send_text(r, kTagStop, "");
      waiting.push_back(r);
    }
  std::vector<Clock::time_point> last_heard(static_cast<std::size_t>(s.size), Clock::now());
  std::set<int> answered;
  auto pending = [&] {
    std::size_t n = 0;
    for (int r : waiting) n += (!answered.count(r) && !rank_known_dead(r)) ? 1 : 0;
    return n;
  };
  while (pending() > 0) {
    std::string text;
    int source = -1, tag = -1;
    if (try_receive_text(MPI_ANY_SOURCE, MPI_ANY_TAG, &text, &source, &tag)) {
      if (source < 1 || source >= s.size || rank_known_dead(source)) continue;
      if (tag == kTagBye) answered.insert(source);
      else last_heard[static_cast<std::size_t>(source)] = Clock::now();  // a late result or heartbeat: busy, alive
      continue;
    }
    const auto now = Clock::now();
    for (int r : waiting)
      if (!answered.count(r) && !rank_known_dead(r) && now - last_heard[static_cast<std::size_t>(r)] > patience)
        note_rank_dead(r);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const bool finalize = s.finalize_is_safe;
  for (int r : answered) send_text(r, kTagFinal, finalize ? "finalize" : "exit");
  return finalize;
}

void skip_finalize_at_exit() { state().finalize_is_safe = false; }

}  // namespace mpi_wire
}  // namespace tilth::calibration
