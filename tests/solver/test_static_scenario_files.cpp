// Shear-box and triaxial scenario files (static_scenario.hpp): the shipped examples parse, bad
// files are refused naming the file and the field, the σ–τ line recovers a known line and its
// intervals follow textbook least squares, Student's t matches its closed forms, and a small series
// writes its curves and reports seed-to-seed error bars.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "scratch_dir.hpp"
#include "tilth/solver/scenario.hpp"
#include "tilth/solver/scenarios/static_scenario.hpp"

using namespace tilth::solver;
using nlohmann::json;

namespace {

std::string error_of(const json& j, const std::string& source = "bad.json") {
  try {
    parse_static_scenario(j, source);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

json shear_file() {
  return {{"kind", "shear_box"}, {"fidelity", "reduced"}, {"normal_stress_Pa", 40000},
          {"contact", {{"E_c", 2.2e6}, {"mu", 0.6}}}, {"soil", {{"porosity", 0.4}}},
          {"bonds", {{"kn", 2e6}, {"ks", 1e6}, {"sigma_c", 2e4}, {"tau_c", 1e4}, {"lambda", 0.5}}}};
}

}  // namespace

TEST(StaticScenarioFiles, ShippedExamplesParse) {
  int found = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(TILTH_SOURCE_DIR) + "/solver/scenarios")) {
    if (e.path().extension() != ".json") continue;
    const json j = read_json_file(e.path().string());
    if (!is_static_scenario(j)) continue;
    const StaticScenario sc = parse_static_scenario(j, e.path().string());
    EXPECT_FALSE(sc.stresses.empty()) << e.path();
    EXPECT_FALSE(sc.seeds.empty()) << e.path();
    ++found;
  }
  EXPECT_GE(found, 4);
}

TEST(StaticScenarioFiles, BadFilesNameTheFileAndTheField) {
  EXPECT_TRUE(error_of(shear_file()).empty()) << error_of(shear_file());
  auto with = [](const std::string& path, const json& v) {
    json j = shear_file();
    j[json::json_pointer(path)] = v;
    return j;
  };
  struct Case {
    json file;
    std::string expect;
  };
  const std::vector<Case> cases{
      {with("/colour", "red"), "bad.json: colour: unknown field"},
      {with("/soil/porosity", 1.5), "bad.json: soil.porosity: must lie in (0, 1)"},
      {with("/soil/porosity", 0.0), "bad.json: soil.porosity: must lie in (0, 1)"},
      {with("/bonds/sigma_c", -2e4), "bad.json: bonds.sigma_c: must be >= 0"},
      {with("/bonds/tau_c", -1.0), "bad.json: bonds.tau_c: must be >= 0"},
      {with("/contact/E_c", "big"), "bad.json: contact.E_c: expected a number"},
      {with("/normal_stresses_Pa", json::array({20000, 60000})), "give either"},
      {with("/normal_stress_Pa", 1e6), "bad.json: shear_box.normal_stress: the servo cannot hold"},
      {with("/specimen", {{"method", "drop"}}), "bad.json: specimen.method: expected \"grow\" or \"pour\""},
      {with("/seeds", json::array({1, 1})), "bad.json: seeds: seed 1 is listed twice"},
      {with("/fidelity", "huge"), "bad.json: fidelity: expected \"reduced\" or \"paper\""},
      {with("/test", {{"shear_velocity_m_s", -0.1}}), "bad.json: test.shear_velocity_m_s: must be > 0"},
      {with("/test", {{"max_displacement_m", 0.2}}), "bad.json: shear_box.max_displacement"},
  };
  for (const auto& c : cases) {
    const std::string e = error_of(c.file);
    EXPECT_NE(e.find(c.expect), std::string::npos) << "expected \"" << c.expect << "\", got \"" << e << "\"";
  }
  json no_stress = shear_file();
  no_stress.erase("normal_stress_Pa");
  EXPECT_NE(error_of(no_stress).find("normal_stress_Pa: required field is missing"), std::string::npos);
  json triax = {{"kind", "triaxial"}, {"confining_Pa", 5e5}, {"contact", {{"E_c", 1e6}}}};
  EXPECT_NE(error_of(triax).find("bad.json: triaxial.confining: the servo cannot hold"), std::string::npos);
  triax["confining_Pa"] = 48698;
  triax["test"] = {{"strain_rate", 0.2}};
  EXPECT_NE(error_of(triax).find("bad.json: test.strain_rate: unknown field"), std::string::npos);
  EXPECT_FALSE(is_static_scenario(json{{"kind", "soil_bin"}}));
}

TEST(StaticScenarioFiles, StudentTMatchesClosedForms) {
  // dof 1: t = tan(π (p − 1/2)); dof 2: t = (2p − 1) / sqrt(2 p (1 − p)); p = 0.975.
  EXPECT_NEAR(student_t95(1), std::tan(kPi * 0.475), 1e-12);
  EXPECT_NEAR(student_t95(2), 0.95 / std::sqrt(2.0 * 0.975 * 0.025), 1e-12);
  // dof 4: t = 2 sqrt(q − 1), q = cos(acos(sqrt α) / 3) / sqrt α, α = 4 p (1 − p).
  const double alpha = 4.0 * 0.975 * 0.025, q = std::cos(std::acos(std::sqrt(alpha)) / 3.0) / std::sqrt(alpha);
  EXPECT_NEAR(student_t95(4), 2.0 * std::sqrt(q - 1.0), 1e-12);
  EXPECT_NEAR(student_t95(0), 1.959963984540054, 1e-12);  // the normal's 97.5% point
  // mpmath at 40 digits (the root of the regularised incomplete beta); t tables give 2.000 and 1.980.
  EXPECT_NEAR(student_t95(60), 2.000298, 1e-6);
  EXPECT_NEAR(student_t95(120), 1.979930, 1e-6);
}

TEST(StaticScenarioFiles, MohrCoulombLineRecoversKnownLineAndTextbookErrors) {
  // Exactly on τ = 10 kPa + σ tan 30°.
  const std::vector<double> sigma{20e3, 40e3, 60e3, 80e3};
  std::vector<double> tau;
  for (double s : sigma) tau.push_back(10e3 + s * std::tan(kPi / 6.0));
  MohrCoulombFit f = fit_mohr_coulomb(sigma, tau, std::vector<double>(4, 100.0));
  EXPECT_NEAR(f.cohesion, 10e3, 1e-6);
  EXPECT_NEAR(f.phi_deg, 30.0, 1e-9);
  // Scatter far beyond the stated errors: the errors are those of ordinary least squares,
  // se(slope) = s / sqrt(Sxx), se(c) = s sqrt(Σσ² / (n Sxx)), s² = RSS / (n − 2).
  const std::vector<double> noise{800.0, -1200.0, 300.0, 500.0};
  for (std::size_t i = 0; i < 4; ++i) tau[i] += noise[i];
  f = fit_mohr_coulomb(sigma, tau, std::vector<double>(4, 1.0));
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < 4; ++i) {
    mx += sigma[i] / 4.0;
    my += tau[i] / 4.0;
  }
  double sxx = 0.0, sxy = 0.0, sum_x2 = 0.0;
  for (std::size_t i = 0; i < 4; ++i) {
    sxx += (sigma[i] - mx) * (sigma[i] - mx);
    sxy += (sigma[i] - mx) * (tau[i] - my);
    sum_x2 += sigma[i] * sigma[i];
  }
  const double b = sxy / sxx, a = my - b * mx;
  double rss = 0.0;
  for (std::size_t i = 0; i < 4; ++i) rss += std::pow(tau[i] - a - b * sigma[i], 2);
  const double s = std::sqrt(rss / 2.0);
  EXPECT_NEAR(f.slope, b, 1e-12);
  EXPECT_NEAR(f.cohesion, a, 1e-6);
  EXPECT_NEAR(f.slope_se, s / std::sqrt(sxx), 1e-9);
  EXPECT_NEAR(f.cohesion_se, s * std::sqrt(sum_x2 / (4.0 * sxx)), 1e-6);
}

TEST(StaticScenarioFiles, SmallSeriesWritesCurvesAndSeedToSeedErrors) {
  const auto dir = tilth::testing_support::scratch_path("static_scenario");
  std::filesystem::remove_all(dir);
  json j = shear_file();
  j.erase("normal_stress_Pa");
  j["normal_stresses_Pa"] = {30000, 60000};
  j["seeds"] = {1, 2};
  j["specimen"] = {{"cache_dir", (dir / "cache").string()}};
  j["test"] = {{"max_displacement_m", 0.012}};  // short: this checks the bookkeeping, not the physics
  const StaticScenario sc = parse_static_scenario(j, "series.json");
  StaticRunSettings st;
  st.out_dir = (dir / "out").string();
  const json r = run_static_scenario(sc, st, nullptr);
  ASSERT_EQ(r.at("runs").size(), 4u);
  EXPECT_FALSE(r.at("runs")[0].at("specimen_from_cache").get<bool>());
  EXPECT_TRUE(r.at("runs")[2].at("specimen_from_cache").get<bool>()) << "seed 1's specimen reused at the next stress";
  for (const auto& run : r.at("runs")) {
    const auto csv = std::filesystem::path(st.out_dir) / run.at("curve_csv").get<std::string>();
    std::ifstream f(csv);
    std::string header, line;
    std::getline(f, header);
    EXPECT_EQ(header, "displacement_m,shear_stress_Pa,normal_stress_Pa,dilation_m");
    std::size_t rows = 0;
    while (std::getline(f, line)) ++rows;
    EXPECT_GT(rows, 50u) << csv;
    EXPECT_EQ(run.at("quasi_static").get<bool>(), run.at("inertial_number").get<double>() < kQuasiStaticInertialLimit);
  }
  // Per stress: mean of the two seeds, SE = |a − b| / 2 (sd / sqrt(2) of two values).
  for (std::size_t k = 0; k < 2; ++k) {
    const double a = r["runs"][2 * k]["peak_shear_Pa"], b = r["runs"][2 * k + 1]["peak_shear_Pa"];
    const json& s = r["stresses"][k];
    EXPECT_EQ(s["se_source"], "seeds");
    EXPECT_NEAR(s["peak_shear_Pa"].get<double>(), 0.5 * (a + b), 1e-9);
    EXPECT_NEAR(s["peak_shear_se_Pa"].get<double>(), 0.5 * std::abs(a - b), 1e-9);
  }
  const json& mc = r.at("mohr_coulomb").at("peak");
  EXPECT_EQ(mc.at("dof"), 0);
  EXPECT_FALSE(mc.contains("warning")) << "two seeds: the errors are seed-to-seed";
  // dof 0: the normal's 97.5% point.
  EXPECT_NEAR(mc.at("phi_ci95_deg").get<double>(), 1.959963984540054 * mc.at("phi_se_deg").get<double>(), 1e-12);
  EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(st.out_dir) / "result.json"));
  // A servo given too few steps to bring the plate to σ_n stops at that limit with an error (the
  // specimen comes from the cache, so this costs only the 50 steps).
  ShearBoxSpec hurried = sc.shear_box;
  hurried.normal_stress = 60000;
  hurried.consolidation_steps = 50;
  try {
    run_shear_box(hurried);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("servo cannot hold 60000 Pa"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("consolidation_steps = 50"), std::string::npos) << e.what();
  }
}
