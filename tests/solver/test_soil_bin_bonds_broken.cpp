// Where the bonds of the bonded soil bin break. The tool's path (its y extent, above its lowest
// point) must lose a larger share of its bonds than the rest of the bin, the in/out split must add up
// to the overall fraction, and the broken fraction can only grow along the cut. Reduced fidelity,
// 2.1 m/s, 0.25 m, no damping (~1.6 s).
#include <cmath>

#include <gtest/gtest.h>

#include "tilth/solver/scenarios/soil_bin.hpp"

using namespace tilth::solver;

TEST(SoilBinBonds, PathLosesMoreBondsThanTheRestAndTheSplitAddsUp) {
  const nlohmann::json j = {{"fidelity", "reduced"}, {"seed", 1}, {"threads", 1}, {"speed_m_s", 2.1}, {"depth_m", 0.25},
                            {"effects", {{"damping_line", "off"}}}, {"bonds", {{"enabled", true}}},
                            {"cache_dir", ::testing::TempDir() + "/tilth_soil_bin_bonds_cache"}};
  const SoilBinResult r = run_soil_bin(soil_bin_spec_from_json(j, "bonds test"));
  ASSERT_FALSE(std::isnan(r.bonds_broken_fraction));
  ASSERT_GT(r.bonds_in_path, 100u);
  ASSERT_GT(r.bonds_outside_path, 100u);
  const double n_in = static_cast<double>(r.bonds_in_path), n_out = static_cast<double>(r.bonds_outside_path);
  EXPECT_NEAR((r.bonds_broken_in_path * n_in + r.bonds_broken_outside_path * n_out) / (n_in + n_out), r.bonds_broken_fraction, 1e-12);
  EXPECT_GT(r.bonds_broken_in_path, r.bonds_broken_outside_path);
  EXPECT_GT(r.bonds_broken_in_path, 0.5);  // the tool does cut through the bonded soil
  // The broken-fraction series starts at zero and never decreases (a bond breaks for good).
  ASSERT_FALSE(r.bonds_broken.empty());
  EXPECT_LT(r.bonds_broken.front(), 0.05);
  for (std::size_t k = 1; k < r.bonds_broken.size(); ++k) EXPECT_GE(r.bonds_broken[k], r.bonds_broken[k - 1]);
  EXPECT_LE(r.bonds_broken.back(), r.bonds_broken_fraction);  // the last sample may precede the last step
}
