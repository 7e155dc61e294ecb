// Null case: data from the baseline model itself (2% noise, many seeds). No effect may reach
// significance more often than the level allows, and the raw p-values must look uniform.
#include <gtest/gtest.h>

#include "test_diag_support.hpp"
#include "tilth/calibration/diagnosis/diagnosis.hpp"

using namespace tilth::calibration;

TEST(DiagnosisNull, FalsePositiveRateIsConsistentWithTheLevel) {
  diagtest::register_all();
  auto exec = diagtest::executor();
  const int seeds = 40;
  int family_rejections = 0, raw_rejections = 0, tests = 0, generic_family_rejections = 0, restricted = 0, inside = 0;
  int below_01 = 0, below_03 = 0;
  double p_sum = 0.0;
  for (int s = 0; s < seeds; ++s) {
    const auto dir = diagtest::temp_dir("null");
    const auto data = diagtest::write_draft_data(dir, diagtest::soil(), 1000 + s);
    const auto f = diagtest::fit_job(diagtest::write_job(dir, data, {"gamma_kg_m3"}), *exec);
    const Diagnosis d = diagnose(f.job, f.fit, *exec);
    bool any = false, any_generic = false;
    for (const auto& c : d.candidates) {
      if (c.status != "ranked") continue;
      ++tests;
      if (c.test.p_value < 0.01) ++raw_rejections;
      if (c.significant) any = true;
      // Every builtin is tested one-sided (restriction.hpp), its p the chi-bar-squared tail
      // Σ w_i P(χ²(i) > LM): a point mass w₀ at LM = 0 (p = 1), and below 1 − w₀ (≥ ½) the
      // p-value is uniform under the null, P(p < α) = α. So the levels are checked at 0.1 and 0.3.
      if (c.test.restricted) {
        ++restricted;
        below_01 += c.test.p_value < 0.1;
        below_03 += c.test.p_value < 0.3;
        EXPECT_LE(c.test.LM, c.test.LM_unrestricted + 1e-12) << c.effect;
        continue;
      }
      ++inside;
      p_sum += c.test.p_value;
      below_01 += c.test.p_value < 0.1;
      below_03 += c.test.p_value < 0.3;
    }
    for (const auto& g : d.generic)
      if (g.significant) any_generic = true;
    family_rejections += any;
    generic_family_rejections += any_generic;
  }
  std::cout << "family-wise rejections " << family_rejections << "/" << seeds << ", raw p<0.01: " << raw_rejections
            << "/" << tests << ", generic family-wise " << generic_family_rejections << "/" << seeds
            << ", restricted " << restricted << ", mean p inside " << p_sum / inside << ", p < 0.1: " << below_01
            << ", p < 0.3: " << below_03 << "\n";
  EXPECT_EQ(tests, 4 * seeds);  // every registered effect is testable on this design
  // Family-wise level 1%: Binomial(40, ≤ 0.01) ≥ 3 has probability < 0.008.
  EXPECT_LE(family_rejections, 2);
  EXPECT_LE(generic_family_rejections, 2);
  // Per test 1%: Binomial(160, 0.01) has mean 1.6; ≥ 7 has probability < 0.002.
  EXPECT_LE(raw_rejections, 6);
  // Raw p-values of a valid test hold their level under the null (above: uniform below 1 − w₀).
  // 160 tests, 4 per data set (correlated): expected 16 below 0.1 and 48 below 0.3, allowed
  // about ±3 binomial SDs.
  EXPECT_GE(below_01, 5);
  EXPECT_LE(below_01, 28);
  EXPECT_GE(below_03, 30);
  EXPECT_LE(below_03, 66);
  EXPECT_GT(inside, 0);
}
