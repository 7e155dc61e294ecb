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
// points (0.248 [0.173, 0.322]) but costs about 850 core-seconds, more than the CI's 30 minutes
// hold beside the reproduction; on two, about 450. The price: a two-specimen mean scatters about
// 4%, more than the ratio's finite difference at the job's step 0.05 moves the draft, so the
// refit's final column for the ratio is the scatter's (signal/noise energy 0.91) and the final
// Jacobian measures it again at 0.2 (4.46; fit.cpp, widen_noise_dominated_steps), which is where
// its interval comes from. The shear box stays: it holds E_c, which a soil bin alone lets mimic
// half the tool's signature (docs/measurements.md).
//
// Measured by the CLI (dated in docs/measurements.md; `tilth fit JOB --out tf2 --threads 2 && tilth diagnose tf2 &&
// tilth diagnose tf2 --add tool_friction`, 3 min 46 s on 2 cores): tool friction first and alone
// significant, Bonferroni p 1.0e-5, one-step estimate 0.209; RMS 1.97 → 1.07, drop 65.9 against
// the straight line's 92.6 (ratio 0.71) and the refit start's secant 67.6 (0.98); the ratio 0.241
// [0.134, 0.349], the planted 0.25 inside; E_c 5.47e5 [5.24e5, 5.70e5].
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
  // A smoother tool, the planted ratio 0.25 inside the refit's 95% interval, which the widened
  // final difference gives.
  planteddem::expect_planted_inside(r, 0.25);
  EXPECT_LT(r.added.effect_parameters.at(0).value, 1.0);
  bool widened = false;
  for (const auto& w : r.added.fit.identifiability.widened_steps) widened = widened || w.parameter == "tool_mu_ratio";
  EXPECT_TRUE(widened) << "the ratio's column at the job's step is the two-specimen scatter's";
  // E_c, held by the shear box, stays identified and holds the planted 5.5e5.
  for (const auto& p : r.added.after_parameters)
    if (p.name == "E_c") {
      EXPECT_TRUE(p.identified);
      EXPECT_LE(p.interval_lo, 5.5e5);
      EXPECT_GE(p.interval_hi, 5.5e5);
    }
}
