// Issue 6's null case on the DEM itself (label slow): data from the baseline model, no effect
// planted (experiments_data/planted/planted_null_shear_box.json: the reduced direct shear box at
// 10-40 kPa, the paper's final values, specimen 7, 2% noise; synthetic, `scripts/regenerate_reference.sh
// planted:null_shear_box`), fitted by the undamped baseline with E_c re-tuned
// (experiments_data/planted/jobs/null_shear_box_only.json) and diagnosed as `tilth fit` →
// `tilth diagnose` in process: no registered effect may reach p < 0.01.
//
// The shear box alone, as PlantedRollingDem's: the full null job with the soil bin beside it
// (null_baseline_plain.json) also finds nothing (smallest Bonferroni p 1; docs/measurements.md)
// but costs about 5 minutes; the analytic null (DiagnosisNull.*) checks the false-positive rate
// over many draws. Here the damping line and tool friction have nothing to act on and are
// reported untestable; rolling resistance and capillary are tested.
//
// Measured by the CLI (30 s on 2 cores; dated in docs/measurements.md): weighted SS 32.1 over 12 rows (RMS 1.64);
// rolling Bonferroni p 0.41, capillary 1; no registered effect significant.
#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>

#include "test_diag_support.hpp"
#include "tilth/calibration/diagnosis/diagnosis.hpp"

using namespace tilth::calibration;

TEST(PlantedNullDem, NoRegisteredEffectReachesOnePercentOnTheBaselinesOwnData) {
  diagtest::register_all();
  const auto dir = diagtest::temp_dir("planted_null_dem");
  ExecutorOptions o;
  o.threads = 2;
  o.quiet = true;
  o.store_path = (dir / "store").string();
  auto exec = make_executor(o);
  const auto f = diagtest::fit_job(
      (std::filesystem::path(TILTH_SOURCE_DIR) / "experiments_data/planted/jobs/null_shear_box_only.json").string(), *exec);
  const auto d = diagnose(f.job, f.fit, *exec);
  std::cout << diagnosis_summary_text(d);
  int tested = 0;
  for (const auto& c : d.candidates) {
    if (c.status == "no_signature") {
      // Only the tool's and the tillage speed's effects have nothing to act on in a shear box.
      EXPECT_TRUE(c.effect == "damping_line" || c.effect == "tool_friction") << c.effect;
      continue;
    }
    ASSERT_TRUE(c.status == "ranked" || c.status == "confounded") << c.effect << ": " << c.status << " " << c.reason;
    ++tested;
    EXPECT_FALSE(c.significant) << c.effect;
    EXPECT_GE(c.p_bonferroni, 0.01) << c.effect;
  }
  EXPECT_EQ(tested, 2) << "rolling resistance and capillary act on a shear box";
  // Cost: at most 2 evaluations per parameter of each candidate.
  for (const auto& c : d.candidates) EXPECT_LE(c.evaluations, 2 * c.parameters.size()) << c.effect;
}
