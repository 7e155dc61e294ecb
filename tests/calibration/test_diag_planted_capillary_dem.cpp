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
#include <filesystem>

#include "test_diag_support.hpp"
#include "tilth/calibration/diagnosis/add_effect.hpp"
#include "tilth/calibration/diagnosis/diagnosis.hpp"
#include "tilth/calibration/diagnosis/trial_step.hpp"

using namespace tilth::calibration;

namespace {

struct PlantedRun {
  diagtest::Fitted f;
  Diagnosis d;
  AddEffectResult added;  // `--add capillary`
};

const PlantedRun& shared() {
  static const PlantedRun run = [] {
    diagtest::register_all();
    const auto dir = diagtest::temp_dir("planted_capillary_dem");
    ExecutorOptions o;
    o.threads = 2;
    o.quiet = true;
    o.store_path = (dir / "store").string();
    auto exec = make_executor(o);
    PlantedRun r;
    const std::string job =
        (std::filesystem::path(TILTH_SOURCE_DIR) / "experiments_data/planted/jobs/capillary_baseline_plain.json").string();
    r.f = diagtest::fit_job(job, *exec);
    r.d = diagnose(r.f.job, r.f.fit, *exec);
    std::cout << diagnosis_summary_text(r.d);
    r.added = add_effect(r.f.job, r.f.fit, "capillary", *exec);
    std::cout << before_after_markdown(r.added);
    return r;
  }();
  return run;
}

}  // namespace

TEST(PlantedCapillaryDem, BaselineMissesAndCapillaryRanksFirstWithPBelowOnePercent) {
  const PlantedRun& r = shared();
  EXPECT_LT(r.f.fit.p_value, 1e-4) << "the baseline must miss the planted bridges";
  ASSERT_FALSE(r.d.candidates.empty());
  const Candidate& top = r.d.candidates.front();
  EXPECT_EQ(top.effect, "capillary");
  EXPECT_EQ(top.rank, 1);
  EXPECT_TRUE(top.significant);
  EXPECT_LT(top.p_bonferroni, 0.01);
  // The one-step estimate switches the bridges on.
  EXPECT_GT(top.parameters.at(0).one_step, 0.0);
  // Cost: at most 2 evaluations per parameter of each candidate, the trial runs included.
  for (const auto& c : r.d.candidates) EXPECT_LE(c.evaluations, 2 * c.parameters.size()) << c.effect;
}

TEST(PlantedCapillaryDem, TrialStepsRanOnEverySignificantCandidateAndOrderThem) {
  const PlantedRun& r = shared();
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
  const PlantedRun& r = shared();
  const AddEffectResult& a = r.added;
  ASSERT_FALSE(a.refit_worse_than_baseline());
  EXPECT_GT(a.before.rms, 3.0) << "the baseline misses the bridges";
  EXPECT_LE(a.after.rms, 1.5);
  const Candidate& diagnosed = r.d.candidates.front();
  ASSERT_EQ(diagnosed.effect, "capillary");
  ASSERT_TRUE(std::isfinite(diagnosed.trial.secant_drop));
  const double ratio = a.actual_drop / diagnosed.trial.secant_drop;
  std::cout << "actual drop " << a.actual_drop << "; diagnosis's secant " << diagnosed.trial.secant_drop
            << " (ratio " << ratio << "), straight line " << a.predicted_drop << " (ratio " << a.drop_ratio
            << "), refit start's secant " << a.predicted_drop_secant << " (ratio " << a.drop_ratio_secant << ")\n";
  EXPECT_GT(ratio, 0.5);
  EXPECT_LT(ratio, 2.0);
  // The refit's own secant (through the one-step start's run, the re-tuned parameters at θ̂) agrees.
  EXPECT_GT(a.drop_ratio_secant, 0.5);
  EXPECT_LT(a.drop_ratio_secant, 2.0);
  // The bridges are on: the water content is off its neutral 0 and inside its bounds.
  ASSERT_EQ(a.effect_parameters.size(), 1u);
  EXPECT_GT(a.effect_parameters[0].value, 0.0);
  EXPECT_LT(a.effect_parameters[0].value, 0.4);
}
