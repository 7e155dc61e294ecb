#pragma once
// The part every executor shares: answer known requests from the run store, run each distinct
// unknown request once, record each result in the store the moment it arrives, hand results back
// in request order. Backends (thread pool, MPI master) only implement dispatch().
#include <atomic>
#include <functional>
#include <memory>
#include <vector>

#include "tilth/calibration/executors.hpp"
#include "tilth/calibration/run_store.hpp"

namespace tilth::calibration {

// Runs one request in this process: catches exceptions, turns a non-finite observable into a
// failure, measures wall time and stamps the solver version. Never throws.
SimulationResult run_one_safely(const SimulationRequest& request, int threads);

// A result that says ok but holds NaN/Inf becomes ok=false naming the value (never NaN silently).
void reject_non_finite(SimulationResult& result);

class CachingExecutor : public Executor {
 public:
  explicit CachingExecutor(const ExecutorOptions& options);
  std::vector<SimulationResult> run(const std::vector<SimulationRequest>& batch) final;
  std::size_t simulations_run() const final { return simulations_run_.load(); }
  std::size_t cache_hits() const final { return cache_hits_.load(); }

 protected:
  using Done = std::function<void(std::size_t index, SimulationResult result)>;
  // Threads each simulation of a batch of `requested` requests gets. It follows the batch as asked
  // for, not what the store leaves of it, so a resumed job runs its remaining (chaotic,
  // thread-count-dependent) simulations exactly as the uninterrupted job would have; and the
  // store is looked up at this count, so it never serves a run made with other threads.
  virtual int threads_per_run(std::size_t requested) const = 0;
  // Runs every request of `work` on `threads` threads each; calls done(i, result) once per i as
  // each finishes, from any thread. Returns when all are done.
  virtual void dispatch(const std::vector<SimulationRequest>& work, int threads, const Done& done) = 0;
  const ExecutorOptions options_;

 private:
  std::unique_ptr<RunStore> store_;
  std::atomic<std::size_t> simulations_run_{0};
  std::atomic<std::size_t> cache_hits_{0};
};

class ThreadPoolExecutor final : public CachingExecutor {
 public:
  explicit ThreadPoolExecutor(const ExecutorOptions& options) : CachingExecutor(options) {}

 private:
  int threads_per_run(std::size_t requested) const override;
  void dispatch(const std::vector<SimulationRequest>& work, int threads, const Done& done) override;
};

// Defined in mpi_master.cpp: farms the work out to ranks 1..N-1.
std::unique_ptr<Executor> make_mpi_master_executor(const ExecutorOptions& options);

}  // namespace tilth::calibration
