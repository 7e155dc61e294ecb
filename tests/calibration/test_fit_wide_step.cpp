// The final Jacobian of a stochastic model (fit.cpp, widen_noise_dominated_steps). A prediction
// that scatters by its standard error at every parameter set (a mean of replicate DEM specimens)
// puts that scatter into every difference quotient; the intervals take it out of the information.
// When a column's difference carries no more energy than the scatter does, nothing is left and the
// parameter would be reported not identified, although a wider step resolves it. Such a column is
// measured again at 4 × the step, and again, until its signal stands out. Checked here on the analytic draft model with a reported
// per-run scatter (the chaos wrapper of the diagnosis tests), against:
//   - the same job on the deterministic model: never widened (se = 0 means no noise to rise above);
//   - the same chaotic model at the job's usual step: the column has information, so it keeps its
//     step (a wider one is a secant, less local than the linearisation the intervals stand on).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>

#include "test_diag_support.hpp"
#include "test_simulator_wrappers.hpp"
#include "tilth/calibration/fit/fit_result.hpp"
#include "tilth/calibration/simulation.hpp"

using namespace tilth::calibration;

namespace {

// 1% per run, stated as the run's standard error, against the data's 2%.
constexpr double kScatter = 0.01;

SimulationResult reported_chaos(const SimulationRequest& r, int threads) {
  return tilth::calibration::testing::chaotic_run("analytic.draft_effects", r, threads, kScatter, true);
}

// φ fitted by LM with difference step `diff_step` on `simulator`, on data made by the
// deterministic model at the soil's φ = 32°.
diagtest::Fitted fit_phi(const std::string& simulator, double diff_step, const std::string& name, Executor& exec) {
  const auto dir = diagtest::temp_dir("wide_step_" + name);
  const auto data = diagtest::write_draft_data(dir, diagtest::soil(), 4711);
  const auto job_path = diagtest::write_job(dir, data, {"phi_deg"}, simulator);
  nlohmann::json job;
  std::ifstream(job_path) >> job;
  job["optimiser"] = {{"method", "lm"}, {"max_evaluations", 12}, {"diff_step", diff_step}};
  std::ofstream(job_path) << job.dump(2);
  return diagtest::fit_job(job_path, exec);
}

}  // namespace

TEST(FitWideStep, ANoiseDominatedColumnIsMeasuredAgainAtAWiderStepAndIdentified) {
  diagtest::register_all();
  register_simulator("test.fit_reported_chaos", reported_chaos);
  auto exec = diagtest::executor();
  // A step of 2e-4 of φ's box (0.005°): the difference of two draws of 1% scatter swamps it.
  const auto f = fit_phi("test.fit_reported_chaos", 2e-4, "chaotic", *exec);
  const auto& w = f.fit.identifiability.widened_steps;
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].parameter, "phi_deg");
  std::cout << "phi_deg: S/N " << w[0].signal_to_noise << " at step " << w[0].step << ", " << w[0].widened_signal_to_noise
            << " at " << w[0].widened_step << "\n";
  EXPECT_DOUBLE_EQ(w[0].step, 2e-4);
  // At 2e-4 the column is the scatter's (S/N about 1: S counts the noise N too); widened 4× at a
  // time until its signal stands out (S/N > 4) or the step reaches a quarter of the box.
  EXPECT_LE(w[0].signal_to_noise, 1.0);
  EXPECT_GT(w[0].widened_signal_to_noise, 4.0);
  EXPECT_GT(w[0].widened_step, w[0].step);
  EXPECT_LE(w[0].widened_step, 0.25);
  // Each widening multiplies the step by 4.
  const double rounds = std::log(w[0].widened_step / w[0].step) / std::log(4.0);
  EXPECT_NEAR(rounds, std::round(rounds), 1e-9);
  const auto& p = f.fit.parameter("phi_deg");
  EXPECT_TRUE(p.identified);
  EXPECT_TRUE(std::isfinite(p.se));
  EXPECT_LT(p.interval_lo, p.interval_hi);
  // fit.json keeps the record (to JSON and back).
  const auto back = fit_result_from_json(nlohmann::json::parse(fit_result_to_json(f.fit).dump()));
  ASSERT_EQ(back.identifiability.widened_steps.size(), 1u);
  EXPECT_EQ(back.identifiability.widened_steps[0].parameter, "phi_deg");
  EXPECT_DOUBLE_EQ(back.identifiability.widened_steps[0].widened_signal_to_noise, w[0].widened_signal_to_noise);
}

TEST(FitWideStep, ADeterministicModelAndAColumnWithInformationKeepTheirStep) {
  diagtest::register_all();
  register_simulator("test.fit_reported_chaos", reported_chaos);
  auto exec = diagtest::executor();
  // The deterministic model reports no scatter: the same tiny step stays.
  const auto det = fit_phi("analytic.draft_effects", 2e-4, "deterministic", *exec);
  EXPECT_TRUE(det.fit.identifiability.widened_steps.empty());
  EXPECT_TRUE(det.fit.parameter("phi_deg").identified);
  // The chaotic model at the DEM jobs' step 0.05: the difference stands above the scatter.
  const auto usual = fit_phi("test.fit_reported_chaos", 0.05, "usual", *exec);
  EXPECT_TRUE(usual.fit.identifiability.widened_steps.empty());
  EXPECT_TRUE(usual.fit.parameter("phi_deg").identified);
}
