// The shipped soil-bin scenario files parse, and the paper fidelity resolves PHYSICS §7 as stated:
// 10,000 balls fill the 1 x 1 x 0.45 m bin at 37.36 % porosity with r_max/r_min = 1.3.
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "tilth/solver/scenarios/soil_bin.hpp"

using namespace tilth::solver;

namespace {
SoilBinSpec load(const std::string& name) {
  const std::string p = std::string(TILTH_SOURCE_DIR) + "/solver/scenarios/" + name;
  std::ifstream in(p);
  return soil_bin_spec_from_json(nlohmann::json::parse(in), p);
}
}  // namespace

TEST(SoilBinFiles, PaperFidelityHoldsTenThousandBallsInThePapersBin) {
  const SoilBinSpec s = load("soil_bin_paper.json");
  EXPECT_EQ(s.fidelity, "paper");
  EXPECT_DOUBLE_EQ(s.length, 1.0);
  EXPECT_DOUBLE_EQ(s.width, 1.0);
  EXPECT_DOUBLE_EQ(s.height, 0.45);
  EXPECT_TRUE(s.bonds);
  EXPECT_DOUBLE_EQ(effect_value(s.effects, "damping_line", "c0"), 31.5);
  EXPECT_DOUBLE_EQ(effect_value(s.effects, "damping_line", "c1"), -13.6);
  const double a = s.sizes.r_min, b = s.sizes.r_max;
  EXPECT_NEAR(b / a, 1.3, 1e-3);
  const double mean_v = 4.0 / 3.0 * kPi * (std::pow(b, 4) - std::pow(a, 4)) / (4.0 * (b - a));
  EXPECT_NEAR((1.0 - 0.3736) * 0.45 / mean_v, 10000.0, 10.0);  // 10,005 with the rounded radii
  // E_c = 0.55 MPa gives kn = pi R E_c / 2 spanning the paper's Kn = 1.73e4 N/m.
  EXPECT_LT(kPi * a * 0.55e6 / 2, 1.73e4);
  EXPECT_GT(kPi * b * 0.55e6 / 2, 1.73e4);
  const SoilBinSpec r = load("soil_bin_reduced.json");
  EXPECT_EQ(r.fidelity, "reduced");
  EXPECT_NEAR(r.sizes.r_min / a, 1.5, 1e-9);  // only sizes differ
  EXPECT_DOUBLE_EQ(r.mu, s.mu);
  EXPECT_DOUBLE_EQ(r.E_c, s.E_c);
}

TEST(SoilBinFiles, DampingDefaultsToThePapersLineAndCanBeSwitchedOff) {
  const SoilBinSpec d = soil_bin_spec_from_json(nlohmann::json::object(), "default.json");
  const EffectSet on(d.effects, "default.json", "soil_bin");
  EXPECT_DOUBLE_EQ(on.dashpot(0.8), 31.5 - 13.6 * 0.8);
  EXPECT_DOUBLE_EQ(on.dashpot(2.8), 0.0);  // clamped at zero above 31.5 / 13.6 = 2.32 m/s
  const SoilBinSpec off = soil_bin_spec_from_json({{"effects", {{"damping_line", "off"}}}}, "off.json");
  EXPECT_DOUBLE_EQ(EffectSet(off.effects, "off.json", "soil_bin").dashpot(0.8), 0.0);
  // The paper's line by its preset name, and a line of one's own.
  const SoilBinSpec paper = soil_bin_spec_from_json({{"effects", {{"damping_line", "paper"}}}}, "paper.json");
  EXPECT_DOUBLE_EQ(EffectSet(paper.effects, "paper.json", "soil_bin").dashpot(1.0), 31.5 - 13.6);
  const SoilBinSpec own = soil_bin_spec_from_json({{"effects", {{"damping_line", {{"c0", 10.0}}}}}}, "own.json");
  EXPECT_DOUBLE_EQ(EffectSet(own.effects, "own.json", "soil_bin").dashpot(3.0), 10.0);  // c1 left out: 0
}
