// Staged jobs (static then dynamic, earlier values fixed) and the paper's per-speed fit of the
// damping level followed by a weighted line.
#include <gtest/gtest.h>

#include <cmath>

#include "test_fit_support.hpp"
#include "tilth/calibration/fit/fit.hpp"

using namespace tilth::calibration;
using namespace tilth::calibration::testing;

namespace {
// Draft of a damped tool: H = (1000 + 30 c v + 50 v²)·(d/0.25), c the per-point damping from a law.
SimulationResult damped_tool(const SimulationRequest& r, int) {
  SimulationResult s;
  s.ok = true;
  const double v = r.scenario.at("speed_m_s").get<double>(), d = r.scenario.at("depth_m").get<double>();
  const double c = r.parameters.at("damping_c");
  s.observables["draft_N"] = {(1000 + 30 * c * v + 50 * v * v) * d / 0.25, 0.0};
  return s;
}
}  // namespace

TEST(Stages, StaticThenDynamicWithStaticValuesFixed) {
  register_builtin_simulators();
  const auto dir = temp_dir("stages");
  const double c = 3000, phi = 30, gamma = 1800;
  // Shear box: peaks and a τ(x) series per normal stress (analytic.shear, 2% noise).
  Noise noise(21);
  nlohmann::json pts = nlohmann::json::array();
  for (double sn : {1e4, 2e4, 4e4, 6e4}) {
    const double peak = c + sn * std::tan(phi * M_PI / 180);
    pts.push_back({{"observable", "peak_shear_Pa"}, {"value", peak * (1 + 0.02 * noise())}, {"sigma", 0.02 * peak},
                   {"covariates", {{"normal_stress_Pa", sn}}}});
    std::vector<double> xs, ys;
    for (double x : {0.001, 0.002, 0.004, 0.008}) {
      xs.push_back(x);
      ys.push_back(peak * std::tanh(x / 0.002) * (1 + 0.02 * noise()));
    }
    pts.push_back({{"observable", "shear_stress_Pa"}, {"covariates", {{"normal_stress_Pa", sn}}},
                   {"series", {{"axis", "displacement_m"}, {"x", xs}, {"values", ys}, {"sigma", 0.02 * peak}}}});
  }
  write_json(dir / "shear.json", {{"kind", "shear_box"}, {"provenance", provenance_synthetic(21, 0.02, {{"cohesion_Pa", c}, {"phi_deg", phi}})},
                                  {"units", {{"peak_shear_Pa", "Pa"}, {"shear_stress_Pa", "Pa"}, {"normal_stress_Pa", "Pa"}, {"displacement_m", "m"}}},
                                  {"points", pts}});
  write_json(dir / "bin.json", draft_dataset({{"phi_deg", phi}, {"cohesion_Pa", c}, {"gamma_kg_m3", gamma}, {"delta_deg", 20}}, 22, 0.02));
  write_json(dir / "job.json",
             {{"datasets", {{{"file", "shear.json"}, {"id", "shear"}, {"simulator", "analytic.shear"}},
                            {{"file", "bin.json"}, {"id", "bin"}, {"simulator", "analytic.draft"}}}},
              {"parameters",
               {{"cohesion_Pa", {{"bounds", {200, 2e4}}, {"scale", "log"}, {"start", 1500}}},
                {"phi_deg", {{"bounds", {15, 45}}, {"start", 20}}},
                {"gamma_kg_m3", {{"bounds", {600, 3000}}, {"scale", "log"}, {"start", 1000}}},
                {"delta_deg", 20.0}}},
              {"stages",
               {{{"name", "static"}, {"datasets", {"shear"}}, {"free", {"cohesion_Pa", "phi_deg"}}},
                {{"name", "dynamic"}, {"datasets", {"bin"}}, {"free", {"gamma_kg_m3"}}, {"optimiser", {{"method", "sbplx"}}}}}}});
  const Job job = load_job((dir / "job.json").string());
  auto ex = executor();
  const FitResult r = run_fit(job, *ex);
  ASSERT_EQ(r.stages.size(), 2u);
  EXPECT_EQ(r.stages[0].free, (std::vector<std::string>{"cohesion_Pa", "phi_deg"}));
  EXPECT_EQ(r.stages[1].free, (std::vector<std::string>{"gamma_kg_m3"}));
  // The dynamic stage did not move the static values.
  EXPECT_DOUBLE_EQ(r.parameter("phi_deg").value, r.stages[0].values.at("phi_deg"));
  EXPECT_DOUBLE_EQ(r.parameter("cohesion_Pa").value, r.stages[0].values.at("cohesion_Pa"));
  // Static values within their stage's 95% interval; γ's stage error is conditional on the static
  // values (it ignores their uncertainty), so γ is checked against the joint interval of all data.
  for (const auto& [name, v] : r.stages[0].values) {
    const double truth = name == "phi_deg" ? phi : c;
    EXPECT_LT(std::abs(v - truth), 1.96 * r.stages[0].se.at(name)) << name << " " << v << " ± " << r.stages[0].se.at(name);
  }
  const auto& g = r.parameter("gamma_kg_m3");
  std::cout << "gamma " << g.value << " stage se " << r.stages[1].se.at("gamma_kg_m3") << " joint [" << g.interval_lo << ", "
            << g.interval_hi << "]\n";
  EXPECT_LT(std::abs(g.value - gamma) / gamma, 0.05);
  EXPECT_LE(g.interval_lo, gamma);
  EXPECT_GE(g.interval_hi, gamma);
  // 16 shear-series points + 4 peaks + 12 draft points, all with predictions.
  EXPECT_EQ(r.n_points, 32);
  EXPECT_EQ(r.free_parameters.size(), 3u);
  for (const auto& h : r.history) EXPECT_TRUE(h.stage == "static" || h.stage == "dynamic" || h.stage == "final") << h.stage;
}

TEST(Stages, PerSpeedLevelThenLineRecoversPlantedLine) {
  register_builtin_simulators();
  register_simulator("test.damped_tool", damped_tool);
  const auto dir = temp_dir("per_point_line");
  const double c0 = 31.5, c1 = -13.6;
  Noise noise(8);
  nlohmann::json pts = nlohmann::json::array();
  for (double v : {0.8, 1.1, 1.5, 2.1, 2.8, 4.1})
    for (double d : {0.15, 0.25, 0.35}) {
      const double c = std::max(0.0, c0 + c1 * v), f = (1000 + 30 * c * v + 50 * v * v) * d / 0.25;
      pts.push_back({{"observable", "draft_N"}, {"value", f * (1 + 0.01 * noise())}, {"sigma", 0.01 * f},
                     {"covariates", {{"speed_m_s", v}, {"depth_m", d}}}});
    }
  write_json(dir / "bin.json", {{"kind", "soil_bin"}, {"provenance", provenance_synthetic(8, 0.01, {{"damping_c0", c0}, {"damping_c1", c1}})},
                                {"units", {{"draft_N", "N"}, {"speed_m_s", "m/s"}, {"depth_m", "m"}}}, {"points", pts}});
  write_json(dir / "job.json",
             {{"simulator", "test.damped_tool"},
              {"datasets", {"bin.json"}},
              {"parameters", {{"damping_c0", {{"bounds", {0, 100}}, {"start", 10}}}, {"damping_c1", {{"bounds", {-50, 50}}, {"start", 0}}}}},
              {"laws", {{{"type", "clamped_line"}, {"output", "damping_c"}, {"intercept", "damping_c0"}, {"slope", "damping_c1"},
                         {"covariate", "speed_m_s"}}}},
              {"stages", {{{"name", "damping"}, {"type", "per_point_then_line"}, {"intercept", "damping_c0"}, {"slope", "damping_c1"},
                           {"covariate", "speed_m_s"}}}}});
  const Job job = load_job((dir / "job.json").string());
  auto ex = executor();
  const FitResult r = run_fit(job, *ex);
  ASSERT_EQ(r.stages.size(), 1u);
  const auto& st = r.stages[0];
  ASSERT_EQ(st.per_point.size(), 6u);
  // Above 2.3 m/s the planted line is clamped to 0: those levels sit at the clamp, not in the line.
  EXPECT_TRUE(st.per_point[0].used_in_line);
  EXPECT_TRUE(st.per_point[3].used_in_line);
  EXPECT_FALSE(st.per_point[4].used_in_line);
  EXPECT_FALSE(st.per_point[5].used_in_line);
  for (std::size_t k = 0; k < 4; ++k) {
    const double truth = c0 + c1 * st.per_point[k].x;
    EXPECT_LT(std::abs(st.per_point[k].value - truth), 3 * st.per_point[k].se) << st.per_point[k].x;
  }
  EXPECT_LT(std::abs(st.values.at("damping_c0") - c0), 1.96 * st.se.at("damping_c0")) << st.values.at("damping_c0");
  EXPECT_LT(std::abs(st.values.at("damping_c1") - c1), 1.96 * st.se.at("damping_c1")) << st.values.at("damping_c1");
  EXPECT_NEAR(r.parameter("damping_c0").value, st.values.at("damping_c0"), 1e-12);
  // The final joint intervals (all draft data) also hold the planted line.
  for (auto [name, truth] : {std::pair<const char*, double>{"damping_c0", c0}, {"damping_c1", c1}}) {
    EXPECT_LE(r.parameter(name).interval_lo, truth) << name;
    EXPECT_GE(r.parameter(name).interval_hi, truth) << name;
  }
  EXPECT_LT(r.chi2, 3.0 * r.n_points);
}

// A staged job's per-stage errors follow the job's uncertainty rule on each stage's own χ²: with
// the Birge ratio, se × √max(1, χ²/dof) of that stage (before, they were always at the stated
// noise while the final covariance carried the factor). Data with 6% noise stated as 2%, so
// χ²/dof ≈ 9 in both stages.
TEST(Stages, StageErrorsCarryTheBirgeRatioOfTheirOwnStage) {
  register_builtin_simulators();
  const auto dir = temp_dir("stages_birge");
  const std::map<std::string, double> truth = {{"phi_deg", 30}, {"cohesion_Pa", 3000}, {"gamma_kg_m3", 1800}, {"delta_deg", 20}};
  for (const auto& [file, seed] : {std::pair<std::string, std::uint64_t>{"a.json", 31}, {"b.json", 32}}) {
    auto d = draft_dataset(truth, seed, 0.06);
    for (auto& p : d["points"]) p["sigma"] = p["sigma"].get<double>() / 3.0;
    write_json(dir / file, d);
  }
  const auto run = [&](bool birge) {
    nlohmann::json job = {
        {"datasets", {{{"file", "a.json"}, {"id", "a"}, {"simulator", "analytic.draft"}},
                      {{"file", "b.json"}, {"id", "b"}, {"simulator", "analytic.draft"}}}},
        {"parameters",
         {{"phi_deg", {{"bounds", {15, 45}}, {"start", 25}}},
          {"gamma_kg_m3", {{"bounds", {600, 3000}}, {"scale", "log"}, {"start", 1200}}},
          {"cohesion_Pa", 3000.0},
          {"delta_deg", 20.0}}},
        {"uncertainty", {{"birge_ratio", birge}}},
        {"stages",
         {{{"name", "first"}, {"datasets", {"a"}}, {"free", {"phi_deg"}}},
          {{"name", "second"}, {"datasets", {"b"}}, {"free", {"gamma_kg_m3"}}}}}};
    write_json(dir / "job.json", job);
    auto ex = executor();
    return run_fit(load_job((dir / "job.json").string()), *ex);
  };
  const FitResult plain = run(false), birge = run(true);
  ASSERT_EQ(plain.stages.size(), 2u);
  ASSERT_EQ(birge.stages.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    const auto& s0 = plain.stages[k];
    const auto& s1 = birge.stages[k];
    ASSERT_EQ(s0.free.size(), 1u);
    const std::string& name = s0.free[0];
    EXPECT_DOUBLE_EQ(s0.values.at(name), s1.values.at(name)) << "the factor must not move the fit";
    const double chi2 = 2.0 * s1.objective;
    const int dof = 12 - 1;  // 3 depths × 4 speeds, one free parameter
    EXPECT_GT(chi2 / dof, 3.0) << "the stated noise must be too small for this test";
    EXPECT_NEAR(s1.se.at(name) / s0.se.at(name), std::sqrt(chi2 / dof), 1e-9 * std::sqrt(chi2 / dof)) << s0.name;
  }
}
