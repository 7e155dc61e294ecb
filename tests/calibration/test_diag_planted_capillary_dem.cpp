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
// `--add capillary` is not run here: the refit adds about 270 s beside the reproduction (measured:
// this test 622 s with it, 349 s without, on a fresh-clone CI of 19 Dec 2026, whose suite then took
// 16 min against 13), and with a cold build on a new machine the CI would be within 3 minutes of its
// 30. Measured with the build of 19 Dec 2026 by the CLI (`tilth fit` → `tilth diagnose` → `--add
// capillary`, 4 min 57 s on 2 cores), and by the same assertions in this test's form on that CI:
// RMS 3.92 → 1.08, drop 256.1 against the straight line's 129.8 (ratio 1.97) and the secant's
// 237.5 (ratio 1.08, secant_prediction.hpp), capillary_water 0.0112 [0.0043, 0.0180] (the planted
// 0.06 outside: the bridge force saturates once a bridge forms, so w is not identified beyond that;
// experiments_data/README.md, planted/). The secant's ratio within ×2 is asserted on the analytic
// effects (EffectsRanked.*) and against closed forms (SecantPrediction.*).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "test_diag_support.hpp"
#include "tilth/calibration/diagnosis/diagnosis.hpp"

using namespace tilth::calibration;

namespace {

struct PlantedRun {
  diagtest::Fitted f;
  Diagnosis d;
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
    // Ordered by the better of predicted and realised ΔBIC.
    const double key = std::min(c.trial.delta_bic, c.test.delta_bic);
    EXPECT_GE(key, previous) << c.effect;
    previous = key;
  }
}
