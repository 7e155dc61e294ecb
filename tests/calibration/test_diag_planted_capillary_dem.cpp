// Issue 6's acceptance for capillary on the DEM itself (label slow): the committed planted shear box
// (experiments_data/planted/planted_capillary_shear_box.json: the reduced direct shear box at
// 10-40 kPa, the paper's final values WITH liquid bridges at water content 0.06, 2% noise,
// specimen 7; synthetic, `scripts/regenerate_reference.sh planted:capillary_shear_box`), fitted by
// the undamped baseline with E_c re-tuned (experiments_data/planted/jobs/capillary_shear_box_only.json),
// run as `tilth fit` → `tilth diagnose` → `tilth diagnose --add capillary` in process.
//
// A bridge cohesion and a rolling torque both raise the shear strength, and rolling's straight
// line has the lower ΔBIC here; what puts capillary first is the J test: capillary explains a
// significant part of the misfit beyond rolling resistance, rolling nothing beyond capillary.
//
// Why the shear box alone: the same test on the planted soil bin beside it
// (capillary_baseline_plain.json, four specimens a speed) also passes,
// with capillary first by its trial step, but costs about 600 core-seconds; with the planted
// tool-friction, rolling and null tests beside it the CI took 26 min of its 30. It is measured in
// docs/measurements.md and the trial steps are checked on the analytic battery
// (test_diag_trial_step.cpp).
//
// Measured by the CLI (dated in docs/measurements.md; `tilth fit JOB --out csb --threads 2 && tilth diagnose csb &&
// tilth diagnose csb --add capillary`, 57 s on 2 cores): capillary first, Bonferroni p 8.4e-9,
// encompassing rolling (p 2.8e-6 against 1); RMS 3.65 → 1.02, drop 147.8 against the straight
// line's 99.8 (ratio 1.48) and the refit start's secant 150.0 (0.99); capillary_water 0.0126
// [0.0076, 0.0176] (the planted 0.06 outside: the bridge force saturates once a bridge forms, so w
// is not identified beyond that; docs/measurements.md).
#include <gtest/gtest.h>

#include "planted_dem_support.hpp"

namespace {

const planteddem::PlantedRun& shared() {
  static const planteddem::PlantedRun run =
      planteddem::run_planted("capillary_shear_box_only.json", "capillary", "planted_capillary_dem");
  return run;
}

}  // namespace

TEST(PlantedCapillaryDem, BaselineMissesAndCapillaryRanksFirstWithPBelowOnePercent) {
  const auto& r = shared();
  planteddem::expect_baseline_misses_and_effect_ranks_first(r, "capillary");
  ASSERT_FALSE(r.d.candidates.empty());
  const auto& top = r.d.candidates.front();
  // The one-step estimate switches the bridges on.
  EXPECT_GT(top.parameters.at(0).one_step, 0.0);
  // First over rolling resistance by the J test: a significant part beyond it, nothing the other way.
  EXPECT_EQ(top.encompasses, "rolling_resistance");
  EXPECT_LT(top.p_encompassing[0], 0.01);
  EXPECT_GE(top.p_encompassing[1], 0.01);
}

// `--add capillary`: the error falls to the noise and the drop is what the diagnosis predicted.
TEST(PlantedCapillaryDem, AddCapillaryFallsToTheNoiseWithTheDropTheDiagnosisPredicted) {
  const auto& r = shared();
  planteddem::expect_add_falls_to_the_noise_with_the_predicted_drop(r, "capillary");
  EXPECT_GT(r.added.before.rms, 3.0) << "the baseline misses the bridges";
  // The bridges are on: the water content is off its neutral 0 and inside its bounds.
  ASSERT_EQ(r.added.effect_parameters.size(), 1u);
  EXPECT_GT(r.added.effect_parameters[0].value, 0.0);
  EXPECT_LT(r.added.effect_parameters[0].value, 0.4);
}
