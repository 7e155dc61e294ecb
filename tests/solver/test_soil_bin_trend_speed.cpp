// Draft rises with speed (no damping: the inertial term, PHYSICS §6), 0.8 -> 4.1 m/s, in the
// reduced bin at 0.25 m depth; margin 3 standard errors of the difference from two seeds each.
#include "soil_bin_trend_support.hpp"

TEST(SoilBinTrend, DraftRisesWithSpeed) {
  const nlohmann::json kBin = {{"length", 1.0}, {"width", 0.4}, {"height", 0.35}};
  const auto t = tilth::solver::testing::soil_bin_trend({{"speed_m_s", 0.8}, {"bin", kBin}}, {{"speed_m_s", 4.1}, {"bin", kBin}});
  EXPECT_GT(t.high - t.low, 3.0 * t.se);
}
