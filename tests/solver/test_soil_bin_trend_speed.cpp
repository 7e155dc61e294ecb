// Draft rises with speed (no damping: the inertial term, PHYSICS §6), 0.8 -> 4.1 m/s.
#include "soil_bin_trend_support.hpp"

TEST(SoilBinTrend, DraftRisesWithSpeed) {
  const auto t = tilth::solver::testing::soil_bin_trend({{"speed_m_s", 0.8}, {"depth_m", 0.15}}, {{"speed_m_s", 4.1}, {"depth_m", 0.15}});
  EXPECT_GT(t.high - t.low, 3.0 * t.se);
}
