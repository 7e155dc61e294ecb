// Paper Fig. 8: draft rises with friction (ball–ball and ball–tool μ 0.1 -> 1).
#include "soil_bin_trend_support.hpp"

TEST(SoilBinTrend, DraftRisesWithFriction) {
  const auto t = tilth::solver::testing::soil_bin_trend({{"speed_m_s", 2.1}, {"depth_m", 0.15}, {"contact", {{"mu", 0.1}}}},
                                                        {{"speed_m_s", 2.1}, {"depth_m", 0.15}, {"contact", {{"mu", 1.0}}}});
  EXPECT_GT(t.high - t.low, 3.0 * t.se);
}
