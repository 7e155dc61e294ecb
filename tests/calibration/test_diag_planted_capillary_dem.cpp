// Issue 6's acceptance for the capillary effect on the DEM itself (label slow): the committed
// planted data (experiments_data/planted/: reduced soil bin and shear box, the paper's final values
// WITH liquid bridges at water content 0.06, 2% noise; synthetic), the undamped baseline job
// (experiments_data/planted/jobs/capillary_baseline_plain.json, E_c re-tuned), `tilth fit` →
// `tilth diagnose` in process, with a run store as the CLI has.
//
// The data ask the score test for more than its straight line gives: the bridge force saturates
// once a bridge forms, and the capillary signature at w = 0.005 predicts a drop of 130 against
// rolling resistance's 206. The trial steps (trial_step.hpp) run each significant candidate once at
// its linearised step; capillary's run reaches weighted SS 104, rolling's 152 (baseline 277), so
// capillary ranks first.
//
// `--add capillary` then refits with the bridges on (about 270 s beside the reproduction; measured
// on a fresh-clone CI of 19 Dec 2026, this test took 622 s with it and 349 s without). The CI's
// suite stays near 17 minutes of its 30. Measured by the CLI (`tilth fit` → `tilth diagnose` →
// `--add capillary`, 4 min 57 s on 2 cores): RMS 3.92 → 1.08, drop 256.1 against the straight
// line's 129.8 (ratio 1.97) and the refit start's secant 237.5 (ratio 1.08, secant_prediction.hpp);
// capillary_water 0.0112 [0.0043, 0.0180] (the planted 0.06 outside: the bridge force saturates once
// a bridge forms, so w is not identified beyond that; experiments_data/README.md, planted/).
#include <gtest/gtest.h>

#include <cmath>

#include "planted_dem_support.hpp"

using namespace tilth::calibration;

namespace {

const planteddem::PlantedRun& shared() {
  static const planteddem::PlantedRun run =
      planteddem::run_planted("capillary_baseline_plain.json", "capillary", "planted_capillary_dem");
  return run;
}

}  // namespace

TEST(PlantedCapillaryDem, BaselineMissesAndCapillaryRanksFirstWithPBelowOnePercent) {
  const auto& r = shared();
  planteddem::expect_baseline_misses_and_effect_ranks_first(r, "capillary");
  // The one-step estimate switches the bridges on.
  ASSERT_FALSE(r.d.candidates.empty());
  EXPECT_GT(r.d.candidates.front().parameters.at(0).one_step, 0.0);
}

TEST(PlantedCapillaryDem, TrialStepsRanOnEverySignificantCandidateAndOrderThem) {
  const auto& r = shared();
  double previous = -INFINITY;
  for (const auto& c : r.d.candidates) {
    if (!c.significant) continue;
    ASSERT_TRUE(c.trial.run) << c.effect;
    EXPECT_TRUE(std::isfinite(c.trial.weighted_ss)) << c.effect;
    // Ordered by the better of the realised ΔBIC and the secant's through the trial (the straight
    // line's where the secant is not available).
    const double predicted = std::isfinite(c.trial.secant_delta_bic) ? c.trial.secant_delta_bic : c.test.delta_bic;
    const double key = std::min(c.trial.delta_bic, predicted);
    EXPECT_GE(key, previous) << c.effect;
    previous = key;
  }
}

// `--add capillary`: the error falls to the noise and the drop is what the diagnosis predicted.
// The prediction compared is the secant through capillary's trial run (Candidate::Trial::secant_drop,
// the diagnosis's own figure, which its ranking uses): the straight line from the small step at
// w = 0.005 under-states a law that saturates once a bridge forms (its ratio is printed, and was 1.97
// on the build of 20 Dec 2026), while the secant passes through a run at the one-step estimate.
TEST(PlantedCapillaryDem, AddCapillaryFallsToTheNoiseWithTheDropTheDiagnosisPredicted) {
  const auto& r = shared();
  ASSERT_FALSE(r.d.candidates.empty());
  ASSERT_TRUE(r.d.candidates.front().trial.run) << "capillary's trial ran on the committed set";
  // So the prediction compared is the secant through it, not the straight line's fallback.
  ASSERT_TRUE(std::isfinite(r.d.candidates.front().trial.secant_drop));
  planteddem::expect_add_falls_to_the_noise_with_the_predicted_drop(r, "capillary");
  EXPECT_GT(r.added.before.rms, 3.0) << "the baseline misses the bridges";
  // The bridges are on: the water content is off its neutral 0 and inside its bounds.
  ASSERT_EQ(r.added.effect_parameters.size(), 1u);
  EXPECT_GT(r.added.effect_parameters[0].value, 0.0);
  EXPECT_LT(r.added.effect_parameters[0].value, 0.4);
}
