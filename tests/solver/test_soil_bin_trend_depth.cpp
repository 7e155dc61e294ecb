// Paper Fig. 10: draft rises with depth, over the whole range 0.05 -> 0.25 -> 0.45 m. Reduced
// fidelity in a deeper reduced bin (0.8 x 0.4 x 0.55 m, 1159 balls, settled surface ~0.57 m) so the
// tool at 0.45 m still has ~2 ball diameters of soil below it. Each step must exceed 3 standard
// errors of the difference, the seed-to-seed sd measured from two seeds per depth.
#include "soil_bin_trend_support.hpp"

TEST(SoilBinTrend, DraftRisesWithDepthFrom005To045) {
  const nlohmann::json kDeepBin = {{"length", 0.8}, {"width", 0.4}, {"height", 0.55}};
  auto at = [&](double depth) { return nlohmann::json{{"depth_m", depth}, {"speed_m_s", 2.1}, {"bin", kDeepBin}}; };
  const auto shallow = tilth::solver::testing::soil_bin_trend(at(0.05), at(0.25));
  EXPECT_GT(shallow.high - shallow.low, 3.0 * shallow.se);
  EXPECT_GT(shallow.high, 2.0 * shallow.low);
  const auto deep = tilth::solver::testing::soil_bin_trend(at(0.25), at(0.45));
  EXPECT_GT(deep.high - deep.low, 3.0 * deep.se);
  EXPECT_GT(deep.high - deep.low, deep.noise);
}
