// The local thread-pool executor: request order, failures recorded not thrown, the thread split,
// the cache (store hits and duplicates inside a batch) and resume across executor objects.
#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <set>
#include <stdexcept>

#include "scratch_dir.hpp"
#include "tilth/calibration/executors.hpp"

namespace fs = std::filesystem;
using namespace tilth::calibration;

namespace {

std::atomic<int> calls{0};
std::mutex threads_mutex;
std::multiset<int> threads_seen;

// A closed-form "model": y = a·x² + b, std_error = 0.01·|y|; throws when x < 0, NaN when x == 99.
SimulationResult quadratic(const SimulationRequest& r, int threads) {
  ++calls;
  {
    std::lock_guard lock(threads_mutex);
    threads_seen.insert(threads);
  }
  const double x = r.scenario.at("x").get<double>();
  if (x < 0) throw std::domain_error("x must be non-negative");
  SimulationResult out;
  out.ok = true;
  const double y = x == 99 ? std::nan("") : r.parameters.at("a") * x * x + r.parameters.at("b");
  out.observables["y"] = {y, 0.01 * std::abs(y)};
  out.series["trace"] = {x, 2 * x, 3 * x};
  return out;
}

SimulationRequest request(double x, double a = 2.0) {
  SimulationRequest r;
  r.simulator = "test.quadratic";
  r.scenario = {{"x", x}};
  r.parameters = {{"a", a}, {"b", 1.0}};
  r.seed = 7;
  return r;
}

std::vector<SimulationRequest> batch_of(int n) {
  std::vector<SimulationRequest> b;
  for (int i = 0; i < n; ++i) b.push_back(request(0.5 * i));
  return b;
}

// -Wmissing-field-initializers rejects partial designated initializers: build options here.
ExecutorOptions opts(int threads, const fs::path& store = {}, bool resume = false, int per_sim = 0) {
  ExecutorOptions o;
  o.threads = threads;
  o.store_path = store.string();
  o.resume = resume;
  o.quiet = true;
  o.threads_per_simulation = per_sim;
  return o;
}

fs::path fresh_dir(const std::string& name) {
  fs::path d = tilth::testing_support::scratch_path("exec_" + name);
  fs::remove_all(d);
  return d;
}

class ThreadPool : public ::testing::Test {
 protected:
  void SetUp() override {
    register_simulator("test.quadratic", quadratic);
    calls = 0;
    threads_seen.clear();
  }
};

}  // namespace

TEST_F(ThreadPool, ResultsComeBackInRequestOrder) {
  auto exec = make_executor(opts(4));
  const auto batch = batch_of(23);
  const auto results = exec->run(batch);
  ASSERT_EQ(results.size(), batch.size());
  for (std::size_t i = 0; i < batch.size(); ++i) {
    const double x = 0.5 * static_cast<double>(i);
    ASSERT_TRUE(results[i].ok) << results[i].error;
    EXPECT_EQ(results[i].observables.at("y").value, 2.0 * x * x + 1.0);
    EXPECT_EQ(results[i].series.at("trace")[2], 3 * x);
    EXPECT_FALSE(results[i].from_cache);
    EXPECT_FALSE(results[i].solver_version.empty());
  }
  EXPECT_EQ(exec->simulations_run(), 23u);
  EXPECT_EQ(calls.load(), 23);
}

TEST_F(ThreadPool, ExceptionsAndNaNBecomeFailedResultsAndTheBatchGoesOn) {
  auto exec = make_executor(opts(3));
  const auto results = exec->run({request(1.0), request(-1.0), request(99.0), request(2.0),
                                  SimulationRequest{"no.such.simulator", {}, {}, 0}});
  ASSERT_EQ(results.size(), 5u);
  EXPECT_TRUE(results[0].ok);
  EXPECT_FALSE(results[1].ok);
  EXPECT_NE(results[1].error.find("x must be non-negative"), std::string::npos) << results[1].error;
  EXPECT_FALSE(results[2].ok);
  EXPECT_NE(results[2].error.find("'y' is not finite"), std::string::npos) << results[2].error;
  EXPECT_TRUE(results[3].ok);
  EXPECT_FALSE(results[4].ok);
  EXPECT_NE(results[4].error.find("no.such.simulator"), std::string::npos) << results[4].error;
}

TEST_F(ThreadPool, ManyRequestsGetOneThreadEachFewShareThePool) {
  EXPECT_EQ(threads_per_simulation(8, 100), 1);
  EXPECT_EQ(threads_per_simulation(8, 8), 1);
  EXPECT_EQ(threads_per_simulation(8, 3), 2);
  EXPECT_EQ(threads_per_simulation(8, 1), 8);
  EXPECT_EQ(threads_per_simulation(3, 2), 1);

  auto exec = make_executor(opts(4));
  exec->run(batch_of(1));
  EXPECT_EQ(threads_seen, std::multiset<int>({4}));
  threads_seen.clear();
  exec->run(batch_of(2));
  EXPECT_EQ(threads_seen, std::multiset<int>({2, 2}));
  threads_seen.clear();
  exec->run(batch_of(10));
  EXPECT_EQ(threads_seen.count(1), 10u);

  threads_seen.clear();
  auto pinned = make_executor(opts(4, {}, false, 3));
  pinned->run(batch_of(5));
  EXPECT_EQ(threads_seen.count(3), 5u);
}

// A DEM run's chaos depends on its thread count (the force sums' order). A resumed batch whose
// other members the store answers must run what is left with the threads the whole batch would
// have given it, or a resumed job draws other results than the uninterrupted one (seen: a failed
// sensitivity run, redone alone on 2 threads instead of 1, found a steady state the first time
// it had not).
TEST_F(ThreadPool, WhatTheStoreLeavesOfABatchRunsWithTheBatchsThreadCount) {
  const fs::path dir = fresh_dir("resume_threads");
  auto batch = batch_of(4);
  {
    auto exec = make_executor(opts(4, dir));
    exec->run({batch[0], batch[1], batch[2]});  // an interrupted job: 3 of the 4 finished
  }
  threads_seen.clear();
  auto resumed = make_executor(opts(4, dir, true));
  resumed->run(batch);
  EXPECT_EQ(resumed->cache_hits(), 3u);
  EXPECT_EQ(threads_seen, std::multiset<int>({1})) << "the 4-request batch gives each run 1 of the 4 threads";
}

// The other half of the same promise: a store filled at one thread count does not answer a job
// run at another (before, a singleton batch resumed with --threads 1 was served the 2-thread run).
TEST_F(ThreadPool, AStoredRunMadeWithOtherThreadsIsRunAgainNotServed) {
  const fs::path dir = fresh_dir("other_threads");
  const auto one = batch_of(1);
  { make_executor(opts(2, dir))->run(one); }  // a lone request: 2 threads
  threads_seen.clear();
  calls = 0;
  auto narrower = make_executor(opts(1, dir, true));
  const auto again = narrower->run(one);
  EXPECT_EQ(calls.load(), 1);
  EXPECT_EQ(narrower->cache_hits(), 0u);
  EXPECT_EQ(threads_seen, std::multiset<int>({1}));
  EXPECT_FALSE(again[0].from_cache);
  auto same = make_executor(opts(2, dir, true));  // the 2-thread job resumed: served
  EXPECT_TRUE(same->run(one)[0].from_cache);
  EXPECT_EQ(calls.load(), 1);
}

TEST_F(ThreadPool, StoreAnswersRepeatsAndDuplicatesRunOnce) {
  const fs::path dir = fresh_dir("cache");
  auto exec = make_executor(opts(2, dir));
  std::vector<SimulationRequest> batch = batch_of(6);
  batch.push_back(batch[2]);  // duplicate inside the batch
  const auto first = exec->run(batch);
  EXPECT_EQ(exec->simulations_run(), 6u);
  EXPECT_EQ(exec->cache_hits(), 1u);
  EXPECT_TRUE(first[6].from_cache);
  EXPECT_EQ(first[6].observables.at("y").value, first[2].observables.at("y").value);
  EXPECT_EQ(calls.load(), 6);

  const auto second = exec->run(batch);
  EXPECT_EQ(calls.load(), 6);
  EXPECT_EQ(exec->simulations_run(), 6u);
  EXPECT_EQ(exec->cache_hits(), 8u);
  for (std::size_t i = 0; i < batch.size(); ++i) {
    EXPECT_TRUE(second[i].from_cache);
    EXPECT_EQ(second[i].observables.at("y").value, first[i].observables.at("y").value);
    EXPECT_EQ(second[i].series, first[i].series);
  }
}

TEST_F(ThreadPool, ResumeReusesTheStoreAndWithoutResumeItIsAnError) {
  const fs::path dir = fresh_dir("resume");
  const auto batch = batch_of(5);
  std::vector<SimulationResult> first;
  {
    auto exec = make_executor(opts(2, dir));
    first = exec->run(batch);
  }
  EXPECT_THROW(make_executor(opts(2, dir)), std::runtime_error);
  calls = 0;
  auto resumed = make_executor(opts(2, dir, true));
  auto more = batch;
  more.push_back(request(10.0));
  const auto again = resumed->run(more);
  EXPECT_EQ(calls.load(), 1);  // only the new request runs
  EXPECT_EQ(resumed->simulations_run(), 1u);
  EXPECT_EQ(resumed->cache_hits(), 5u);
  for (std::size_t i = 0; i < batch.size(); ++i)
    EXPECT_EQ(again[i].observables.at("y").value, first[i].observables.at("y").value);
  EXPECT_EQ(again[5].observables.at("y").value, 201.0);
}

TEST_F(ThreadPool, FailedRunsAreStoredAndRetriedOnResume) {
  const fs::path dir = fresh_dir("failretry");
  {
    auto exec = make_executor(opts(1, dir));
    EXPECT_FALSE(exec->run({request(-1.0)})[0].ok);
  }
  calls = 0;
  auto resumed = make_executor(opts(1, dir, true));
  EXPECT_FALSE(resumed->run({request(-1.0)})[0].ok);
  EXPECT_EQ(calls.load(), 1);
}
