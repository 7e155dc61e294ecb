// The paper's damping line raises the draft at low speed (c(0.8) = 20.6 Ns/m) by more than the
// run-to-run noise, and changes nothing at all above 2.32 m/s (c = 0: the same run, bit for bit).
//
// Why a 2.0 m reduced bin and three seeds: in the 1.0 m bin one run's steady window is only ~0.6 m
// of travel and the seed-to-seed sd of the draft at 0.8 m/s is ~100 N (undamped) and ~55 N (damped)
// against a damping effect of ~100 N, so two seeds gave only ~2 standard errors. Over 2.0 m of bin
// (seeds 1-6 measured) the undamped sd falls to ~10 N; the damped runs stay noisier (~90 N: with
// the full dashpot the soil ahead of the tool fails in larger, stickier blocks); seeds 1-3 give an
// effect of ~194 N against a standard error of the difference of ~55 N (3.5 se). The margin is
// 3 standard errors and twice the single-run sd, both measured here from the seeds.
#include "soil_bin_trend_support.hpp"

TEST(SoilBinTrend, DampingRaisesLowSpeedDraftAndNothingAbove232) {
  const nlohmann::json kLongBin = {{"length", 2.0}, {"width", 0.4}, {"height", 0.35}};
  const auto low = tilth::solver::testing::soil_bin_trend({{"speed_m_s", 0.8}, {"bin", kLongBin}, {"effects", {{"damping_line", "off"}}}},
                                                          {{"speed_m_s", 0.8}, {"bin", kLongBin}, {"effects", {{"damping_line", "paper"}}}}, 3);
  EXPECT_GT(low.high - low.low, 3.0 * low.se);
  EXPECT_GT(low.high - low.low, 2.0 * low.noise);
  const double off = tilth::solver::testing::soil_bin_draft({{"speed_m_s", 2.8}, {"depth_m", 0.15}, {"effects", {{"damping_line", "off"}}}}, 1);
  const double on = tilth::solver::testing::soil_bin_draft({{"speed_m_s", 2.8}, {"depth_m", 0.15}, {"effects", {{"damping_line", "paper"}}}}, 1);
  EXPECT_EQ(off, on);
}
