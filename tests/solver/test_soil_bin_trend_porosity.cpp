// Paper Fig. 9: draft falls as the initial porosity rises (33 -> 43 %).
#include "soil_bin_trend_support.hpp"

TEST(SoilBinTrend, DraftFallsAsPorosityRises) {
  const nlohmann::json kBin = {{"length", 1.0}, {"width", 0.4}, {"height", 0.35}};  // the reduced bin, depth 0.25 m
  const auto t = tilth::solver::testing::soil_bin_trend({{"speed_m_s", 2.1}, {"bin", kBin}, {"soil", {{"porosity", 0.33}}}},
                                                        {{"speed_m_s", 2.1}, {"bin", kBin}, {"soil", {{"porosity", 0.43}}}});
  EXPECT_GT(t.low - t.high, 3.0 * t.se);
}
