// Paper Fig. 10: draft rises with depth. Reduced fidelity, 0.05 -> 0.25 m (the reduced bin is
// 0.35 m deep); the margin is 3 standard errors of the difference, the
// seed-to-seed sd measured from two seeds per depth.
#include "soil_bin_trend_support.hpp"

TEST(SoilBinTrend, DraftRisesWithDepth) {
  const auto t = tilth::solver::testing::soil_bin_trend({{"depth_m", 0.05}, {"speed_m_s", 2.1}}, {{"depth_m", 0.25}, {"speed_m_s", 2.1}});
  EXPECT_GT(t.high - t.low, 3.0 * t.se);
  EXPECT_GT(t.high, 2.0 * t.low);
}
