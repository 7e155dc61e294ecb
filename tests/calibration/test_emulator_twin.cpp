// Twin fits on the emulator path (optimiser method "emulator") with a chaotic stand-in: the
// analytic earthmoving model, each run one draw 5% around it that reports no error, like a
// reduced DEM cut on one specimen. Data: the model at known parameters with 2% noise. The fit
// learns the model from designs of runs; its intervals carry the emulator's uncertainty and the
// data noise; over 30 twins they cover the truth at about the nominal 95%.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "test_fit_support.hpp"
#include "test_simulator_wrappers.hpp"
#include "tilth/calibration/emulator/emulator_stage.hpp"
#include "tilth/calibration/fit/fit.hpp"
#include "tilth/calibration/fit/job.hpp"
#include "tilth/calibration/fit/objective.hpp"
#include "tilth/calibration/uncertainty/chi2.hpp"

using namespace tilth::calibration;
using namespace tilth::calibration::testing;

namespace {

const std::map<std::string, double> kTruth = {{"phi_deg", 28.0}, {"cohesion_Pa", 4000.0}, {"gamma_kg_m3", 1700.0},
                                               {"delta_deg", 20.0}};
constexpr double kScatter = 0.05;

SimulationResult chaotic_draft(const SimulationRequest& r, int threads) {
  return chaotic_run("analytic.draft", r, threads, kScatter, false);
}

nlohmann::json emulator_options(const nlohmann::json& extra = nlohmann::json::object()) {
  nlohmann::json o = {{"method", "emulator"}};
  for (const auto& [k, v] : extra.items()) o[k] = v;
  return o;
}

Job chaotic_twin(const std::string& name, const nlohmann::json& optimiser, std::uint64_t data_seed) {
  register_builtin_simulators();
  register_simulator("test.chaotic_draft", chaotic_draft);
  return load_job(write_twin_job(temp_dir("emulator_twin_" + name), kTruth, optimiser, data_seed, "test.chaotic_draft").string());
}

bool covers(const FittedParameter& p, double truth) { return p.interval_lo <= truth && truth <= p.interval_hi; }

}  // namespace

TEST(EmulatorTwin, RecoversTheTruthAndReportsItsDesign) {
  auto ex = executor();
  const auto r = run_fit(chaotic_twin("one", emulator_options(), 11), *ex);
  std::cout << r.message << "\n";
  for (const char* name : {"phi_deg", "cohesion_Pa", "gamma_kg_m3"}) {
    const auto& p = r.parameter(name);
    std::cout << name << " " << p.value << " [" << p.interval_lo << ", " << p.interval_hi << "] data-only +-"
              << p.data_only_half_width << "\n";
    EXPECT_TRUE(p.identified) << name;
    EXPECT_TRUE(covers(p, kTruth.at(name))) << name;
    EXPECT_LT(std::abs(p.value - kTruth.at(name)) / kTruth.at(name), 0.15) << name;
    // The data-only bound is a bound: no interval is narrower (log-scaled intervals are
    // asymmetric; their mean half-width is compared).
    const double half = 0.5 * (p.interval_hi - p.interval_lo);
    EXPECT_GT(p.data_only_half_width, 0.0) << name;
    EXPECT_GE(half, 0.95 * p.data_only_half_width) << name;
  }
  ASSERT_TRUE(r.emulator.contains("fit"));
  const auto& e = r.emulator.at("fit");
  EXPECT_EQ(e.at("method"), "emulator");
  EXPECT_GE(e.at("parameter_sets").get<int>(), 30);  // the default first design for 3 parameters
  EXPECT_EQ(e.at("emulators").size(), 12u);           // one per data point
  EXPECT_GE(e.at("waves").size(), 2u);
  // The emulator learns the 5% scatter the runs never report as its nugget.
  for (const auto& em : e.at("emulators")) {
    EXPECT_TRUE(em.at("loo").at("passed").get<bool>()) << em.dump();
  }
  // The confirmation ran the model at the fitted point and agrees with the emulator.
  EXPECT_TRUE(e.at("confirmation").at("agrees").get<bool>()) << e.at("confirmation").dump();
  EXPECT_TRUE(r.findings.empty());
  // fit.json's points are the confirmation's runs, so the fit's χ² is a real model's.
  EXPECT_EQ(r.n_points, 12);
  EXPECT_GT(r.p_value, 0.001) << r.chi2;
  // Round trip through fit.json.
  const auto back = fit_result_from_json(fit_result_to_json(r));
  EXPECT_EQ(back.emulator, r.emulator);
  EXPECT_EQ(back.parameter("phi_deg").data_only_half_width, r.parameter("phi_deg").data_only_half_width);
}

TEST(EmulatorTwin, IntervalsCoverTheTruthAtTheNominalRate) {
  auto ex = executor();
  int covered = 0, total = 0;
  std::map<std::string, int> per;
  const int twins = 30;
  for (int rep = 0; rep < twins; ++rep) {
    const auto r = run_fit(chaotic_twin("cov", emulator_options(), 2000 + static_cast<std::uint64_t>(rep)), *ex);
    for (const char* name : {"phi_deg", "cohesion_Pa", "gamma_kg_m3"}) {
      const bool in = covers(r.parameter(name), kTruth.at(name));
      covered += in;
      per[name] += in;
      ++total;
    }
  }
  const double rate = static_cast<double>(covered) / total;
  std::cout << "coverage " << rate << " (phi " << per["phi_deg"] << "/" << twins << ", c " << per["cohesion_Pa"] << "/"
            << twins << ", gamma " << per["gamma_kg_m3"] << "/" << twins << ")\n";
  EXPECT_GE(rate, 0.88);
  EXPECT_LE(rate, 0.99);
}

TEST(EmulatorTwin, SameSeedSameFit) {
  auto ex1 = executor();
  auto ex2 = executor();
  const auto a = run_fit(chaotic_twin("same_a", emulator_options(), 11), *ex1);
  const auto b = run_fit(chaotic_twin("same_b", emulator_options(), 11), *ex2);
  for (const char* name : {"phi_deg", "cohesion_Pa", "gamma_kg_m3"}) {
    EXPECT_EQ(a.parameter(name).value, b.parameter(name).value) << name;
    EXPECT_EQ(a.parameter(name).interval_lo, b.parameter(name).interval_lo) << name;
  }
  EXPECT_EQ(a.emulator, b.emulator);
}

TEST(EmulatorTwin, TheBudgetIsHeldAndATooSmallOneIsNamed) {
  auto ex = executor();
  // 12 points, one request each: 480 runs buy 40 parameter sets, two of them the confirmation.
  const auto r = run_fit(chaotic_twin("budget", emulator_options({{"budget_runs", 480}}), 11), *ex);
  EXPECT_LE(r.simulations, 480u);
  EXPECT_LE(r.emulator.at("fit").at("parameter_sets").get<int>(), 38);
  try {
    run_fit(chaotic_twin("too_small", emulator_options({{"budget_runs", 200}}), 11), *ex);
    FAIL() << "a budget below the design was accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("optimiser.budget_runs"), std::string::npos) << what;
    EXPECT_NE(what.find("job.json"), std::string::npos) << what;
  }
  try {
    run_fit(chaotic_twin("tiny_design", emulator_options({{"design_points", 4}}), 11), *ex);
    FAIL() << "a design smaller than the free parameters need was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("optimiser.design_points"), std::string::npos) << e.what();
  }
}

TEST(EmulatorTwin, UnknownOptionsAreFaultsOfTheJob) {
  register_builtin_simulators();
  std::vector<Fault> faults;
  parse_optimiser({{"method", "emulator"}, {"specimens", "some"}, {"xtol", 1e-3}}, "job.json", "optimiser", faults);
  ASSERT_EQ(faults.size(), 2u);
  std::string all;
  for (const auto& f : faults) all += f.field + ": " + f.message + "\n";
  EXPECT_NE(all.find("optimiser.specimens"), std::string::npos) << all;
  EXPECT_NE(all.find("optimiser.xtol"), std::string::npos) << all;
}

TEST(EmulatorTwin, PerParameterDesignsScaleWithTheFreeParametersAndExcludeFixedCounts) {
  std::vector<Fault> faults;
  const OptimiserOptions o = parse_optimiser(
      {{"method", "emulator"}, {"design_points_per_parameter", 5}, {"wave_points_per_parameter", 2}}, "job.json", "optimiser", faults);
  ASSERT_TRUE(faults.empty());
  EXPECT_EQ(emulator_design_points(o, 3), 15u);
  EXPECT_EQ(emulator_wave_points(o, 3), 6u);
  EXPECT_EQ(emulator_design_points(o, 1), 5u);  // k·p
  EXPECT_EQ(emulator_wave_points(o, 1), 3u);    // at least 3
  const OptimiserOptions tight = parse_optimiser({{"method", "emulator"}, {"design_points_per_parameter", 2}}, "job.json", "optimiser", faults);
  EXPECT_EQ(emulator_design_points(tight, 2), 5u) << "never below p + 3";
  EXPECT_EQ(optimiser_to_json(o).at("design_points_per_parameter"), 5);
  parse_optimiser({{"method", "emulator"}, {"design_points", 12}, {"design_points_per_parameter", 5}}, "job.json", "optimiser", faults);
  ASSERT_EQ(faults.size(), 1u);
  EXPECT_EQ(faults[0].field, "optimiser.design_points_per_parameter");
}
