// A chaotic model that does not know its own scatter: each run is one draw (4% relative sd, like a
// reduced DEM shear box on one specimen) but reports no standard error, as a single specimen's
// time series cannot. With one effect planted, the baseline misses widely; every other effect's
// sensitivity is its signal plus the difference of two such draws over a small step, noise that
// correlates with that miss by chance (score_test.hpp, SensitivityNoise). Once the fit probes the scatter between specimens (JobDataSet::scatter_probes), the
// diagnosis charges every sensitivity run with it (diagnosis.cpp, run_error): the planted effect
// still ranks first, and every other candidate is tested against that noise (its share of the
// score variance, ScoreTest::sensitivity_noise, is no longer zero).
#include <gtest/gtest.h>

#include <fstream>
#include <iostream>

#include "test_diag_support.hpp"
#include "test_simulator_wrappers.hpp"
#include "tilth/calibration/diagnosis/add_effect.hpp"
#include "tilth/calibration/diagnosis/diagnosis.hpp"
#include "tilth/calibration/simulation.hpp"

using namespace tilth::calibration;

namespace {

constexpr double kScatter = 0.04;

SimulationResult unreported_chaos(const SimulationRequest& r, int threads) {
  return tilth::calibration::testing::chaotic_run("analytic.draft_effects", r, threads, kScatter, false);
}

// The diagnosis of one planted data set; probes = 0 leaves the scatter unmeasured.
Diagnosis diagnose_planted(std::uint64_t seed, int probes, Executor& exec) {
  const auto dir = diagtest::temp_dir("probed_chaos");
  auto truth = diagtest::soil();
  truth["damping_c0"] = 60.0;  // a large miss: the undamped baseline under-predicts at low speed
  const auto data = diagtest::write_draft_data(dir, truth, seed);
  const auto job_path = diagtest::write_job(dir, data, {"gamma_kg_m3"}, "test.unreported_chaos");
  nlohmann::json job;
  std::ifstream(job_path) >> job;
  job["datasets"] = nlohmann::json::array({{{"file", data}, {"scatter_probes", probes}}});
  std::ofstream(job_path) << job.dump(2);
  const auto f = diagtest::fit_job(job_path, exec);
  Diagnosis d = diagnose(f.job, f.fit, exec);
  return d;
}

}  // namespace

TEST(DiagnosisProbedChaos, MeasuredScatterIsChargedToEverySensitivityRun) {
  diagtest::register_all();
  register_simulator("test.unreported_chaos", unreported_chaos);
  auto exec = diagtest::executor();
  const int seeds = 4;
  int planted_first_probed = 0, planted_first_unprobed = 0;
  for (int s = 0; s < seeds; ++s) {
    const Diagnosis probed = diagnose_planted(4100 + s, 4, *exec);
    const Diagnosis unprobed = diagnose_planted(4100 + s, 0, *exec);
    ASSERT_EQ(probed.candidates.size(), unprobed.candidates.size());
    for (const Diagnosis* d : {&probed, &unprobed})
      for (const auto& c : d->candidates) {
        if (c.status != "ranked") continue;
        const bool probes = d == &probed;
        if (c.rank == 1 && c.effect == "damping_line" && c.significant) (probes ? planted_first_probed : planted_first_unprobed)++;
        if (!probes) {
          // No error reported, no scatter measured: the classical test, V = 0.
          EXPECT_EQ(c.test.sensitivity_noise, 0.0) << c.effect;
          continue;
        }
        // Each forward difference of two draws of sd s over a step h has variance 2 s²/h²; the
        // tested scale is sqrt(σ² + s²) with s = 2σ, so the noise share is far from zero.
        EXPECT_GT(c.test.sensitivity_noise, 0.01) << c.effect;
        EXPECT_LT(c.test.reliability, 1.0) << c.effect;
      }
  }
  EXPECT_GE(planted_first_probed, seeds - 1);
  EXPECT_GE(planted_first_unprobed, seeds - 1);
}

TEST(DiagnosisProbedChaos, AddingAnEffectReportsTheTestedRowsWhereTheDropIsCounted) {
  // With the scatter probed, the diagnosis tests the rows at sqrt(σ² + s²), not at the stated σ
  // the fit weighs its points with: the same residuals make a smaller weighted SS there. The drop
  // is counted on the tested rows, so the result must carry their SS and RMS beside the fit's and
  // say so, or "SS 229 -> 65, drop 53" reads as arithmetic gone wrong.
  diagtest::register_all();
  register_simulator("test.unreported_chaos", unreported_chaos);
  auto exec = diagtest::executor();
  const auto dir = diagtest::temp_dir("probed_chaos_add");
  auto truth = diagtest::soil();
  truth["damping_c0"] = 60.0;
  const auto data = diagtest::write_draft_data(dir, truth, 4200);
  const auto job_path = diagtest::write_job(dir, data, {"gamma_kg_m3"}, "test.unreported_chaos");
  nlohmann::json job;
  std::ifstream(job_path) >> job;
  job["datasets"] = nlohmann::json::array({{{"file", data}, {"scatter_probes", 4}}});
  std::ofstream(job_path) << job.dump(2);
  const auto f = diagtest::fit_job(job_path, *exec);
  const AddEffectResult a = add_effect(f.job, f.fit, "damping_line", *exec);
  std::cout << "fit's points: SS " << a.before.weighted_ss << " -> " << a.after.weighted_ss << "; tested rows: SS "
            << a.rows_ss_before << " -> " << a.rows_ss_after << " (" << a.rows_n << " rows)\n";
  ASSERT_TRUE(a.rows_weigh_differently());
  EXPECT_LT(a.rows_ss_before, a.before.weighted_ss) << "the probed scatter (4%) is above the stated sigma";
  EXPECT_DOUBLE_EQ(a.actual_drop, a.rows_ss_before - a.rows_ss_after);
  EXPECT_NEAR(a.rows_rms_before(), std::sqrt(a.rows_ss_before / a.rows_n), 1e-12);
  EXPECT_EQ(a.rows_n_after, a.rows_n) << "no refit point failed";
  EXPECT_NEAR(a.rows_rms_after(), std::sqrt(a.rows_ss_after / a.rows_n_after), 1e-12);
  bool said = false;
  for (const auto& s : a.findings) said |= s.find("tested rows the diagnosis weighs") != std::string::npos;
  EXPECT_TRUE(said) << "the findings give the tested rows' SS beside the fit's";
  const auto j = before_after_json(a, f.fit);
  EXPECT_EQ(j["drop"]["rows_n"].get<int>(), a.rows_n);
  EXPECT_NEAR(j["drop"]["rows_rms_after"].get<double>(), a.rows_rms_after(), 1e-9);
}
