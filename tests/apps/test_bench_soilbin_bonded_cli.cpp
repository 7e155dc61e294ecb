// `tilth bench soilbin-bonded` (issue 4's spelling, a mode of `tilth bench`): one reduced-fidelity
// speed prints its row (balls, steps, wall times, particle-steps/s, draft, broken bonds, steady) and
// the total; a speed <= 0 or a tool deeper than the soil exits 2 naming the field.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <string>

#include "cli_support.hpp"
#include "scratch_dir.hpp"

namespace fs = std::filesystem;

namespace {

using cliapp::CmdResult;
using cliapp::run_in;

}  // namespace

TEST(BenchSoilbinBonded, ReducedOneSpeedPrintsItsRowAndBadInputExits2) {
  const fs::path dir = tilth::testing_support::scratch_dir("bench_soilbin");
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
}
