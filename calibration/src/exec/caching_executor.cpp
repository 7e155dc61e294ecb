#include "caching_executor.hpp"

#include <chrono>
#include <cmath>
#include <exception>
#include <iostream>
#include <map>
#include <mutex>
#include <stdexcept>

#include "tilth/solver/version.hpp"

namespace tilth::calibration {

void reject_non_finite(SimulationResult& result) {
  if (!result.ok) return;
  for (const auto& [name, o] : result.observables)
    if (!std::isfinite(o.value) || !std::isfinite(o.std_error)) {
      result.ok = false;
      result.error = "observable '" + name + "' is not finite (value " + std::to_string(o.value) + ", std_error " +
                     std::to_string(o.std_error) + ")";
      return;
    }
  for (const auto& [name, values] : result.series)
    for (std::size_t i = 0; i < values.size(); ++i)
      if (!std::isfinite(values[i])) {
        result.ok = false;
        result.error = "series '" + name + "' has a non-finite value at index " + std::to_string(i);
        return;
      }
}

SimulationResult run_one_safely(const SimulationRequest& request, int threads) {
  const auto t0 = std::chrono::steady_clock::now();
  SimulationResult result;
  try {
    result = simulator(request.simulator)(request, threads);
  } catch (const std::exception& e) {
    result = SimulationResult{};
    result.ok = false;
    result.error = std::string("simulator '") + request.simulator + "' threw: " + e.what();
  } catch (...) {
    result = SimulationResult{};
    result.ok = false;
    result.error = "simulator '" + request.simulator + "' threw a non-standard exception";
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (result.wall_s <= 0.0) result.wall_s = wall;
  if (result.solver_version.empty()) result.solver_version = tilth::solver::version();
  result.from_cache = false;
  reject_non_finite(result);
  return result;
}

CachingExecutor::CachingExecutor(const ExecutorOptions& options) : options_(options) {
  if (options_.store_path.empty()) return;
  store_ = std::make_unique<RunStore>(options_.store_path, options_.resume);
  if (!options_.quiet) {
    for (const auto& name : store_->corrupt_entries())
      std::cerr << "tilth: warning: run store entry '" << name << "' in '" << options_.store_path
                << "/runs' is corrupt or truncated; moved to corrupt/ and the run will be redone\n";
    if (store_->size() > 0)
      std::cerr << "tilth: resuming from run store '" << options_.store_path << "' (" << store_->size()
                << " runs)\n";
  }
}

std::vector<SimulationResult> CachingExecutor::run(const std::vector<SimulationRequest>& batch) {
  std::vector<SimulationResult> results(batch.size());
  const int threads = threads_per_run(batch.size());
  // Distinct unknown requests, each run once even when it appears several times in the batch.
  std::vector<SimulationRequest> work;
  std::vector<std::vector<std::size_t>> positions;  // work index → batch positions
  std::map<std::string, std::size_t> work_of_key;
  for (std::size_t i = 0; i < batch.size(); ++i) {
    if (store_) {
      if (auto hit = store_->find(batch[i], threads)) {
        results[i] = std::move(*hit);
        ++cache_hits_;
        continue;
      }
    }
    const std::string key = batch[i].key();
    auto [it, inserted] = work_of_key.emplace(key, work.size());
    if (inserted) {
      work.push_back(batch[i]);
      positions.emplace_back();
    }
    positions[it->second].push_back(i);
  }
  if (work.empty()) return results;

  std::mutex error_mutex;
  std::exception_ptr store_error;
  const Done done = [&](std::size_t w, SimulationResult result) {
    ++simulations_run_;
    if (store_) {
      try {
        store_->put(work[w], result, "", threads);
      } catch (...) {
        std::lock_guard lock(error_mutex);
        if (!store_error) store_error = std::current_exception();
      }
    }
    const auto& pos = positions[w];
    for (std::size_t k = 0; k < pos.size(); ++k) {
      results[pos[k]] = result;
      if (k > 0) {  // a duplicate inside the batch: answered by the first copy's run
        results[pos[k]].from_cache = true;
        ++cache_hits_;
      }
    }
  };
  dispatch(work, threads, done);
  // A store that cannot be written (disk full, permissions) breaks the resume promise: stop loudly.
  if (store_error) std::rethrow_exception(store_error);
  return results;
}

}  // namespace tilth::calibration
