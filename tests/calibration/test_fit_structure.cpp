// Identifiability, ties, robust loss, failing simulations and the fit directory.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "test_fit_support.hpp"
#include "test_simulator_wrappers.hpp"
#include "tilth/calibration/fit/fit.hpp"
#include "tilth/calibration/models/evaluate.hpp"
#include "tilth/calibration/report_writer.hpp"

using namespace tilth::calibration;
using namespace tilth::calibration::testing;

namespace {
double par(const SimulationRequest& r, const char* n) { return r.parameters.at(n); }
double cov(const SimulationRequest& r, const char* n) { return r.scenario.at(n).get<double>(); }

// f = E_c·mu·d + 1e6·kappa·d²: E_c and mu enter only as their product.
SimulationResult product_model(const SimulationRequest& r, int) {
  SimulationResult s;
  s.ok = true;
  const double d = cov(r, "depth_m");
  s.observables["draft_N"] = {par(r, "E_c") * par(r, "mu") * d + 1e6 * par(r, "kappa") * d * d, 0.0};
  return s;
}

// Peak shear of a bonded material: τ = 0.3 σ̄ + 0.5 τ̄ + σ_n μ. Records σ̄/τ̄ of the last call.
std::atomic<double> g_last_ratio{0};
SimulationResult bond_model(const SimulationRequest& r, int) {
  SimulationResult s;
  s.ok = true;
  g_last_ratio = par(r, "pb_sigma") / par(r, "pb_tau");
  s.observables["peak_shear_Pa"] = {0.3 * par(r, "pb_sigma") + 0.5 * par(r, "pb_tau") + cov(r, "normal_stress_Pa") * par(r, "mu"), 0.0};
  return s;
}

// Mohr–Coulomb that fails (ok = false) for φ > 38°, to exercise failure handling.
SimulationResult fragile_shear(const SimulationRequest& r, int t) {
  if (par(r, "phi_deg") > 38) return failed_run("solver blew up");
  return run_as("analytic.shear", r, t);
}

void register_models() {
  register_builtin_simulators();
  register_simulator("test.product", product_model);
  register_simulator("test.bond", bond_model);
  register_simulator("test.fragile_shear", fragile_shear);
}

nlohmann::json points_dataset(const std::string& kind, const std::string& obs, const std::string& unit, const std::string& covariate,
                              const std::string& cov_unit, const std::vector<double>& xs, const std::vector<double>& ys,
                              const std::vector<double>& sig) {
  nlohmann::json pts = nlohmann::json::array();
  for (std::size_t i = 0; i < xs.size(); ++i)
    pts.push_back({{"observable", obs}, {"value", ys[i]}, {"sigma", sig[i]}, {"covariates", {{covariate, xs[i]}}}});
  return {{"kind", kind}, {"provenance", provenance_synthetic(1, 0.02, nlohmann::json::object())},
          {"units", {{obs, unit}, {covariate, cov_unit}}}, {"points", pts}};
}

// Mohr–Coulomb peak-shear data τ = c + σ tan φ with noise `rel`.
nlohmann::json shear_data(double c, double phi, std::uint64_t seed, double rel, int outlier = -1) {
  Noise noise(seed);
  std::vector<double> xs, ys, sig;
  for (int i = 0; i < 10; ++i) {
    const double sn = 1e4 + 1e4 * i;
    const double t = c + sn * std::tan(phi * M_PI / 180);
    xs.push_back(sn);
    sig.push_back(rel * t);
    ys.push_back(t + rel * t * noise() + (i == outlier ? 40 * rel * t : 0.0));
  }
  return points_dataset("shear_box", "peak_shear_Pa", "Pa", "normal_stress_Pa", "Pa", xs, ys, sig);
}

Job make_job(const std::string& name, const nlohmann::json& data, nlohmann::json job) {
  register_models();
  const auto dir = temp_dir(name);
  write_json(dir / "data.json", data);
  job["datasets"] = {"data.json"};
  write_json(dir / "job.json", job);
  return load_job((dir / "job.json").string());
}
}  // namespace

TEST(Identifiability, ProductOfTwoParametersIsNamedNotAFailure) {
  std::vector<double> ds, ys, sig;
  Noise noise(3);
  for (int i = 1; i <= 8; ++i) {
    const double d = 0.05 * i, f = 1e6 * 0.5 * d + 1e6 * 2.0 * d * d;
    ds.push_back(d);
    sig.push_back(0.02 * f);
    ys.push_back(f + 0.02 * f * noise());
  }
  const Job job = make_job("rank", points_dataset("soil_bin", "draft_N", "N", "depth_m", "m", ds, ys, sig),
                           {{"simulator", "test.product"},
                            {"parameters",
                             {{"E_c", {{"bounds", {1e5, 1e7}}, {"scale", "log"}, {"start", 3e5}}},
                              {"mu", {{"bounds", {0.1, 1.0}}, {"scale", "log"}, {"start", 0.3}}},
                              {"kappa", {{"bounds", {0.5, 5}}, {"start", 1.0}}}}},
                            {"optimiser", {{"method", "lm"}}}});
  auto ex = executor();
  const FitResult r = run_fit(job, *ex);
  EXPECT_EQ(r.identifiability.n_free, 3);
  EXPECT_EQ(r.identifiability.rank, 2);
  ASSERT_EQ(r.identifiability.null_space.size(), 1u);
  const auto& nd = r.identifiability.null_space[0];
  EXPECT_EQ(nd.combination, "E_c·mu");
  EXPECT_NE(nd.description.find("only the product is identified"), std::string::npos) << nd.description;
  EXPECT_FALSE(r.parameter("E_c").identified);
  EXPECT_FALSE(r.parameter("mu").identified);
  // Not a meaningless interval: an unidentified parameter's interval is its bounds, se undefined.
  EXPECT_TRUE(std::isnan(r.parameter("E_c").se));
  EXPECT_DOUBLE_EQ(r.parameter("E_c").interval_lo, 1e5);
  EXPECT_DOUBLE_EQ(r.parameter("E_c").interval_hi, 1e7);
  // The identified product and the independent parameter are recovered.
  EXPECT_NEAR(r.parameter("E_c").value * r.parameter("mu").value / 5e5, 1.0, 0.05);
  const auto& k = r.parameter("kappa");
  EXPECT_TRUE(k.identified);
  EXPECT_LE(k.interval_lo, 2.0);
  EXPECT_GE(k.interval_hi, 2.0);
}

TEST(Tie, SigmaFollowsTwiceTau) {
  std::vector<double> xs, ys, sig;
  Noise noise(5);
  for (int i = 0; i < 8; ++i) {
    const double sn = 5e3 * (i + 1), t = 0.3 * 2e4 + 0.5 * 1e4 + sn * 0.6;
    xs.push_back(sn);
    sig.push_back(0.02 * t);
    ys.push_back(t + 0.02 * t * noise());
  }
  const Job job = make_job("tie", points_dataset("shear_box", "peak_shear_Pa", "Pa", "normal_stress_Pa", "Pa", xs, ys, sig),
                           {{"simulator", "test.bond"},
                            {"parameters",
                             {{"pb_tau", {{"bounds", {1e3, 1e5}}, {"scale", "log"}, {"start", 5e3}}},
                              {"pb_sigma", {{"tie", "2*pb_tau"}}},
                              {"mu", {{"bounds", {0.1, 1.0}}, {"start", 0.3}}}}}});
  auto ex = executor();
  const FitResult r = run_fit(job, *ex);
  EXPECT_DOUBLE_EQ(g_last_ratio.load(), 2.0);  // every simulation saw σ̄ = 2 τ̄
  const auto& tau = r.parameter("pb_tau");
  const auto& sigma = r.parameter("pb_sigma");
  EXPECT_EQ(sigma.tie, "2*pb_tau");
  EXPECT_FALSE(sigma.free);
  EXPECT_DOUBLE_EQ(sigma.value, 2 * tau.value);
  EXPECT_DOUBLE_EQ(sigma.se, 2 * tau.se);
  EXPECT_LE(tau.interval_lo, 1e4);
  EXPECT_GE(tau.interval_hi, 1e4);
  EXPECT_EQ(r.free_parameters, (std::vector<std::string>{"mu", "pb_tau"}));
}

TEST(RobustLoss, HuberResistsAnOutlier) {
  const auto data = shear_data(3000, 30, 9, 0.02, 6);
  const nlohmann::json base = {{"simulator", "analytic.shear"},
                               {"parameters",
                                {{"cohesion_Pa", {{"bounds", {100, 2e4}}, {"scale", "log"}, {"start", 1500}}},
                                 {"phi_deg", {{"bounds", {10, 45}}, {"start", 20}}}}}};
  auto ex = executor();
  const FitResult plain = run_fit(make_job("robust_none", data, base), *ex);
  auto hj = base;
  hj["loss"] = {{"type", "huber"}, {"scale", 1.5}};
  const FitResult huber = run_fit(make_job("robust_huber", data, hj), *ex);
  const double err_plain = std::abs(plain.parameter("phi_deg").value - 30);
  const double err_huber = std::abs(huber.parameter("phi_deg").value - 30);
  EXPECT_LT(err_huber, 0.5 * err_plain) << "plain " << plain.parameter("phi_deg").value << " huber "
                                         << huber.parameter("phi_deg").value;
  EXPECT_LE(huber.parameter("phi_deg").interval_lo, 30.0);
  EXPECT_GE(huber.parameter("phi_deg").interval_hi, 30.0);
  // The outlier stands out in the whitened residuals of the robust fit.
  EXPECT_GT(std::abs(huber.points[6].residual), 20.0);
  auto cj = base;
  cj["loss"] = "cauchy";
  // Cauchy's loss is not convex: a global design finds the basin, LM polishes.
  cj["optimiser"] = {{"method", "global"}, {"points", 16}, {"local", "lm"}};
  const FitResult cauchy = run_fit(make_job("robust_cauchy", data, cj), *ex);
  EXPECT_LT(std::abs(cauchy.parameter("phi_deg").value - 30), 0.5 * err_plain);
}

// The Birge ratio (uncertainty.birge_ratio) keeps the stated σ as the unit but widens the
// intervals by √(χ²/dof) when the misfit exceeds it, and never narrows them.
TEST(Uncertainty, BirgeRatioWidensIntervalsOnlyWhenTheMisfitExceedsTheStatedNoise) {
  const nlohmann::json base = {{"simulator", "analytic.shear"},
                               {"parameters",
                                {{"cohesion_Pa", {{"bounds", {100, 2e4}}, {"scale", "log"}, {"start", 1500}}},
                                 {"phi_deg", {{"bounds", {10, 45}}, {"start", 20}}}}}};
  auto birge = base;
  birge["uncertainty"] = {{"birge_ratio", true}};
  auto ex = executor();
  const auto stated_sigma_times = [](nlohmann::json d, double f) {
    for (auto& p : d["points"]) p["sigma"] = p["sigma"].get<double>() * f;
    return d;
  };
  // Noise of 6% stated as 2%: χ²/dof near 9.
  const auto under = stated_sigma_times(shear_data(3000, 30, 11, 0.06), 1.0 / 3.0);
  const FitResult plain_u = run_fit(make_job("birge_plain_u", under, base), *ex);
  const FitResult birge_u = run_fit(make_job("birge_on_u", under, birge), *ex);
  const double ratio = plain_u.chi2 / plain_u.dof;
  ASSERT_GT(ratio, 3.0);
  EXPECT_DOUBLE_EQ(plain_u.covariance_scale, 1.0);
  EXPECT_NEAR(birge_u.covariance_scale, ratio, 1e-9 * ratio);
  for (const char* name : {"cohesion_Pa", "phi_deg"}) {
    EXPECT_DOUBLE_EQ(birge_u.parameter(name).value, plain_u.parameter(name).value) << name;
    EXPECT_NEAR(birge_u.parameter(name).se / plain_u.parameter(name).se, std::sqrt(ratio), 1e-6) << name;
  }
  // At the stated 2% the truth falls outside φ's interval; widened, it is inside.
  const auto& phi_plain = plain_u.parameter("phi_deg");
  const auto& phi_birge = birge_u.parameter("phi_deg");
  EXPECT_TRUE(phi_birge.interval_lo <= 30.0 && 30.0 <= phi_birge.interval_hi)
      << phi_birge.interval_lo << " " << phi_birge.interval_hi << " (plain " << phi_plain.interval_lo << " "
      << phi_plain.interval_hi << ")";
  // Noise of 2% stated as 4%: χ²/dof near 1/4, and the intervals stay as stated.
  const auto over = stated_sigma_times(shear_data(3000, 30, 12, 0.02), 2.0);
  const FitResult plain_o = run_fit(make_job("birge_plain_o", over, base), *ex);
  const FitResult birge_o = run_fit(make_job("birge_on_o", over, birge), *ex);
  ASSERT_LT(plain_o.chi2 / plain_o.dof, 1.0);
  EXPECT_DOUBLE_EQ(birge_o.covariance_scale, 1.0);
  EXPECT_DOUBLE_EQ(birge_o.parameter("phi_deg").se, plain_o.parameter("phi_deg").se);
}

TEST(Failures, FailedSimulationsArePenalisedAndTheFitGoesOn) {
  const Job job = make_job("fragile", shear_data(3000, 30, 4, 0.02),
                           {{"simulator", "test.fragile_shear"},
                            {"parameters",
                             {{"cohesion_Pa", {{"bounds", {100, 2e4}}, {"scale", "log"}, {"start", 1500}}},
                              {"phi_deg", {{"bounds", {10, 45}}, {"start", 20}}}}},
                            {"optimiser", {{"method", "global"}, {"points", 16}}}});
  auto ex = executor();
  const FitResult r = run_fit(job, *ex);
  EXPECT_GT(r.failed_simulations, 0u);  // the design visits φ > 38°
  EXPECT_NEAR(r.parameter("phi_deg").value, 30, 1.5);
  for (const auto& p : r.points) EXPECT_TRUE(p.ok);

  // Each failed evaluation is on record with why, where in parameter space and which points: all
  // ten points of one evaluation share one simulator error, so one record per evaluation.
  ASSERT_FALSE(r.failures.empty());
  for (const auto& f : r.failures) {
    EXPECT_NE(f.error.find("solver blew up"), std::string::npos) << f.error;
    EXPECT_GT(f.parameters.at("phi_deg"), 38.0);
    EXPECT_EQ(f.points.size(), 10u);
    ASSERT_GE(f.evaluation, 1);
    ASSERT_LE(static_cast<std::size_t>(f.evaluation), r.history.size());
    EXPECT_GT(r.history[static_cast<std::size_t>(f.evaluation - 1)].objective, 1e5) << "the penalised evaluation";
  }
  std::size_t penalised = 0;
  for (const auto& h : r.history) penalised += h.objective > 1e5;
  EXPECT_EQ(r.failures.size() + r.failures_omitted, penalised);
  const auto reasons = failure_reasons(r.failures);
  ASSERT_EQ(reasons.size(), 1u);
  EXPECT_EQ(reasons.front().second, r.failures.size());

  // fit.json keeps them; the report names the reason.
  const auto dir = temp_dir("fragile_out");
  write_fit_directory(dir.string(), job, r);
  const auto back = read_fit_directory(dir.string());
  ASSERT_EQ(back.fit.failures.size(), r.failures.size());
  EXPECT_EQ(back.fit.failures.front().error, r.failures.front().error);
  EXPECT_EQ(back.fit.failures.front().points, r.failures.front().points);
  EXPECT_DOUBLE_EQ(back.fit.failures.front().parameters.at("phi_deg"), r.failures.front().parameters.at("phi_deg"));
  const auto files = write_reports_from_directory(dir.string());
  std::ifstream md(files.markdown);
  const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("## Failed simulations"), std::string::npos);
  EXPECT_NE(text.find("solver blew up"), std::string::npos);
}

TEST(FitDirectory, RoundTripAndUnfinishedDetection) {
  const Job job = make_job("fitdir", shear_data(3000, 30, 4, 0.02),
                           {{"simulator", "analytic.shear"},
                            {"parameters",
                             {{"cohesion_Pa", {{"bounds", {100, 2e4}}, {"scale", "log"}, {"start", 1500}}},
                              {"phi_deg", {{"bounds", {10, 45}}, {"start", 20}}}}}});
  auto ex = executor();
  const FitResult r = run_fit(job, *ex);
  const auto dir = temp_dir("fitdir_out");
  EXPECT_THROW(read_fit_directory(dir.string()), std::runtime_error);  // no fit.json yet
  try {
    read_fit_directory(dir.string());
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no finished fit"), std::string::npos);
  }
  write_fit_directory(dir.string(), job, r);
  for (const char* f : {"job.json", "fit.json", "report.json"}) EXPECT_TRUE(fs::exists(dir / f)) << f;
  const auto back = read_fit_directory(dir.string());
  EXPECT_EQ(back.fit.parameters.size(), r.parameters.size());
  EXPECT_DOUBLE_EQ(back.fit.parameter("phi_deg").value, r.parameter("phi_deg").value);
  EXPECT_DOUBLE_EQ(back.fit.chi2, r.chi2);
  ASSERT_EQ(back.fit.jacobian.size(), 10u);
  EXPECT_DOUBLE_EQ(back.fit.jacobian[3][1], r.jacobian[3][1]);
  EXPECT_EQ(back.job.datasets[0].file, job.datasets[0].file);
  EXPECT_EQ(back.fit.points[2].covariates.at("normal_stress_Pa"), 3e4);
  // The reloaded job evaluates to the stored predictions (what the diagnosis relies on).
  const auto pred = evaluate(back.job, back.fit.values(), *ex);
  for (std::size_t i = 0; i < pred.points.size(); ++i) EXPECT_NEAR(pred.points[i].value, back.fit.points[i].prediction, 1e-9);
  // J columns are ∂f/∂θ / σ: check one against the closed form ∂τ/∂c = 1.
  const std::size_t c_col = back.fit.free_parameters[0] == "cohesion_Pa" ? 0 : 1;
  // (central differences in ln c: sinh(hR)/(hR) ≈ 1.002 for h = 0.02, R = ln 200)
  EXPECT_NEAR(back.fit.jacobian[0][c_col] * back.fit.points[0].sigma, 1.0, 3e-3);
}
