// Rank 0: hands each distinct unknown request to an idle worker, collects results as they come
// and re-sends a task whose simulation process crashed (preferring another worker), up to
// max_attempts tries in total; after that the run is recorded as failed and the job goes on.
// A busy worker that falls silent (no heartbeat for worker_timeout_s) is declared dead: its task
// goes back to the queue and the rank gets no more work.
#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <deque>
#include <iostream>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "caching_executor.hpp"
#include "mpi_protocol.hpp"

namespace tilth::calibration {

namespace {

using Clock = std::chrono::steady_clock;

// One batch at a time goes over MPI_COMM_WORLD, whichever executor object or thread asks; ranks
// found dead stay dead for the rest of the process.
struct MasterState {
  std::mutex mutex;
  std::set<int> dead;
};
MasterState& master_state() {
  static MasterState s;
  return s;
}

class MpiMasterExecutor final : public CachingExecutor {
 public:
  explicit MpiMasterExecutor(const ExecutorOptions& options) : CachingExecutor(options) {}

 private:
  // Each rank is one lane: its simulations get the pinned count or 1, whatever the batch size.
  int threads_per_run(std::size_t /*requested*/) const override {
    return options_.threads_per_simulation > 0 ? options_.threads_per_simulation : 1;
  }

  void dispatch(const std::vector<SimulationRequest>& work, int threads, const Done& done) override {
    MasterState& ms = master_state();
    std::lock_guard lock(ms.mutex);
    const int size = mpi_size();
    const int max_attempts = std::max(1, options_.max_attempts);
    const auto silence_limit = std::chrono::duration<double>(std::max(2.0, options_.worker_timeout_s));

    std::deque<std::size_t> queue;
    for (std::size_t i = 0; i < work.size(); ++i) queue.push_back(i);
    std::vector<int> attempts(work.size(), 0);
    std::vector<int> last_worker(work.size(), -1);
    std::vector<long long> assigned(static_cast<std::size_t>(size), -1);  // rank → task in flight
    std::vector<Clock::time_point> last_heard(static_cast<std::size_t>(size), Clock::now());
    std::vector<std::string> encoded(work.size());
    std::size_t finished = 0;

    auto alive_workers = [&] {
      int n = 0;
      for (int r = 1; r < size; ++r) n += ms.dead.count(r) ? 0 : 1;
      return n;
    };

    auto send = [&](int rank, std::size_t task) {
      if (encoded[task].empty()) encoded[task] = work[task].to_json().dump();
      nlohmann::json msg;
      msg["id"] = task;
      msg["threads"] = threads;
      msg["timeout_s"] = options_.task_timeout_s;
      msg["heartbeat_s"] = 1.0;
      std::string text = msg.dump();  // splice the request text in once instead of re-encoding it
      text.insert(text.size() - 1, ",\"request\":" + encoded[task]);
      mpi_wire::send_text(rank, mpi_wire::kTagTask, text);
      assigned[static_cast<std::size_t>(rank)] = static_cast<long long>(task);
      last_heard[static_cast<std::size_t>(rank)] = Clock::now();
      last_worker[task] = rank;
      ++attempts[task];
    };

    auto assign_idle = [&] {
      const bool many = alive_workers() > 1;
      for (int rank = 1; rank < size && !queue.empty(); ++rank) {
        if (ms.dead.count(rank) || assigned[static_cast<std::size_t>(rank)] >= 0) continue;
        // Prefer a task this rank did not just fail on, so a retry lands elsewhere when it can.
        auto pick = queue.begin();
        if (many)
          for (auto it = queue.begin(); it != queue.end(); ++it)
            if (last_worker[*it] != rank) {
              pick = it;
              break;
            }
        const std::size_t task = *pick;
        queue.erase(pick);
        send(rank, task);
      }
    };

    // A failed attempt: retry while attempts remain, else record the failure.
    auto attempt_failed = [&](std::size_t task, int rank, const std::string& reason) {
      if (attempts[task] < max_attempts) {
        if (!options_.quiet)
          std::cerr << "tilth: simulation " << work[task].key(threads) << " failed on MPI rank " << rank << " (" << reason
                    << "); re-sending (attempt " << attempts[task] + 1 << " of " << max_attempts << ")\n";
        queue.push_front(task);
        return;
      }
      SimulationResult failed;
      failed.ok = false;
      failed.error = "simulation failed " + std::to_string(attempts[task]) + " times; last: " + reason;
      done(task, std::move(failed));
      ++finished;
    };

    auto handle_reply = [&](int source, const std::string& text) {
      const auto task = static_cast<std::size_t>(assigned[static_cast<std::size_t>(source)]);
      assigned[static_cast<std::size_t>(source)] = -1;
      SimulationResult result;
      bool crashed = false;
      std::string reason;
      try {
        const nlohmann::json reply = nlohmann::json::parse(text);
        crashed = reply.value("crashed", false);
        reason = reply.value("reason", "");
        if (!crashed) result = SimulationResult::from_json(reply.at("result"));
      } catch (const std::exception& e) {
        crashed = true;
        reason = std::string("unreadable reply: ") + e.what();
      }
      if (crashed) return attempt_failed(task, source, reason);
      reject_non_finite(result);
      result.from_cache = false;
      done(task, std::move(result));
      ++finished;
    };

    auto nap = std::chrono::microseconds(50);
    while (finished < work.size()) {
      assign_idle();
      if (alive_workers() == 0)
        throw std::runtime_error("MPI: every worker rank has died; " + std::to_string(work.size() - finished) +
                                 " simulations could not be run");
      std::string text;
      int source = -1, tag = -1;
      if (mpi_wire::try_receive_text(MPI_ANY_SOURCE, MPI_ANY_TAG, &text, &source, &tag)) {
        nap = std::chrono::microseconds(50);
        if (source < 1 || source >= size || ms.dead.count(source)) continue;  // late word from a rank given up on
        last_heard[static_cast<std::size_t>(source)] = Clock::now();
        if (tag == mpi_wire::kTagResult && assigned[static_cast<std::size_t>(source)] >= 0) handle_reply(source, text);
        continue;
      }
      // Nothing waiting: look for silent workers, then sleep a little (up to 5 ms) before polling again.
      const auto now = Clock::now();
      for (int rank = 1; rank < size; ++rank) {
        const auto r = static_cast<std::size_t>(rank);
        if (ms.dead.count(rank) || assigned[r] < 0 || now - last_heard[r] < silence_limit) continue;
        ms.dead.insert(rank);
        mpi_wire::note_rank_dead(rank);  // and at exit nobody calls MPI_Finalize (mpi_protocol.hpp)
        const auto task = static_cast<std::size_t>(assigned[r]);
        assigned[r] = -1;
        if (!options_.quiet)
          std::cerr << "tilth: MPI rank " << rank << " has been silent for " << silence_limit.count()
                    << " s; treating it as dead\n";
        attempt_failed(task, rank, "MPI rank " + std::to_string(rank) + " died or fell silent");
      }
      std::this_thread::sleep_for(nap);
      nap = std::min(nap * 2, std::chrono::microseconds(5000));
    }
  }
};

}  // namespace

std::unique_ptr<Executor> make_mpi_master_executor(const ExecutorOptions& options) {
  return std::make_unique<MpiMasterExecutor>(options);
}

}  // namespace tilth::calibration
