// Job files and parameter spaces: unit-box mapping, ties, and every bad-input case of issue 5
// reported with file and field before any simulation runs.
#include <gtest/gtest.h>

#include <cmath>

#include "spec_support.hpp"
#include "test_fit_support.hpp"
#include "tilth/calibration/fit/job.hpp"
#include "tilth/calibration/models/evaluate.hpp"

using namespace tilth::calibration;
using namespace tilth::calibration::testing;

namespace {
struct Files {
  fs::path dir, job;
};

nlohmann::json good_job() {
  return {{"simulator", "counted.draft"},
          {"datasets", {"bin.json"}},
          {"parameters",
           {{"phi_deg", {{"unit", "deg"}, {"bounds", {20, 45}}, {"start", 30}}},
            {"cohesion_Pa", {{"bounds", {100, 1e5}}, {"scale", "log"}, {"start", 3000}}},
            {"gamma_kg_m3", {{"value", 1600}, {"fixed", true}}}}},
          {"optimiser", {{"method", "bobyqa"}, {"initial_step", 0.15}}},
          {"seed", 3}};
}

Files write(const std::string& name, const nlohmann::json& job) {
  register_builtin_simulators();
  register_counting("counted.draft", "analytic.draft");
  Files f;
  f.dir = temp_dir("job_" + name);
  write_json(f.dir / "bin.json", draft_dataset({{"phi_deg", 30}, {"gamma_kg_m3", 1600}, {"cohesion_Pa", 3000}}, 1, 0.02));
  f.job = f.dir / "job.json";
  write_json(f.job, job);
  return f;
}

// Loads the job; returns the error ("" if none). No simulation may run while loading.
std::string job_error(const std::string& name, const nlohmann::json& job) {
  const auto f = write(name, job);
  const int before = counted_calls();
  std::string err;
  try {
    load_job(f.job.string());
  } catch (const InputError& e) {
    err = e.what();
    EXPECT_NE(err.find(f.job.string()), std::string::npos) << "must name the job file: " << err;
  }
  EXPECT_EQ(counted_calls(), before) << "a simulation ran while validating";
  return err;
}
}  // namespace

TEST(ParameterSpec, UnitBoxRoundTripLinearAndLog) {
  const ParameterSpec lin = make_spec("phi_deg", 20, 40, Scale::linear, 30);
  EXPECT_DOUBLE_EQ(lin.to_unit(30), 0.5);
  EXPECT_DOUBLE_EQ(lin.from_unit(0.25), 25);
  const ParameterSpec lg = make_spec("E_c", 1e5, 1e7, Scale::log, 1e6);
  EXPECT_NEAR(lg.to_unit(1e6), 0.5, 1e-15);
  EXPECT_NEAR(lg.from_unit(0.5), 1e6, 1e-6);
  EXPECT_NEAR(lg.dtheta_du(1e6), 1e6 * std::log(100.0), 1e-3);
}

TEST(ParameterSpec, TieParsing) {
  auto t = parse_tie("2*pb_tau");
  ASSERT_TRUE(t);
  EXPECT_DOUBLE_EQ(t->factor, 2);
  EXPECT_EQ(t->target, "pb_tau");
  t = parse_tie(" 0.5 * mu ");
  ASSERT_TRUE(t);
  EXPECT_DOUBLE_EQ(t->factor, 0.5);
  t = parse_tie("pb_tau");
  ASSERT_TRUE(t);
  EXPECT_DOUBLE_EQ(t->factor, 1);
  EXPECT_FALSE(parse_tie("pb_tau + 1"));
}

TEST(ParameterSpace, ExpandAppliesFixedAndTies) {
  std::vector<Fault> faults;
  const auto space = parse_parameters(
      {{"pb_tau", {{"bounds", {1e3, 1e5}}, {"scale", "log"}, {"start", 1e4}}}, {"pb_sigma", {{"tie", "2*pb_tau"}}}, {"mu", 0.6}},
      "j.json", faults);
  ASSERT_TRUE(faults.empty());
  EXPECT_EQ(space.free_names(), std::vector<std::string>{"pb_tau"});
  const auto m = space.expand({0.5}, {{"rolling_mu_r", 0.1}});
  EXPECT_NEAR(m.at("pb_tau"), 1e4, 1e-8);
  EXPECT_NEAR(m.at("pb_sigma"), 2e4, 1e-8);
  EXPECT_DOUBLE_EQ(m.at("mu"), 0.6);
  EXPECT_DOUBLE_EQ(m.at("rolling_mu_r"), 0.1);  // effect parameters pass through
}

TEST(Job, GoodJobLoadsWithResolvedPaths) {
  const auto f = write("good", good_job());
  const Job job = load_job(f.job.string());
  ASSERT_EQ(job.datasets.size(), 1u);
  EXPECT_EQ(job.datasets[0].file, (f.dir / "bin.json").string());
  EXPECT_EQ(job.datasets[0].id, "bin");
  EXPECT_EQ(job.n_points(), 12u);
  EXPECT_EQ(job.parameters.free_names(), (std::vector<std::string>{"cohesion_Pa", "phi_deg"}));
  EXPECT_EQ(job.seed, 3u);
  // The resolved job round-trips.
  write_json(f.dir / "resolved.json", job.to_json());
  const Job again = load_job((f.dir / "resolved.json").string());
  EXPECT_EQ(again.datasets[0].file, job.datasets[0].file);
  EXPECT_EQ(again.parameters.free_names(), job.parameters.free_names());
}

TEST(Job, UnknownParameterNamed) {
  auto j = good_job();
  j["parameters"]["friction"] = {{"bounds", {0, 1}}};
  const auto e = job_error("unknown_param", j);
  EXPECT_NE(e.find("parameters.friction"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown parameter"), std::string::npos) << e;
}

TEST(Job, UnknownOptimiserOptionNamed) {
  auto j = good_job();
  j["optimiser"]["step_size"] = 0.1;
  const auto e = job_error("unknown_opt", j);
  EXPECT_NE(e.find("optimiser.step_size"), std::string::npos) << e;
  // An option valid for another method only is also rejected.
  j = good_job();
  j["optimiser"]["points"] = 20;
  EXPECT_NE(job_error("opt_other", j).find("optimiser.points"), std::string::npos);
  j = good_job();
  j["optimiser"]["method"] = "newton";
  EXPECT_NE(job_error("method", j).find("optimiser.method"), std::string::npos);
}

TEST(Job, BoundsLowerNotBelowUpperNamed) {
  auto j = good_job();
  j["parameters"]["phi_deg"]["bounds"] = {40, 40};
  const auto e = job_error("bounds", j);
  EXPECT_NE(e.find("parameters.phi_deg.bounds"), std::string::npos) << e;
  j["parameters"]["phi_deg"]["bounds"] = {45, 20};
  EXPECT_NE(job_error("bounds2", j).find("parameters.phi_deg.bounds"), std::string::npos);
}

TEST(Job, StartOutsideBoundsNamed) {
  auto j = good_job();
  j["parameters"]["phi_deg"]["start"] = 50;
  const auto e = job_error("start", j);
  EXPECT_NE(e.find("parameters.phi_deg.start"), std::string::npos) << e;
  EXPECT_NE(e.find("outside"), std::string::npos) << e;
}

TEST(Job, LogScaleNeedsPositiveBoundsAndUnitChecked) {
  auto j = good_job();
  j["parameters"]["cohesion_Pa"]["bounds"] = {0, 1e5};
  EXPECT_NE(job_error("logzero", j).find("parameters.cohesion_Pa.bounds"), std::string::npos);
  j = good_job();
  j["parameters"]["phi_deg"]["unit"] = "rad";
  EXPECT_NE(job_error("unit", j).find("parameters.phi_deg.unit"), std::string::npos);
}

TEST(Job, BadDataSetFaultsNameTheDataFile) {
  auto f = write("baddata", good_job());
  auto d = draft_dataset({{"phi_deg", 30}, {"gamma_kg_m3", 1600}}, 1, 0.02);
  d["points"][4].erase("sigma");
  write_json(f.dir / "bin.json", d);
  const int before = counted_calls();
  try {
    load_job(f.job.string());
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find((f.dir / "bin.json").string()), std::string::npos) << msg;
    EXPECT_NE(msg.find("points[4].sigma"), std::string::npos) << msg;
  }
  EXPECT_EQ(counted_calls(), before);
}

TEST(Job, TiesStagesAndLawsChecked) {
  auto j = good_job();
  j["parameters"]["pb_sigma"] = {{"tie", "2*pb_tau"}};  // pb_tau is not in the job
  EXPECT_NE(job_error("tie", j).find("parameters.pb_sigma.tie"), std::string::npos);
  j = good_job();
  j["stages"] = {{{"name", "s1"}, {"free", {"phi_deg", "mu"}}}};
  EXPECT_NE(job_error("stage", j).find("stages[0].free[1]"), std::string::npos);
  j = good_job();
  j["stages"] = {{{"name", "s1"}, {"free", {"phi_deg"}}, {"datasets", {"nosuch"}}}};
  EXPECT_NE(job_error("stage_ds", j).find("stages[0].datasets"), std::string::npos);
  j = good_job();
  j["laws"] = {{{"type", "clamped_line"}, {"output", "damping_c"}, {"intercept", "damping_c0"}, {"slope", "damping_c1"},
                {"covariate", "speed_m_s"}}};
  EXPECT_NE(job_error("law", j).find("laws[0].intercept"), std::string::npos);
  j = good_job();
  j["loss"] = "l1";
  EXPECT_NE(job_error("loss", j).find("loss"), std::string::npos);
}

TEST(Job, UncertaintyScalingsAreExclusiveAndTyped) {
  auto j = good_job();
  j["uncertainty"] = {{"birge_ratio", "yes"}};
  EXPECT_NE(job_error("birge_type", j).find("uncertainty.birge_ratio"), std::string::npos);
  // scale_by_chi2 already scales by χ²/dof (also below 1): the two together are ambiguous.
  j["uncertainty"] = {{"birge_ratio", true}, {"scale_by_chi2", true}};
  EXPECT_NE(job_error("birge_both", j).find("uncertainty.birge_ratio"), std::string::npos);
  j["uncertainty"] = {{"birge_ratio", true}};
  EXPECT_EQ(job_error("birge_ok", j), "");
}

TEST(Job, CollectsEveryFault) {
  auto j = good_job();
  j["parameters"]["phi_deg"]["start"] = 50;
  j["parameters"]["friction"] = 1.0;
  j["optimiser"]["bogus"] = 1;
  j["colour"] = "red";
  const auto f = write("many", j);
  const auto faults = validate_job(read_json_file(f.job.string()), f.job.string());
  std::string fields;
  for (const auto& x : faults) fields += x.field + " ";
  for (const char* want : {"parameters.phi_deg.start", "parameters.friction", "optimiser.bogus", "colour"})
    EXPECT_NE(fields.find(want), std::string::npos) << want << " in " << fields;
}

TEST(Evaluate, GroupsSeriesPointsIntoOneRequestAndPassesEffectParameters) {
  register_builtin_simulators();
  const auto dir = temp_dir("eval_series");
  nlohmann::json d = {{"kind", "shear_box"},
                      {"provenance", {{"type", "measured"}, {"source", "lab"}}},
                      {"units", {{"shear_stress_Pa", "Pa"}, {"peak_shear_Pa", "Pa"}, {"normal_stress_Pa", "Pa"}, {"displacement_m", "m"}}},
                      {"points",
                       {{{"observable", "shear_stress_Pa"}, {"covariates", {{"normal_stress_Pa", 1e4}}},
                         {"series", {{"axis", "displacement_m"}, {"x", {0.001, 0.00245, 0.004}}, {"values", {1, 2, 3}}, {"sigma", 10.0}}}},
                        {{"observable", "peak_shear_Pa"}, {"value", 1.0}, {"sigma", 1.0}, {"covariates", {{"normal_stress_Pa", 1e4}}}}}}};
  write_json(dir / "s.json", d);
  write_json(dir / "job.json", {{"simulator", "analytic.shear"}, {"datasets", {"s.json"}},
                                {"parameters", {{"phi_deg", {{"bounds", {10, 40}}, {"start", 30}}}, {"cohesion_Pa", 2000.0}}}});
  const Job job = load_job((dir / "job.json").string());
  const auto plan = plan_requests(job, {{"phi_deg", 30}, {"cohesion_Pa", 2000}, {"rolling_mu_r", 0.2}});
  ASSERT_EQ(plan.requests.size(), 1u);  // 3 series samples + the peak share one run
  EXPECT_DOUBLE_EQ(plan.requests[0].parameters.at("rolling_mu_r"), 0.2);
  EXPECT_DOUBLE_EQ(plan.requests[0].scenario.at("normal_stress_Pa").get<double>(), 1e4);
  auto ex = executor(1);
  const auto p = evaluate(job, {{"phi_deg", 30}, {"cohesion_Pa", 2000}}, *ex);
  const double peak = 2000 + 1e4 * std::tan(30 * M_PI / 180);
  ASSERT_EQ(p.points.size(), 4u);
  // Linear interpolation of τ = peak·tanh(x/x0) on the simulator's 0.1 mm grid.
  EXPECT_NEAR(p.points[0].value, peak * std::tanh(0.5), 1e-9 * peak);
  EXPECT_NEAR(p.points[1].value, 0.5 * peak * (std::tanh(1.2) + std::tanh(1.25)), 1e-9 * peak);
  EXPECT_NEAR(p.points[3].value, peak, 1e-9 * peak);
  // Whitening includes the prediction's standard error.
  DataPoint pt;
  pt.value = 10;
  pt.sigma = 3;
  Prediction pr{6, 4, true, "", {}};
  EXPECT_DOUBLE_EQ(whitened_residual(pt, pr), 4.0 / 5.0);
  pr.ok = false;
  EXPECT_DOUBLE_EQ(whitened_residual(pt, pr), kFailedResidual);
}
