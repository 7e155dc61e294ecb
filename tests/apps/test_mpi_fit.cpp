// `tilth fit` end to end through the executors: under `mpirun -np 3` (master + 2 workers) the
// fit equals the plain run's bit for bit; a rerun into the same directory needs --resume, and
// with it every simulation is answered from the run store and the fit is unchanged.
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

fs::path work_dir() {
  static const fs::path d = [] {
    fs::path p = tilth::testing_support::scratch_path("mpi_fit");
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
  }();
  return d;
}

fs::path job() { return fs::path(TILTH_SOURCE_DIR) / "experiments_data" / "examples" / "job_draft.json"; }

int fit(int np, const std::string& out, const std::string& extra = "") {
  std::ostringstream cmd;
  cmd << "cd " << work_dir() << " && CI=true OMPI_MCA_btl_vader_single_copy_mechanism=none timeout 120 ";
  if (np > 0) cmd << "mpirun --allow-run-as-root --oversubscribe --bind-to none -np " << np << " ";
  cmd << TILTH_BINARY << " fit " << job() << " --out " << (work_dir() / out) << " --no-report -q " << extra << " > "
      << (work_dir() / (out + ".log")) << " 2>&1";
  const int status = std::system(cmd.str().c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string log_of(const std::string& out) {
  std::ifstream f(work_dir() / (out + ".log"));
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

nlohmann::json fit_json(const std::string& out) { return nlohmann::json::parse(std::ifstream(work_dir() / out / "fit.json")); }

// Everything a fit concludes, without what legitimately differs between runs (timing, paths,
// how many runs were cache hits).
nlohmann::json conclusions(nlohmann::json f) {
  for (const char* k : {"wall_s", "job_file", "simulations", "failed_simulations"}) f.erase(k);
  return f;
}

}  // namespace

TEST(MpiFit, MasterWithTwoWorkersEqualsThePlainRun) {
  ASSERT_EQ(fit(0, "plain"), 0) << log_of("plain");
  ASSERT_EQ(fit(3, "mpi"), 0) << log_of("mpi");
  const auto plain = fit_json("plain"), mpi = fit_json("mpi");
  EXPECT_GT(plain["simulations"].get<int>(), 0);
  EXPECT_EQ(mpi["simulations"], plain["simulations"]);
  EXPECT_EQ(conclusions(mpi), conclusions(plain));
}

TEST(MpiFit, RerunNeedsResumeAndThenRunsNothing) {
  ASSERT_EQ(fit(0, "again"), 0) << log_of("again");
  const auto first = fit_json("again");
  EXPECT_NE(fit(0, "again"), 0);
  EXPECT_NE(log_of("again").find("--resume"), std::string::npos) << log_of("again");
  ASSERT_EQ(fit(0, "again", "--resume"), 0) << log_of("again");
  const auto resumed = fit_json("again");
  EXPECT_EQ(resumed["simulations"], 0);
  EXPECT_EQ(conclusions(resumed), conclusions(first));
}
