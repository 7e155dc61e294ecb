// Twin tests on the analytic earthmoving model: data generated at known parameters with 2% noise;
// fits from starts 50% off recover the truth within the reported 95% intervals, with every
// optimiser; over 50 noisy replicates the intervals cover the truth 88–99% of the time.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>

#include "test_fit_support.hpp"
#include "test_simulator_wrappers.hpp"
#include "tilth/calibration/fit/fit.hpp"
#include "tilth/calibration/fit/job.hpp"
#include "tilth/calibration/fit/objective.hpp"
#include "tilth/calibration/simulation.hpp"

using namespace tilth::calibration;
using namespace tilth::calibration::testing;

namespace {
const std::map<std::string, double> kTruth = {{"phi_deg", 28.0}, {"cohesion_Pa", 4000.0}, {"gamma_kg_m3", 1700.0},
                                               {"delta_deg", 20.0}};

Job twin_job(const std::string& name, const nlohmann::json& optimiser, std::uint64_t data_seed) {
  register_builtin_simulators();
  return load_job(write_twin_job(temp_dir("twin_" + name), kTruth, optimiser, data_seed).string());
}

void expect_recovered(const FitResult& r, const std::string& label) {
  for (const char* name : {"phi_deg", "cohesion_Pa", "gamma_kg_m3"}) {
    const auto& p = r.parameter(name);
    EXPECT_TRUE(p.identified) << label << " " << name;
    EXPECT_LE(p.interval_lo, kTruth.at(name)) << label << " " << name << " = " << p.value << " ± " << p.se;
    EXPECT_GE(p.interval_hi, kTruth.at(name)) << label << " " << name << " = " << p.value << " ± " << p.se;
    EXPECT_LT(std::abs(p.value - kTruth.at(name)) / kTruth.at(name), 0.25) << label << " " << name;
  }
  EXPECT_EQ(r.identifiability.rank, 3) << label;
  EXPECT_EQ(r.n_points, 12);
  EXPECT_EQ(r.dof, 9);
  EXPECT_GT(r.p_value, 0.001) << label << " chi2 " << r.chi2;
  EXPECT_GT(r.simulations, 0u);
  EXPECT_EQ(r.failed_simulations, 0u);
  EXPECT_FALSE(r.history.empty());
  // Covariance is symmetric with a unit-diagonal correlation.
  for (std::size_t a = 0; a < 3; ++a) {
    EXPECT_NEAR(r.correlation[a][a], 1.0, 1e-12);
    for (std::size_t b = 0; b < 3; ++b) EXPECT_NEAR(r.covariance[a][b], r.covariance[b][a], 1e-9 * std::abs(r.covariance[a][b]) + 1e-300);
  }
}
}  // namespace

TEST(TwinAnalytic, Bobyqa) {
  auto ex = executor();
  const auto r = run_fit(twin_job("bobyqa", {{"method", "bobyqa"}}, 11), *ex);
  expect_recovered(r, "bobyqa");
  EXPECT_EQ(r.optimiser, "bobyqa");
}

TEST(TwinAnalytic, Sbplx) {
  auto ex = executor();
  const auto r = run_fit(twin_job("sbplx", {{"method", "sbplx"}, {"xtol", 1e-6}}, 11), *ex);
  expect_recovered(r, "sbplx");
}

TEST(TwinAnalytic, LevenbergMarquardt) {
  auto ex = executor();
  const auto r = run_fit(twin_job("lm", {{"method", "lm"}, {"diff_step", 0.01}}, 11), *ex);
  expect_recovered(r, "lm");
}

TEST(TwinAnalytic, GlobalThenPolish) {
  auto ex = executor();
  const auto r = run_fit(twin_job("global", {{"method", "global"}, {"points", 24}, {"design", "sobol"}}, 11), *ex);
  expect_recovered(r, "global");
  // The whole design is one batch: the history starts with 25 evaluations (24 points + the start).
  ASSERT_GE(r.history.size(), 25u);
}

// The job's max_evaluations bounds LM too (Ceres itself counts iterations, each 2p + 1 or more
// evaluations): at most one iteration's worth beyond the budget (the check runs between iterations).
TEST(TwinAnalytic, LevenbergMarquardtRespectsTheEvaluationBudget) {
  auto ex = executor();
  const int budget = 15, p = 3;
  const auto r = run_fit(twin_job("lm_budget", {{"method", "lm"}, {"diff_step", 0.01}, {"max_evaluations", budget}}, 11), *ex);
  std::cout << "LM evaluations with a budget of " << budget << ": " << r.history.size() << "\n";
  EXPECT_GE(static_cast<int>(r.history.size()), 2 * p + 1);
  EXPECT_LE(static_cast<int>(r.history.size()), budget + 2 * (2 * p + 1));
}

// On a rough objective (a DEM cut is one chaotic draw: every parameter change is a new draw) Ceres
// keeps rejecting steps, and its iteration limit and callbacks alone do not bound the evaluations
// (a reduced soil-bin refit ran 49 for a budget of 16). So the cost function itself refuses to run
// past the budget, so at most one Jacobian (2p points) can start just under it.
namespace {
SimulationResult rough_draft(const SimulationRequest& r, int threads) {
  return chaotic_run("analytic.draft", r, threads, 0.05, false);
}
}  // namespace

TEST(TwinAnalytic, LevenbergMarquardtBudgetHoldsOnARoughObjective) {
  register_simulator("test.rough_draft", rough_draft);
  auto ex = executor();
  const int budget = 16, p = 3;
  Job job = twin_job("lm_rough", {{"method", "lm"}, {"diff_step", 0.02}, {"max_evaluations", budget}}, 11);
  for (auto& ds : job.datasets) ds.simulator = "test.rough_draft";
  const auto r = run_fit(job, *ex);
  int lm = 0;
  for (const auto& h : r.history) lm += h.stage != "final";
  std::cout << "LM evaluations on a rough objective with a budget of " << budget << ": " << lm << " (" << r.message << ")\n";
  EXPECT_GE(lm, 2 * p + 1);
  EXPECT_LE(lm, budget + 2 * p);
}

// A failed run on one side of a difference (a DEM cut with no steady state) must not become a
// slope: its residual is a marker, and the row falls back to the other side against the centre.
namespace {
SimulationResult fails_at_low_cohesion(const SimulationRequest& r, int threads) {
  if (r.parameters.at("cohesion_Pa") < 1900.0) return failed_run("no steady state (test)");
  return run_as("analytic.draft", r, threads);
}
}  // namespace

TEST(TwinAnalytic, JacobianStepsAroundAFailedRun) {
  register_simulator("test.fails_at_low_cohesion", fails_at_low_cohesion);
  auto ex = executor();
  Job plain = twin_job("jac_plain", {{"method", "lm"}}, 11);  // cohesion starts at 2000 Pa
  Job failing = plain;
  for (auto& ds : failing.datasets) ds.simulator = "test.fails_at_low_cohesion";
  const auto u = plain.parameters.to_unit(plain.parameters.start_values());
  StageObjective a(plain, plain.parameters, {}, *ex, "plain"), b(failing, failing.parameters, {}, *ex, "failing");
  const auto Ja = unit_jacobian(a, u, 0.02), Jb = unit_jacobian(b, u, 0.02);
  const auto names = plain.parameters.free_names();
  const std::size_t jc = static_cast<std::size_t>(std::find(names.begin(), names.end(), "cohesion_Pa") - names.begin());
  ASSERT_LT(jc, names.size());
  for (std::size_t i = 0; i < Ja.size(); ++i)
    for (std::size_t j = 0; j < names.size(); ++j) {
      ASSERT_TRUE(std::isfinite(Jb[i][j]));
      // The one-sided slope is within the curvature of the central one; nothing like 1000/h.
      EXPECT_NEAR(Jb[i][j], Ja[i][j], 0.15 * std::fabs(Ja[i][j]) + 1e-9) << names[j] << " row " << i;
    }
}

TEST(TwinAnalytic, SameSeedSameResult) {
  auto ex1 = executor(1), ex2 = executor(2);
  const auto a = run_fit(twin_job("det1", {{"method", "bobyqa"}}, 5), *ex1);
  const auto b = run_fit(twin_job("det2", {{"method", "bobyqa"}}, 5), *ex2);
  for (std::size_t k = 0; k < a.parameters.size(); ++k) EXPECT_EQ(a.parameters[k].value, b.parameters[k].value);
  EXPECT_EQ(a.chi2, b.chi2);
}

TEST(TwinAnalytic, IntervalsCoverTheTruthAtTheNominalRate) {
  auto ex = executor();
  int covered = 0, total = 0;
  std::map<std::string, int> per;
  for (std::uint64_t rep = 0; rep < 50; ++rep) {
    const auto r = run_fit(twin_job("cov", {{"method", "bobyqa"}, {"xtol", 1e-6}}, 1000 + rep), *ex);
    for (const char* name : {"phi_deg", "cohesion_Pa", "gamma_kg_m3"}) {
      const auto& p = r.parameter(name);
      const bool in = p.interval_lo <= kTruth.at(name) && kTruth.at(name) <= p.interval_hi;
      covered += in;
      per[name] += in;
      ++total;
    }
  }
  const double rate = static_cast<double>(covered) / total;
  std::cout << "coverage " << rate << " (phi " << per["phi_deg"] << "/50, c " << per["cohesion_Pa"] << "/50, gamma "
            << per["gamma_kg_m3"] << "/50)\n";
  EXPECT_GE(rate, 0.88);
  EXPECT_LE(rate, 0.99);
}

// A chaotic model fitted on one specimen reports only its run's own error; the scatter between
// specimens (here 5% per run, the data's noise 2%) is what the objective jumps by between
// neighbouring parameter sets. With scatter_probes the prediction at θ̂ is re-run on further seeds,
// each point's scatter is measured, and it joins the error in the intervals: the fit is the same,
// the intervals widen by about √(σ² + s²)/σ, and the probes cost their runs only.
TEST(TwinAnalytic, ScatterProbesWidenTheIntervalsOfAChaoticModel) {
  register_simulator("test.rough_draft", rough_draft);
  auto ex = executor();
  Job plain = twin_job("probes", {{"method", "lm"}, {"diff_step", 0.1}, {"max_evaluations", 40}}, 11);
  for (auto& ds : plain.datasets) ds.simulator = "test.rough_draft";
  Job probed = plain;
  for (auto& ds : probed.datasets) ds.scatter_probes = 4;
  const auto a = run_fit(plain, *ex);
  const std::size_t before = ex->simulations_run();
  const auto b = run_fit(probed, *ex);
  const std::size_t requests = 12;  // one request per point (its own covariates)
  // Same fit, point for point (the store of the executor is not shared: every run is rerun).
  for (const char* name : {"phi_deg", "cohesion_Pa", "gamma_kg_m3"}) EXPECT_EQ(a.parameter(name).value, b.parameter(name).value) << name;
  EXPECT_EQ(a.chi2, b.chi2);
  EXPECT_EQ(b.simulations, a.simulations + 4 * requests);
  EXPECT_EQ(ex->simulations_run() - before, b.simulations);
  // The measured scatter: 5% of the prediction, from five draws per point (median over points).
  std::vector<double> rel;
  for (const auto& p : b.points) rel.push_back(p.scatter_se / p.prediction);
  for (const auto& p : a.points) EXPECT_TRUE(std::isnan(p.scatter_se));
  std::nth_element(rel.begin(), rel.begin() + 6, rel.end());
  EXPECT_GT(rel[6], 0.03);
  EXPECT_LT(rel[6], 0.08);
  // √(0.02² + 0.05²)/0.02 ≈ 2.7, with the scatter itself estimated from five draws per point.
  for (const char* name : {"phi_deg", "cohesion_Pa", "gamma_kg_m3"}) {
    const double wa = a.parameter(name).interval_hi - a.parameter(name).interval_lo;
    const double wb = b.parameter(name).interval_hi - b.parameter(name).interval_lo;
    std::cout << name << ": 95% interval width " << wa << " -> " << wb << " with probes; fitted " << b.parameter(name).value << " [" << b.parameter(name).interval_lo << ", " << b.parameter(name).interval_hi << "], plain [" << a.parameter(name).interval_lo << ", " << a.parameter(name).interval_hi << "]\n";
    EXPECT_GT(wb, 1.8 * wa) << name;
  }
}
