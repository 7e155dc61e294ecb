#pragma once
// Shared by the soil-bin trend tests (header only): reduced-fidelity runs at two levels of one
// input and two seeds each; the run-to-run noise is measured from the seed pairs, not assumed.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tilth/solver/scenarios/soil_bin.hpp"

namespace tilth::solver::testing {

inline double soil_bin_draft(nlohmann::json j, std::uint64_t seed) {
  j["fidelity"] = "reduced";
  j["seed"] = seed;
  j["threads"] = 1;
  j["cache_dir"] = ::testing::TempDir() + "/tilth_soil_bin_trend_cache";
  if (!j.contains("effects")) j["effects"] = {{"damping_line", "off"}};  // the trends of Figs. 8-10 are without damping
  if (!j.contains("bin")) j["bin"] = {{"length", 0.8}, {"width", 0.4}, {"height", 0.35}};
  const SoilBinSpec s = soil_bin_spec_from_json(j, "trend test");
  const SoilBinResult r = run_soil_bin(s);
  EXPECT_TRUE(r.steady) << r.steady_note;
  return r.draft_N;
}

struct Trend {
  double low = 0, high = 0;  // means over the seeds
  double noise = 0;          // pooled single-run sd (seed to seed)
  double se = 0;             // standard error of high - low = noise sqrt(2/seeds)
};

// Draft at two scenario variants, seeds 1..seeds each (common random numbers across variants).
inline Trend soil_bin_trend(const nlohmann::json& low, const nlohmann::json& high, int seeds = 2) {
  std::vector<double> a, b;
  for (int k = 1; k <= seeds; ++k) {
    a.push_back(soil_bin_draft(low, static_cast<std::uint64_t>(k)));
    b.push_back(soil_bin_draft(high, static_cast<std::uint64_t>(k)));
  }
  Trend t;
  for (int k = 0; k < seeds; ++k) {
    t.low += a[k] / seeds;
    t.high += b[k] / seeds;
  }
  double ss = 0.0;
  for (int k = 0; k < seeds; ++k) ss += (a[k] - t.low) * (a[k] - t.low) + (b[k] - t.high) * (b[k] - t.high);
  t.noise = std::sqrt(ss / (2.0 * (seeds - 1)));
  t.se = t.noise * std::sqrt(2.0 / seeds);
  std::printf("trend over %d seeds: low %.1f  high %.1f  seed-to-seed sd %.1f N, se of difference %.1f N\n", seeds, t.low, t.high, t.noise, t.se);
  return t;
}

}  // namespace tilth::solver::testing
