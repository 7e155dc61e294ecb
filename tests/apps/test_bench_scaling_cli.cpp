// `tilth bench scaling`: each size's bin is the soilbin work widened to that ball count (same
// balls per floor area and depth), timed per stage, with its cost against the first size; the
// thread comparison runs one size at 1 thread and at --threads. Tiny sizes and step counts: this
// checks what is printed, not how fast (no test asserts on wall time).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "cli_support.hpp"

namespace fs = std::filesystem;

TEST(BenchScalingCli, SizesAreTheWidenedBinAndTheThreadComparisonIsItsRatio) {
  const fs::path dir = cliapp::fresh_dir("bench", "scaling");
  const cliapp::CmdResult r = cliapp::run_in(
      "bench scaling --sizes 1000 4000 --settle-steps 20 --cut-steps 10 --threads 2 --threads-compare --compare-size 1000",
      dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["sizes"].size(), 2u);
  const auto& small = j["sizes"][0];
  const auto& big = j["sizes"][1];
  EXPECT_EQ(small["balls"], 1000);
  EXPECT_EQ(big["balls"], 4000);
  // Four times the balls fill twice the length and width (the shipped region: 0.98 x 0.48 m at
  // 10,000 balls) to the same height, the box 10 mm beyond the region as shipped.
  auto extent = [](const nlohmann::json& row, int a) {
    return row["insert_hi_m"][a].get<double>() - row["insert_lo_m"][a].get<double>();
  };
  EXPECT_NEAR(extent(small, 0), 0.98 * std::sqrt(0.1), 1e-12);
  EXPECT_NEAR(extent(small, 1), 0.48 * std::sqrt(0.1), 1e-12);
  for (int a = 0; a < 2; ++a) {
    EXPECT_NEAR(extent(big, a), 2.0 * extent(small, a), 1e-12);
    EXPECT_NEAR(big["box_hi_m"][a].get<double>() - big["insert_hi_m"][a].get<double>(), 0.01, 1e-12);
  }
  EXPECT_EQ(extent(big, 2), extent(small, 2));
  EXPECT_EQ(big["box_hi_m"][2], small["box_hi_m"][2]);
  EXPECT_EQ(small["settle"]["steps"], 20);
  EXPECT_EQ(small["cut"]["steps"], 10);
  const double ns_small = small["total"]["ns_per_particle_step"], ns_big = big["total"]["ns_per_particle_step"];
  EXPECT_GT(ns_small, 0.0);
  EXPECT_DOUBLE_EQ(small["cost_ratio_to_first"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(big["cost_ratio_to_first"].get<double>(), ns_big / ns_small);
  // ns per particle-step is wall time over balls x steps.
  EXPECT_NEAR(ns_big, 1e9 * big["total"]["wall_s"].get<double>() / (4000.0 * 30.0), 1e-9 * ns_big);

  const auto& c = j["threads_compare"];
  EXPECT_EQ(c["balls"], 1000);
  EXPECT_EQ(c["threads"], nlohmann::json::array({1, 2}));
  EXPECT_DOUBLE_EQ(c["speed_up"].get<double>(), c["wall_s"][0].get<double>() / c["wall_s"][1].get<double>());
  // The 2-thread side is the sweep's own run of that size.
  EXPECT_EQ(c["wall_s"][1], small["total"]["wall_s"]);
  EXPECT_NE(r.err.find("1000 balls, 1 thread:"), std::string::npos) << r.err;
}

TEST(BenchScalingCli, ThreadComparisonNeedsMoreThanOneThread) {
  const fs::path dir = cliapp::fresh_dir("bench", "scaling_one");
  const cliapp::CmdResult r = cliapp::run_in("bench scaling --sizes 1000 --threads 1 --threads-compare", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--threads-compare"), std::string::npos) << r.err;
}
