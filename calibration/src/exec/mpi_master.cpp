// Rank 0: hands each distinct unknown request to an idle worker, collects results as they come
// and re-sends a task whose simulation process crashed (preferring another worker), up to
// max_attempts tries in total; after that the run is recorded as failed and the job goes on.
#include <mpi.h>

#include <deque>
#include <iostream>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "caching_executor.hpp"
#include "mpi_protocol.hpp"

namespace tilth::calibration {

namespace {

// One batch at a time goes over MPI_COMM_WORLD, whichever executor object or thread asks.
std::mutex& wire_mutex() {
  static std::mutex m;
  return m;
}

class MpiMasterExecutor final : public CachingExecutor {
 public:
  explicit MpiMasterExecutor(const ExecutorOptions& options) : CachingExecutor(options) {}

 private:
  void dispatch(const std::vector<SimulationRequest>& work, const Done& done) override {
    std::lock_guard lock(wire_mutex());
    const int workers = mpi_size() - 1;
    const int threads = options_.threads_per_simulation > 0 ? options_.threads_per_simulation : 1;
    const int max_attempts = std::max(1, options_.max_attempts);

    std::deque<std::size_t> queue;
    for (std::size_t i = 0; i < work.size(); ++i) queue.push_back(i);
    std::vector<int> attempts(work.size(), 0);
    std::vector<int> last_worker(work.size(), -1);
    std::vector<long long> assigned(static_cast<std::size_t>(workers) + 1, -1);  // rank → task
    std::vector<std::string> encoded(work.size());
    std::size_t finished = 0;
    int busy = 0;

    auto send = [&](int rank, std::size_t task) {
      if (encoded[task].empty()) encoded[task] = work[task].to_json().dump();
      nlohmann::json msg;
      msg["id"] = task;
      msg["threads"] = threads;
      msg["timeout_s"] = options_.task_timeout_s;
      // Splice the request text in once instead of re-serialising it per attempt.
      std::string text = msg.dump();
      text.insert(text.size() - 1, ",\"request\":" + encoded[task]);
      mpi_wire::send_text(rank, mpi_wire::kTagTask, text);
      assigned[static_cast<std::size_t>(rank)] = static_cast<long long>(task);
      last_worker[task] = rank;
      ++attempts[task];
      ++busy;
    };

    auto assign_idle = [&] {
      for (int rank = 1; rank <= workers && !queue.empty(); ++rank) {
        if (assigned[static_cast<std::size_t>(rank)] >= 0) continue;
        // Prefer a task this rank did not just fail on, so a retry lands elsewhere when it can.
        auto pick = queue.begin();
        if (workers > 1)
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

    while (finished < work.size()) {
      assign_idle();
      if (busy == 0) throw std::logic_error("MPI master: work left but no task in flight");
      int source = -1;
      const std::string text = mpi_wire::receive_text(MPI_ANY_SOURCE, mpi_wire::kTagResult, &source, nullptr);
      const long long slot = (source >= 1 && source <= workers) ? assigned[static_cast<std::size_t>(source)] : -1;
      if (slot < 0) continue;  // not a reply we are waiting for
      const auto task = static_cast<std::size_t>(slot);
      assigned[static_cast<std::size_t>(source)] = -1;
      --busy;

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
      if (crashed) {
        if (attempts[task] < max_attempts) {
          if (!options_.quiet)
            std::cerr << "tilth: simulation " << work[task].key() << " failed on MPI rank " << source << " ("
                      << reason << "); re-sending (attempt " << attempts[task] + 1 << " of " << max_attempts
                      << ")\n";
          queue.push_front(task);
          continue;
        }
        result = SimulationResult{};
        result.ok = false;
        result.error = "simulation process failed " + std::to_string(attempts[task]) + " times; last: " + reason;
      }
      reject_non_finite(result);
      result.from_cache = false;
      done(task, std::move(result));
      ++finished;
    }
  }
};

}  // namespace

std::unique_ptr<Executor> make_mpi_master_executor(const ExecutorOptions& options) {
  return std::make_unique<MpiMasterExecutor>(options);
}

}  // namespace tilth::calibration
