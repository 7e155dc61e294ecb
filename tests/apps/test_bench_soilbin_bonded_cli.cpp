// `tilth bench soilbin-bonded` (issue 4's spelling, a mode of `tilth bench`): one reduced-fidelity
// speed prints its row (balls, steps, wall times, particle-steps/s, draft, broken bonds, steady) and
// the total; a speed <= 0 or a tool deeper than the soil exits 2 naming the field.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

struct CmdResult {
  int status = -1;
  std::string out, err;
};
CmdResult run(const std::string& args, const fs::path& cwd) {
  const std::string cmd = "cd '" + cwd.string() + "' && '" + std::string(TILTH_BINARY) + "' " + args + " 2> err.txt";
  CmdResult r;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  while (p && fgets(buf, sizeof buf, p)) r.out += buf;
  const int st = p ? pclose(p) : -1;
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream e(cwd / "err.txt");
  std::ostringstream s;
  s << e.rdbuf();
  r.err = s.str();
  return r;
}

}  // namespace

TEST(BenchSoilbinBonded, ReducedOneSpeedPrintsItsRowAndBadInputExits2) {
  const fs::path dir = fs::temp_directory_path() /
                       ("tilth_bench_soilbin_" + std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
  fs::create_directories(dir);
  const CmdResult ok = run("bench soilbin-bonded --fidelity reduced --speeds 2.1 --threads 1 --cache-dir cache", dir);
  ASSERT_EQ(ok.status, 0) << ok.err;
  EXPECT_NE(ok.out.find("pstep/s"), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find("reduced   2.10"), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find(" yes"), std::string::npos) << ok.out;  // steady, so a draft is printed
  EXPECT_NE(ok.out.find("reduced total wall time (settling once + 1 cut)"), std::string::npos) << ok.out;

  const CmdResult slow = run("bench soilbin-bonded --fidelity reduced --speeds 0 --cache-dir cache", dir);
  EXPECT_EQ(slow.status, 2);
  EXPECT_NE(slow.err.find("speed_m_s"), std::string::npos) << slow.err;
  const CmdResult deep = run("bench soilbin-bonded --fidelity reduced --depth 0.5 --cache-dir cache", dir);
  EXPECT_EQ(deep.status, 2);
  EXPECT_NE(deep.err.find("depth_m"), std::string::npos) << deep.err;
  EXPECT_NE(deep.err.find("deeper than the soil"), std::string::npos) << deep.err;
  fs::remove_all(dir);
}
