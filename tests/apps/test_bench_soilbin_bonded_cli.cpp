// `tilth bench soilbin-bonded` (issue 4's spelling, a mode of `tilth bench`): one reduced-fidelity
// speed prints its row (balls, steps, wall times, particle-steps/s, draft, broken bonds, steady) and
// the total; a speed <= 0 or a tool deeper than the soil exits 2 naming the field.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <string>

#include "cli_support.hpp"

namespace fs = std::filesystem;

namespace {

using cliapp::CmdResult;
using cliapp::run_in;

}  // namespace

TEST(BenchSoilbinBonded, ReducedOneSpeedPrintsItsRowAndBadInputExits2) {
  const fs::path dir = fs::temp_directory_path() /
                       ("tilth_bench_soilbin_" + std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
  fs::create_directories(dir);
  const CmdResult ok = run_in("bench soilbin-bonded --fidelity reduced --speeds 2.1 --threads 1 --cache-dir cache", dir);
  ASSERT_EQ(ok.status, 0) << ok.err;
  EXPECT_NE(ok.out.find("pstep/s"), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find("reduced   2.10"), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find(" yes"), std::string::npos) << ok.out;  // steady, so a draft is printed
  EXPECT_NE(ok.out.find("reduced total wall time (settling once + 1 cut)"), std::string::npos) << ok.out;

  const CmdResult slow = run_in("bench soilbin-bonded --fidelity reduced --speeds 0 --cache-dir cache", dir);
  EXPECT_EQ(slow.status, 2);
  EXPECT_NE(slow.err.find("speed_m_s"), std::string::npos) << slow.err;
  const CmdResult deep = run_in("bench soilbin-bonded --fidelity reduced --depth 0.5 --cache-dir cache", dir);
  EXPECT_EQ(deep.status, 2);
  EXPECT_NE(deep.err.find("depth_m"), std::string::npos) << deep.err;
  EXPECT_NE(deep.err.find("deeper than the soil"), std::string::npos) << deep.err;
  fs::remove_all(dir);
}
