// A registered step too short for a chaotic model. The model scatters by kScatter per run and says
// so (its standard error, like a mean over replicate DEM specimens). Planted: the docs/effects.md
// tutorial's rate-dependent cohesion c·(1 + β ln(1 + v/1 m/s)), registered here with a step 1/24
// of the planted β, as an author who wants the difference to stay local might pick. At that step the forward difference is mostly the
// difference of two draws, so its signal/noise energy is below signature.hpp's kMinSignalToNoise:
// the diagnosis measures it again at 5 × the step, where the signature stands out, and then ranks
// the planted effect first and significant. With the rule off (DiagnosisOptions::
// enlarge_weak_steps) the same data leave it behind its own noise. A deterministic model reports
// no noise and is never re-stepped.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "test_diag_support.hpp"
#include "test_simulator_wrappers.hpp"
#include "tilth/calibration/diagnosis/diagnosis.hpp"
#include "tilth/calibration/diagnosis/signature.hpp"
#include "tilth/calibration/simulation.hpp"

using namespace tilth::calibration;

namespace {

constexpr double kPlantedBeta = 1.0, kRegisteredStep = 0.04;

void register_rate_cohesion_effect() {
  diagtest::OneParameter o{"test_rate_cohesion", "test_rate_beta",
                           "tests/calibration/test_diag_weak_step.cpp: cohesion grows with loading rate, x (1 + beta "
                           "ln(1 + v / 1 m/s))",
                           0.0, 3.0, 0.0, kRegisteredStep};
  o.citation = "Dieterich (1979), as in the README tutorial";
  o.surrogate = [](SurrogateContext& ctx) {
    ctx.base["cohesion_Pa"] *= 1.0 + effect_parameter(ctx.request, "test_rate_beta") * std::log1p(ctx.speed_m_s);
  };
  diagtest::register_one_parameter_effect(o);
}

constexpr double kScatter = 0.01;

SimulationResult reported_chaos(const SimulationRequest& r, int threads) {
  return tilth::calibration::testing::chaotic_run("analytic.draft_effects", r, threads, kScatter, true);
}

struct Outcome {
  Diagnosis enlarged, registered;
};

Outcome diagnose_planted(std::uint64_t seed, const std::string& simulator, Executor& exec) {
  const auto dir = diagtest::temp_dir("weak_step");
  auto truth = diagtest::soil();
  truth["test_rate_beta"] = kPlantedBeta;
  const auto data = diagtest::write_draft_data(dir, truth, seed);
  const auto job_path = diagtest::write_job(dir, data, {"gamma_kg_m3"}, simulator);
  // The DEM jobs' optimiser: Levenberg-Marquardt with a difference step that rises above the
  // scatter (a derivative-free search on a chaotic objective stops wherever the noise leaves it).
  nlohmann::json job;
  std::ifstream(job_path) >> job;
  job["optimiser"] = {{"method", "lm"}, {"max_evaluations", 20}, {"diff_step", 0.05}};
  std::ofstream(job_path) << job.dump(2);
  const auto f = diagtest::fit_job(job_path, exec);
  DiagnosisOptions off;
  off.enlarge_weak_steps = false;
  Outcome o{diagnose(f.job, f.fit, exec), diagnose(f.job, f.fit, exec, off)};
  return o;
}

}  // namespace

TEST(DiagnosisWeakStep, ADifferenceWithinItsNoiseIsMeasuredAgainAtALongerStep) {
  diagtest::register_all();
  register_rate_cohesion_effect();
  register_simulator("test.reported_chaos", reported_chaos);
  auto exec = diagtest::executor();
  const int seeds = 4;
  int first_enlarged = 0, first_registered = 0;
  for (int s = 0; s < seeds; ++s) {
    const Outcome o = diagnose_planted(5200 + s, "test.reported_chaos", *exec);
    const Candidate& rate = candidate(o.enlarged, "test_rate_cohesion");
    ASSERT_EQ(rate.parameters.size(), 1u);
    const CandidateParameter& p = rate.parameters[0];
    // The registered step was measured first, found within its noise, and measured again.
    EXPECT_DOUBLE_EQ(p.registered_step, kRegisteredStep);
    EXPECT_TRUE(p.step_enlarged()) << "seed " << s;
    EXPECT_DOUBLE_EQ(p.step, kStepGrowth * kRegisteredStep);
    EXPECT_LT(p.first_signal_to_noise, kMinSignalToNoise);
    EXPECT_EQ(rate.evaluations, 2u);  // issue 6's budget: at most 2 runs per parameter
    // With the rule off nothing is re-stepped.
    for (const auto& c : o.registered.candidates)
      for (const auto& q : c.parameters) EXPECT_FALSE(q.step_enlarged()) << c.effect;
    const auto first = [](const Diagnosis& d) {
      return !d.candidates.empty() && d.candidates.front().effect == "test_rate_cohesion" && d.candidates.front().significant;
    };
    first_enlarged += first(o.enlarged);
    first_registered += first(o.registered);
  }
  // Measured: first and significant on 3 of the 4 seeds with the rule (on the fourth, capillary, a
  // constant cohesion, edges it out), on none without.
  EXPECT_GE(first_enlarged, seeds - 1);
  EXPECT_LE(first_registered, 1);
}

TEST(DiagnosisWeakStep, ADeterministicModelIsNeverReStepped) {
  diagtest::register_all();
  register_rate_cohesion_effect();
  auto exec = diagtest::executor();
  const Outcome o = diagnose_planted(5300, "analytic.draft_effects", *exec);
  for (const auto& c : o.enlarged.candidates)
    for (const auto& p : c.parameters) {
      EXPECT_FALSE(p.step_enlarged()) << c.effect;
      EXPECT_DOUBLE_EQ(p.step, p.registered_step) << c.effect;
    }
  EXPECT_EQ(o.enlarged.simulations, o.registered.simulations);
  EXPECT_EQ(o.enlarged.candidates.front().effect, "test_rate_cohesion");
}
