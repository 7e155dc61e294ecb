// `--threads N` above the machine's cores is accepted with one warning line on stderr, and the run
// goes on; at the core count there is no warning.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <thread>

#include "../solver/small_scenario.hpp"
#include "cli_support.hpp"

namespace fs = std::filesystem;

namespace {

std::size_t count_of(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

}  // namespace

TEST(ThreadsWarningCli, ThreadsAboveTheCoresWarnOnceAndTheRunProceeds) {
  const fs::path dir = cliapp::fresh_dir("threads", "above");
  nlohmann::json j = small_soilbin_json(1);
  j["stages"][0]["steps"] = 20;
  cliapp::write_json(dir / "small.json", j);
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const std::string over = std::to_string(cores + 1);

  const cliapp::CmdResult r = cliapp::run_in("simulate small.json --threads " + over + " --out out", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(count_of(r.err, "warning"), 1u) << r.err;
  EXPECT_NE(r.err.find("--threads " + over + " is more than the " + std::to_string(cores) + " cores"), std::string::npos)
      << r.err;
  const nlohmann::json res = cliapp::read_json(dir / "out" / "result.json");
  EXPECT_EQ(res["threads"], cores + 1);
  EXPECT_EQ(res["stages"][0]["steps"], 20);

  const cliapp::CmdResult at = cliapp::run_in("simulate small.json --threads " + std::to_string(cores), dir);
  ASSERT_EQ(at.status, 0) << at.err;
  EXPECT_EQ(at.err.find("warning"), std::string::npos) << at.err;
}
