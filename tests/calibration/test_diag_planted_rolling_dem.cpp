// Issue 6's acceptance for rolling resistance on the DEM itself (label slow): the committed planted
// shear box (experiments_data/planted/planted_rolling_strong_shear_box.json: the reduced direct shear
// box at 10-40 kPa, peak and residual stress and pre-peak stiffness, the paper's final values WITH a
// rolling-friction torque at mu_r 0.1, 2% noise; synthetic, `scripts/regenerate_reference.sh
// planted:rolling_strong`), fitted by the undamped baseline with E_c re-tuned
// (experiments_data/planted/jobs/rolling_strong_shear_box_only.json), run as `tilth fit` →
// `tilth diagnose` → `tilth diagnose --add rolling_resistance` in process.
//
// Why the shear box alone: the torque acts on every ball-ball contact, so the shear box carries its
// signature (+11-20% on the peak and residual stress) at about 0.7 core-seconds a test; the same job
// with the planted soil bin beside it (rolling_strong_baseline_plain.json, four specimens a speed)
// also passes, but costs about 590 core-seconds, which the CI's 30 minutes cannot hold beside the
// reproduction (it is in a34a53e and measured in docs/measurements.md). The shear-box data are
// on the fits' specimen (seed 7, common random numbers), so what separates model and data is the
// torque and the 2% noise.
//
// Measured by the CLI (dated in docs/measurements.md; `tilth fit JOB --out rsb --threads 2 && tilth diagnose rsb &&
// tilth diagnose rsb --add rolling_resistance`, 57 s on 2 cores): rolling first, Bonferroni p 1.4e-25
// (capillary second, 2.5e-9, its order against rolling left to `--add best`); RMS 5.75 → 0.67, drop
// 391 against the straight line's 318 (ratio 1.23) and the refit start's secant 382 (1.02);
// mu_r 0.098 [0.079, 0.117].
#include <gtest/gtest.h>

#include "planted_dem_support.hpp"

namespace {

const planteddem::PlantedRun& shared() {
  static const planteddem::PlantedRun run =
      planteddem::run_planted("rolling_strong_shear_box_only.json", "rolling_resistance", "planted_rolling_dem");
  return run;
}

}  // namespace

TEST(PlantedRollingDem, BaselineMissesAndRollingRanksFirstWithPBelowOnePercent) {
  const auto& r = shared();
  planteddem::expect_baseline_misses_and_effect_ranks_first(r, "rolling_resistance");
  // The one-step estimate switches the torque on.
  ASSERT_FALSE(r.d.candidates.empty());
  EXPECT_GT(r.d.candidates.front().parameters.at(0).one_step, 0.0);
  // The tool's own effects have nothing to act on in a shear box: reported untestable, not ranked.
  bool tool_listed = false;
  for (const auto& c : r.d.candidates) {
    if (c.effect != "tool_friction") continue;
    tool_listed = true;
    EXPECT_EQ(c.status, "no_signature");
  }
  EXPECT_TRUE(tool_listed);
}

TEST(PlantedRollingDem, AddRollingFallsToTheNoiseWithTheDropTheDiagnosisPredicted) {
  const auto& r = shared();
  planteddem::expect_add_falls_to_the_noise_with_the_predicted_drop(r, "rolling_resistance");
  // The torque is on and the planted mu_r = 0.1 lies inside the refit's 95% interval.
  ASSERT_EQ(r.added.effect_parameters.size(), 1u);
  const auto& mu_r = r.added.effect_parameters[0];
  EXPECT_GT(mu_r.value, 0.0);
  EXPECT_LE(mu_r.interval_lo, 0.1) << mu_r.value;
  EXPECT_GE(mu_r.interval_hi, 0.1) << mu_r.value;
}
