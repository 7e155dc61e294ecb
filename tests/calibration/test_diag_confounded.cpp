// Confounded case: when the fit already re-tunes a parameter that can mimic an effect exactly,
// the effect is marked confounded (ν below the stated threshold), named with what mimics it, and
// not ranked. Here capillary cohesion vs a free soil cohesion, and tool friction vs a free
// soil–tool friction angle δ.
#include <gtest/gtest.h>

#include "test_diag_support.hpp"
#include "tilth/calibration/diagnosis/diagnosis.hpp"

using namespace tilth::calibration;

namespace {
void expect_confounded(const std::string& effect, const std::map<std::string, double>& strength,
                       const std::string& mimic) {
  diagtest::register_all();
  const auto dir = diagtest::temp_dir("conf_" + effect);
  auto truth = diagtest::soil();
  for (const auto& [k, v] : strength) truth[k] = v;
  const auto data = diagtest::write_draft_data(dir, truth, 55);
  auto exec = diagtest::executor();
  const auto f = diagtest::fit_job(diagtest::write_job(dir, data, {"gamma_kg_m3", mimic}), *exec);
  const Diagnosis d = diagnose(f.job, f.fit, *exec);
  std::cout << diagnosis_summary_text(d);
  const Candidate& c = candidate(d, effect);
  EXPECT_EQ(c.status, "confounded");
  EXPECT_TRUE(c.test.confounded);
  EXPECT_LT(c.test.nu, d.options.nu_threshold);
  EXPECT_EQ(c.rank, 0);
  EXPECT_FALSE(c.significant);
  ASSERT_FALSE(c.mimicked_by.empty());
  EXPECT_EQ(c.mimicked_by.front(), mimic);
  bool said = false;
  for (const auto& s : d.findings) said |= s.find(effect + " is confounded") != std::string::npos;
  EXPECT_TRUE(said);
}
}  // namespace

TEST(DiagnosisConfounded, CapillaryWithFreeCohesion) {
  expect_confounded("capillary", {{"capillary_water", 0.06}}, "cohesion_Pa");
}
TEST(DiagnosisConfounded, ToolFrictionWithFreeDelta) {
  expect_confounded("tool_friction", {{"tool_mu_ratio", 1.4}}, "delta_deg");
}
