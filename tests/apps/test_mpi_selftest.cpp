// MPI master–worker, end to end through `tilth mpi-selftest` under mpirun: results with 1, 2 and
// 3 workers equal a plain run's; simulations that crash are re-sent; one that always crashes is
// recorded failed after max_attempts; a worker rank killed mid-simulation has its task re-sent
// (mpirun --enable-recovery) and the job completes; the run store works under MPI and a master that fails early does
// not strand its workers. Every mpirun runs under `timeout`, so a hang fails instead of blocking.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "scratch_dir.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path& work_dir() {
  static const fs::path d = [] {
    fs::path p = tilth::testing_support::scratch_path("mpi_test");
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
  }();
  return d;
}

// Runs the self-test; np = 0 means a plain run without mpirun. Returns the exit status.
int selftest(int np, const std::string& out, const std::string& extra = "", bool recovery = false) {
  std::ostringstream cmd;
  cmd << "cd " << work_dir() << " && OMPI_MCA_btl_vader_single_copy_mechanism=none timeout 60 ";
  if (np > 0) cmd << "mpirun --allow-run-as-root --oversubscribe --bind-to none " << (recovery ? "--enable-recovery " : "")
                  << "-np " << np << " ";
  cmd << TILTH_BINARY << " mpi-selftest --out " << (work_dir() / out) << " " << extra << " > "
      << (work_dir() / (out + ".log")) << " 2>&1";
  const int status = std::system(cmd.str().c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

nlohmann::json load(const std::string& out) {
  std::ifstream f(work_dir() / out);
  EXPECT_TRUE(f.good()) << "missing " << out;
  return nlohmann::json::parse(f);
}

std::string log_of(const std::string& out) {
  std::ifstream f(work_dir() / (out + ".log"));
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Results without the cache flag (which legitimately differs between a first run and a resume).
nlohmann::json comparable(nlohmann::json results) {
  for (auto& r : results) r.erase("from_cache");
  return results;
}

const nlohmann::json& plain_results() {
  static const nlohmann::json r = [] {
    EXPECT_EQ(selftest(0, "plain.json"), 0) << log_of("plain.json");
    return load("plain.json");
  }();
  return r;
}

}  // namespace

TEST(MpiSelftest, OneTwoAndThreeWorkersGiveThePlainRunsResults) {
  const auto& plain = plain_results();
  ASSERT_EQ(plain["mpi_size"], 1);
  ASSERT_EQ(plain["results"].size(), 12u);
  for (int np : {2, 3, 4}) {
    const std::string out = "np" + std::to_string(np) + ".json";
    ASSERT_EQ(selftest(np, out), 0) << log_of(out);
    const auto got = load(out);
    EXPECT_EQ(got["mpi_size"], np);
    EXPECT_EQ(got["simulations_run"], 12);
    EXPECT_EQ(got["results"], plain["results"]) << np - 1 << " workers differ from the plain run";
  }
}

TEST(MpiSelftest, CrashedSimulationsAreResentAndTheJobCompletes) {
  const fs::path markers = work_dir() / "crash_once";
  fs::create_directories(markers);
  ASSERT_EQ(selftest(3, "crash_once.json", "--crash-once-dir " + markers.string()), 0) << log_of("crash_once.json");
  // Every request aborted once (one marker each) and still came back right.
  EXPECT_EQ(std::distance(fs::directory_iterator(markers), fs::directory_iterator{}), 12);
  EXPECT_EQ(load("crash_once.json")["results"], plain_results()["results"]);
}

TEST(MpiSelftest, AlwaysCrashingSimulationIsRecordedFailedAfterMaxAttempts) {
  ASSERT_EQ(selftest(3, "always.json", "--crash-always-index 3 --max-attempts 2"), 0) << log_of("always.json");
  const auto got = load("always.json")["results"];
  const auto& want = plain_results()["results"];
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    if (i == 3) {
      EXPECT_FALSE(got[i]["ok"].get<bool>());
      const std::string error = got[i]["error"];
      EXPECT_NE(error.find("failed 2 times"), std::string::npos) << error;
      EXPECT_NE(error.find("signal 6"), std::string::npos) << error;
    } else {
      EXPECT_EQ(got[i], want[i]) << "request " << i;
    }
  }
}

// A worker rank SIGKILLed mid-simulation (like a lost node): the master hears no heartbeat for
// 3 s, re-sends the task to the other worker and the job completes with the plain run's results.
// Open MPI 4.1.4 has no ULFM: without `mpirun --enable-recovery` the dead rank ends the whole job,
// and with it MPI_Finalize's fence hung in 6 of 20 runs, so after a rank death the survivors skip
// MPI_Finalize (mpi_protocol.hpp); measured 20 of 20 runs passing since. The dying rank's
// simulation child lingers (as a real one would compute on) and must die with its rank, or mpirun
// never ends. `timeout 60` turns any hang into a failure.
TEST(MpiSelftest, WorkerRankKilledMidSimulationHasItsTaskResent) {
  const fs::path marker_dir = work_dir() / "kill_rank";
  fs::remove_all(marker_dir);  // fresh, so --gtest_repeat kills a rank every time
  fs::create_directories(marker_dir);
  ASSERT_EQ(selftest(3, "killrank.json", "--kill-worker-once-dir " + marker_dir.string() + " --worker-timeout 3", true),
            0)
      << log_of("killrank.json");
  EXPECT_TRUE(fs::exists(marker_dir / "killed"));  // a rank really died
  const auto got = load("killrank.json");
  EXPECT_EQ(got["simulations_run"], 12);
  EXPECT_EQ(got["results"], plain_results()["results"]);
}

TEST(MpiSelftest, RunsWithoutDeathStillEndCleanlyUnderEnableRecovery) {
  // The two-step stop must not change a healthy job: every rank finalises, exit status 0.
  ASSERT_EQ(selftest(3, "recovery_ok.json", "", true), 0) << log_of("recovery_ok.json");
  EXPECT_EQ(load("recovery_ok.json")["results"], plain_results()["results"]);
}

TEST(MpiSelftest, RunStoreAndResumeUnderMpi) {
  const std::string store = (work_dir() / "store").string();
  ASSERT_EQ(selftest(3, "store1.json", "--store " + store), 0) << log_of("store1.json");
  EXPECT_EQ(load("store1.json")["simulations_run"], 12);
  // Without --resume the master refuses at once, and the job ends instead of stranding workers.
  EXPECT_EQ(selftest(3, "store2.json", "--store " + store), 2);
  EXPECT_NE(log_of("store2.json").find("--resume"), std::string::npos) << log_of("store2.json");
  ASSERT_EQ(selftest(2, "store3.json", "--store " + store + " --resume"), 0) << log_of("store3.json");
  const auto resumed = load("store3.json");
  EXPECT_EQ(resumed["simulations_run"], 0);
  EXPECT_EQ(resumed["cache_hits"], 12);
  EXPECT_EQ(comparable(resumed["results"]), comparable(plain_results()["results"]));
}
