// Issue 6's acceptance for the ball-tool friction on the DEM itself (label slow): the committed
// planted soil bin (experiments_data/planted/planted_tool_friction_soil_bin.json: the reduced 228 mm
// sweep at 0.25 m, draft and vertical force at the paper's six speeds, the paper's final values
// WITHOUT damping and WITH a tool four times smoother than the soil, tool_mu_ratio 0.25; each value
// the mean of four specimens none of them the fits', 2% noise; synthetic,
// `scripts/regenerate_reference.sh planted:tool_friction`) beside the four-specimen shear box of the
// same planted parameters (planted_tool_friction_replicated_shear_box.json), fitted by the undamped
// baseline with E_c re-tuned, the model averaged over two specimens (seeds 7, 8) in both
// (experiments_data/planted/jobs/tool_friction_baseline_two_specimens.json), run as `tilth fit` →
// `tilth diagnose` → `tilth diagnose --add tool_friction` in process.
//
// Why two specimens: the same job on four (tool_friction_baseline_replicated.json) meets the same
// points and identifies the ratio (0.248 [0.173, 0.322]), but costs about 850 core-seconds, more
// than the CI's 30 minutes hold beside the reproduction; on two, about 450. The price: each
// two-specimen mean is a chaotic draw of about 4%, larger than the 2.5% a finite-difference step of
// the ratio moves the draft, so the refit's Jacobian, corrected for that noise, does not identify
// the ratio (README, planted effects). The shear box stays: it holds E_c, which a soil bin alone
// lets mimic half the tool's signature (experiments_data/README.md).
//
// Measured by the CLI (20 Dec 2026, `tilth fit JOB --out tf2 --threads 2 && tilth diagnose tf2 &&
// tilth diagnose tf2 --add tool_friction`, 3 min 46 s on 2 cores): tool friction first and alone
// significant, Bonferroni p 1.0e-5, one-step estimate 0.209; RMS 1.97 → 1.07, drop 65.9 against
// the straight line's 92.6 (ratio 0.71) and the refit start's secant 67.6 (0.98); the ratio 0.241,
// not identified.
#include <gtest/gtest.h>

#include "planted_dem_support.hpp"

namespace {

const planteddem::PlantedRun& shared() {
  static const planteddem::PlantedRun run =
      planteddem::run_planted("tool_friction_baseline_two_specimens.json", "tool_friction", "planted_tool_friction_dem");
  return run;
}

}  // namespace

TEST(PlantedToolFrictionDem, BaselineMissesAndToolFrictionRanksFirstWithPBelowOnePercent) {
  const auto& r = shared();
  planteddem::expect_baseline_misses_and_effect_ranks_first(r, "tool_friction");
  // The one-step estimate makes the tool smoother than the soil (a ratio below its neutral 1), and
  // no other candidate is significant: the soil's own effects have nothing to explain here.
  ASSERT_FALSE(r.d.candidates.empty());
  EXPECT_LT(r.d.candidates.front().parameters.at(0).one_step, 1.0);
  for (std::size_t k = 1; k < r.d.candidates.size(); ++k)
    EXPECT_FALSE(r.d.candidates[k].significant) << r.d.candidates[k].effect;
}

TEST(PlantedToolFrictionDem, AddToolFrictionFallsToTheNoiseWithTheDropTheDiagnosisPredicted) {
  const auto& r = shared();
  planteddem::expect_add_falls_to_the_noise_with_the_predicted_drop(r, "tool_friction");
  // A smoother tool, inside the registered bounds, no further from the planted 0.25 than the
  // one-step estimate's neighbourhood (the ratio is not identified on two specimens: see above).
  ASSERT_EQ(r.added.effect_parameters.size(), 1u);
  const auto& ratio = r.added.effect_parameters[0];
  EXPECT_LT(ratio.value, 0.5);
  EXPECT_GE(ratio.value, 0.2);
}
