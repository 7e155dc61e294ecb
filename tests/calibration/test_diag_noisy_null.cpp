// Null case on a chaotic model: a DEM run is one draw of its scatter, and a nearby parameter set is
// another draw. A one-sided sensitivity taken against the fit's own prediction carries that
// prediction's scatter into both the residual and the sensitivity, so every effect looks
// correlated with the misfit. The diagnosis takes its sensitivities on independent seeds; with data
// from the baseline model no effect may then reach significance more often than the level allows.
#include <gtest/gtest.h>

#include <functional>

#include "test_diag_support.hpp"
#include "test_simulator_wrappers.hpp"
#include "tilth/calibration/diagnosis/diagnosis.hpp"
#include "tilth/calibration/simulation.hpp"

using namespace tilth::calibration;

namespace {

constexpr double kScatter = 0.04;  // relative sd of one run, like a reduced soil-bin cut (docs/measurements.md)

// analytic.draft_effects plus a fresh N(0, kScatter) draw per (seed, parameters, covariates): the
// same request gives the same answer (a deterministic simulator), any change gives a new draw.
SimulationResult chaotic_draft(const SimulationRequest& r, int threads) {
  return tilth::calibration::testing::chaotic_run("analytic.draft_effects", r, threads, kScatter, true);
}

}  // namespace

TEST(DiagnosisNoisyNull, ChaoticModelDoesNotMakeEveryEffectSignificant) {
  diagtest::register_all();
  register_simulator("test.chaotic_draft", chaotic_draft);
  auto exec = diagtest::executor();
  const int seeds = 12;
  int family_rejections = 0, tests = 0, raw_rejections = 0;
  for (int s = 0; s < seeds; ++s) {
    const auto dir = diagtest::temp_dir("noisy_null");
    const auto data = diagtest::write_draft_data(dir, diagtest::soil(), 3000 + s);
    const auto f = diagtest::fit_job(diagtest::write_job(dir, data, {"gamma_kg_m3"}, "test.chaotic_draft"), *exec);
    const Diagnosis d = diagnose(f.job, f.fit, *exec);
    EXPECT_EQ(d.sensitivity_seed, f.job.seed + 1) << "the seeds after the fit's (one replicate)";
    bool any = false;
    for (const auto& c : d.candidates) {
      if (c.status != "ranked") continue;
      ++tests;
      raw_rejections += c.test.p_value < 0.01;
      any = any || c.significant;
    }
    family_rejections += any;
  }
  std::cout << "chaotic model: family-wise rejections " << family_rejections << "/" << seeds << ", raw p<0.01 "
            << raw_rejections << "/" << tests << "\n";
  EXPECT_GE(tests, 3 * seeds);
  // Binomial(12, 0.01) ≥ 2 has probability < 0.007.
  EXPECT_LE(family_rejections, 1);
  // Binomial(48, 0.01): ≥ 4 has probability < 0.002.
  EXPECT_LE(raw_rejections, 3);
}
