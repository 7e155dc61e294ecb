#include <algorithm>
#include <atomic>
#include <thread>

#include "caching_executor.hpp"

namespace tilth::calibration {

namespace {
int hardware_threads() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}
}  // namespace

int threads_per_simulation(int threads, std::size_t requests) {
  const int total = threads > 0 ? threads : hardware_threads();
  if (requests == 0) return total;
  return std::max(1, total / static_cast<int>(std::min<std::size_t>(requests, static_cast<std::size_t>(total))));
}

int ThreadPoolExecutor::threads_per_run(std::size_t requested) const {
  if (options_.threads_per_simulation > 0) return options_.threads_per_simulation;
  return threads_per_simulation(options_.threads > 0 ? options_.threads : hardware_threads(), requested);
}

void ThreadPoolExecutor::dispatch(const std::vector<SimulationRequest>& work, int per_sim, const Done& done) {
  const int total = options_.threads > 0 ? options_.threads : hardware_threads();
  const std::size_t workers = std::max<std::size_t>(
      1, std::min<std::size_t>(work.size(), static_cast<std::size_t>(std::max(1, total / per_sim))));
  std::atomic<std::size_t> next{0};
  auto loop = [&] {
    for (std::size_t i = next++; i < work.size(); i = next++) done(i, run_one_safely(work[i], per_sim));
  };
  if (workers == 1) {
    loop();  // no thread for a single lane: keeps a one-request batch on the caller's thread
    return;
  }
  std::vector<std::jthread> pool;
  pool.reserve(workers);
  for (std::size_t t = 0; t < workers; ++t) pool.emplace_back(loop);
}

std::unique_ptr<Executor> make_executor(const ExecutorOptions& options) {
  if (mpi_active()) {
    if (mpi_rank() != 0)
      throw std::logic_error("make_executor called on MPI worker rank " + std::to_string(mpi_rank()) +
                             ": worker ranks must call run_mpi_worker() instead");
    return make_mpi_master_executor(options);
  }
  return std::make_unique<ThreadPoolExecutor>(options);
}

}  // namespace tilth::calibration
