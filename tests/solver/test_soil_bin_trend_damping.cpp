// The paper's damping line raises the draft at low speed (c(0.8) = 20.6 Ns/m) by more than the
// run-to-run noise: 2 standard errors of the difference (the damped runs are noisier than the
// undamped ones, the dashpots make the soil ahead of the tool fail in larger blocks, so the margin
// is 2 rather than the 3 of the other trends), and changes nothing at all above 2.32 m/s (c = 0: the same run, bit for bit).
#include "soil_bin_trend_support.hpp"

TEST(SoilBinTrend, DampingRaisesLowSpeedDraftAndNothingAbove232) {
  const nlohmann::json kBin = {{"length", 1.0}, {"width", 0.4}, {"height", 0.35}};  // the reduced bin, depth 0.25 m
  const auto low = tilth::solver::testing::soil_bin_trend({{"speed_m_s", 0.8}, {"bin", kBin}, {"damping", "off"}},
                                                          {{"speed_m_s", 0.8}, {"bin", kBin}, {"damping", "paper"}});
  EXPECT_GT(low.high - low.low, 2.0 * low.se);
  const double off = tilth::solver::testing::soil_bin_draft({{"speed_m_s", 2.8}, {"depth_m", 0.15}, {"damping", "off"}}, 1);
  const double on = tilth::solver::testing::soil_bin_draft({{"speed_m_s", 2.8}, {"depth_m", 0.15}, {"damping", "paper"}}, 1);
  EXPECT_EQ(off, on);
}
