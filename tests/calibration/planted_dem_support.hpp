#pragma once
// Shared by issue 6's planted-effect acceptance tests on the DEM itself (label slow): a committed
// job of experiments_data/planted/jobs (reduced DEM, the undamped baseline beside data planted with
// one registered effect), run as the CLI runs it — `tilth fit JOB` → `tilth diagnose DIR` →
// `tilth diagnose DIR --add EFFECT` — in process, with a run store as the CLI has, and the
// assertions every registered effect has to meet (issue 6, "Acceptance"):
//   - the baseline misses (χ² p < 1e-4);
//   - the diagnosis ranks the planted effect first, significant, Bonferroni p < 0.01, within the
//     cost of 2 evaluations per parameter of each candidate;
//   - after `--add`, RMS whitened residual ≤ 1.5 and the actual drop within ×2 of the predicted.
// Each effect's own test file adds what its physics says about the refitted parameter.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>

#include "test_diag_support.hpp"
#include "tilth/calibration/diagnosis/add_effect.hpp"
#include "tilth/calibration/diagnosis/diagnosis.hpp"

namespace planteddem {

struct PlantedRun {
  diagtest::Fitted f;
  tilth::calibration::Diagnosis d;
  tilth::calibration::AddEffectResult added;  // `--add EFFECT`
};

// The CLI's three steps on the job file `job_path`, with a run store in `dir`.
inline PlantedRun run_planted_job(const std::string& job_path, const std::string& effect, const std::filesystem::path& dir) {
  using namespace tilth::calibration;
  ExecutorOptions o;
  o.threads = 2;
  o.quiet = true;
  o.store_path = (dir / "store").string();
  auto exec = make_executor(o);
  PlantedRun r;
  r.f = diagtest::fit_job(job_path, *exec);
  r.d = diagnose(r.f.job, r.f.fit, *exec);
  std::cout << diagnosis_summary_text(r.d);
  for (const auto& s : r.d.findings) std::cout << "  " << s << "\n";
  r.added = add_effect(r.f.job, r.f.fit, effect, *exec);
  std::cout << before_after_markdown(r.added);
  return r;
}

// `job` relative to experiments_data/planted/jobs; `scratch` names the scratch directory.
inline PlantedRun run_planted(const std::string& job, const std::string& effect, const std::string& scratch) {
  diagtest::register_all();
  return run_planted_job((std::filesystem::path(TILTH_SOURCE_DIR) / "experiments_data/planted/jobs" / job).string(), effect,
                         diagtest::temp_dir(scratch));
}

inline void expect_baseline_misses_and_effect_ranks_first(const PlantedRun& r, const std::string& effect) {
  EXPECT_LT(r.f.fit.p_value, 1e-4) << "the baseline must miss the planted " << effect;
  ASSERT_FALSE(r.d.candidates.empty());
  const auto& top = r.d.candidates.front();
  EXPECT_EQ(top.effect, effect);
  EXPECT_EQ(top.rank, 1);
  EXPECT_TRUE(top.significant);
  EXPECT_LT(top.p_bonferroni, 0.01);
  // Cost: at most 2 evaluations per parameter of each candidate, the trial runs included.
  for (const auto& c : r.d.candidates) EXPECT_LE(c.evaluations, 2 * c.parameters.size()) << c.effect;
}

// The diagnosis's own prediction of the drop for its first candidate: the secant through its trial
// run where one ran (Candidate::Trial::secant_drop, what the ranking uses), else the score test's
// straight line (Candidate::test.predicted_drop).
inline double diagnosed_drop(const tilth::calibration::Candidate& c) {
  return c.trial.run && std::isfinite(c.trial.secant_drop) ? c.trial.secant_drop : c.test.predicted_drop;
}

inline void expect_add_falls_to_the_noise_with_the_predicted_drop(const PlantedRun& r, const std::string& effect) {
  const auto& a = r.added;
  ASSERT_FALSE(a.refit_worse_than_baseline());
  EXPECT_GT(a.before.rms, 1.5) << "the baseline misses the planted " << effect;
  EXPECT_LE(a.after.rms, 1.5);
  ASSERT_FALSE(r.d.candidates.empty());
  const auto& diagnosed = r.d.candidates.front();
  ASSERT_EQ(diagnosed.effect, effect);
  const double predicted = diagnosed_drop(diagnosed);
  ASSERT_TRUE(std::isfinite(predicted) && predicted > 0.0) << predicted;
  const double ratio = a.actual_drop / predicted;
  std::cout << "actual drop " << a.actual_drop << "; the diagnosis's prediction " << predicted << " (ratio " << ratio
            << "), straight line " << a.predicted_drop << " (ratio " << a.drop_ratio << "), refit start's secant "
            << a.predicted_drop_secant << " (ratio " << a.drop_ratio_secant << ")\n";
  EXPECT_GT(ratio, 0.5);
  EXPECT_LT(ratio, 2.0);
  // The refit's own secant (through the one-step start's run, the re-tuned parameters at θ̂) agrees.
  EXPECT_GT(a.drop_ratio_secant, 0.5);
  EXPECT_LT(a.drop_ratio_secant, 2.0);
}

// The refit's one effect parameter: identified, and the planted value inside its 95% interval.
inline void expect_planted_inside(const PlantedRun& r, double planted) {
  ASSERT_EQ(r.added.effect_parameters.size(), 1u);
  const auto& p = r.added.effect_parameters[0];
  EXPECT_TRUE(p.identified) << p.name;
  EXPECT_LE(p.interval_lo, planted) << p.name << " = " << p.value;
  EXPECT_GE(p.interval_hi, planted) << p.name << " = " << p.value;
}

}  // namespace planteddem
