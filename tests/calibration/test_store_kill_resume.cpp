// Durability: a child process running a batch is killed with SIGKILL mid-batch (at whatever
// moment it happens to be in — possibly half-way through writing a run file); the batch rerun
// with resume redoes none of the runs that had finished, and its results equal an uninterrupted
// run's exactly.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <thread>

#include "scratch_dir.hpp"
#include "tilth/calibration/executors.hpp"
#include "tilth/calibration/run_store.hpp"

namespace fs = std::filesystem;
using namespace tilth::calibration;

namespace {

std::atomic<int> calls{0};

// Deterministic and slow enough (~20 ms) for the kill to land mid-batch; a long series makes
// each run file big enough that the kill can also land inside a write.
SimulationResult slow_model(const SimulationRequest& r, int) {
  ++calls;
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const double k = r.parameters.at("k");
  SimulationResult out;
  out.ok = true;
  out.observables["draft_N"] = {k * 1.5 + static_cast<double>(r.seed), 0.1};
  std::vector<double> series(20000);
  for (std::size_t i = 0; i < series.size(); ++i) series[i] = k / static_cast<double>(i + 1);
  out.series["force"] = std::move(series);
  return out;
}

std::vector<SimulationRequest> batch() {
  std::vector<SimulationRequest> b;
  for (int i = 0; i < 40; ++i) {
    SimulationRequest r;
    r.simulator = "test.slow";
    r.scenario = {{"i", i}};
    r.parameters = {{"k", 0.1 * i}};
    r.seed = static_cast<std::uint64_t>(i % 3);
    b.push_back(r);
  }
  return b;
}

ExecutorOptions opts(const fs::path& store, bool resume) {
  ExecutorOptions o;
  o.threads = 2;
  o.store_path = store.string();
  o.resume = resume;
  o.quiet = true;
  return o;
}

std::size_t finished_runs(const fs::path& store) {
  std::size_t n = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(store / "runs", ec))
    if (e.path().extension() == ".h5" && e.path().filename().string()[0] != '.') ++n;
  return n;
}

}  // namespace

TEST(StoreKillResume, SigkillMidBatchThenResumeRedoesNoFinishedRun) {
  register_simulator("test.slow", slow_model);
  // Taken before the fork: the registry keeps this process's pid, so the child never removes them.
  const fs::path killed = tilth::testing_support::scratch_path("kill");
  const fs::path clean = tilth::testing_support::scratch_path("clean");
  fs::remove_all(killed);
  fs::remove_all(clean);
  fs::create_directories(killed / "runs");

  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    auto exec = make_executor(opts(killed, false));
    exec->run(batch());
    ::_exit(0);  // not reached in a correct test: the parent kills us first
  }
  // Kill once a fair share, but not all, of the runs have finished.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (finished_runs(killed) < 12 && std::chrono::steady_clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ASSERT_EQ(::kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the child finished the whole batch before it was killed";
  const std::size_t done_before = finished_runs(killed);
  ASSERT_GE(done_before, 12u);
  ASSERT_LT(done_before, batch().size());

  calls = 0;
  auto resumed = make_executor(opts(killed, true));
  const auto got = resumed->run(batch());
  EXPECT_EQ(static_cast<std::size_t>(calls.load()), batch().size() - done_before);
  EXPECT_EQ(resumed->simulations_run(), batch().size() - done_before);
  EXPECT_EQ(resumed->cache_hits(), done_before);

  auto fresh = make_executor(opts(clean, false));
  const auto want = fresh->run(batch());
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_TRUE(got[i].ok) << got[i].error;
    EXPECT_EQ(got[i].observables.at("draft_N").value, want[i].observables.at("draft_N").value);
    EXPECT_EQ(got[i].observables.at("draft_N").std_error, want[i].observables.at("draft_N").std_error);
    EXPECT_EQ(got[i].series, want[i].series);
  }
  // The store now holds the whole batch, readable and intact.
  const RunStore reopened(killed.string(), true);
  EXPECT_EQ(reopened.size(), batch().size());
  EXPECT_TRUE(reopened.corrupt_entries().empty());
}
