// Soil-bin input errors name the field; the steady-state detector refuses a drifting series.
#include <cmath>
#include <fstream>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "tilth/solver/scenarios/soil_bin.hpp"

using namespace tilth::solver;

namespace {
std::string error_of(const std::string& json_text) {
  try {
    const SoilBinSpec s = soil_bin_spec_from_json(nlohmann::json::parse(json_text), "bin.json");
    run_soil_bin(s);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(SoilBinInput, ErrorsNameTheField) {
  EXPECT_NE(error_of(R"({"speed_m_s": 0})").find("bin.json: speed_m_s"), std::string::npos);
  EXPECT_NE(error_of(R"({"speed_m_s": -1})").find("speed_m_s"), std::string::npos);
  EXPECT_NE(error_of(R"({"depth_m": 0.5})").find("depth_m"), std::string::npos);  // bin 0.35 m high
  EXPECT_NE(error_of(R"({"depth_m": 0.5})").find("deeper than the soil"), std::string::npos);
  EXPECT_NE(error_of(R"({"tool": {"y": 0.05}})").find("tool.y: the tool"), std::string::npos);  // tool sticks out
  EXPECT_NE(error_of(R"({"tool": {"y": 2.0}})").find("tool.y"), std::string::npos);
  EXPECT_NE(error_of(R"({"fidelity": "huge"})").find("fidelity"), std::string::npos);
  EXPECT_NE(error_of(R"({"bin": {"lenght": 1}})").find("bin.lenght: unknown field"), std::string::npos);
  EXPECT_NE(error_of(R"({"tool": {"generator": {"rake_deg": 0}}})").find("tool.generator.rake_deg"), std::string::npos);
  EXPECT_NE(error_of(R"({"effects": {"damping_line": "sometimes"}})").find("bin.json: effects.damping_line: unknown preset"), std::string::npos);
  EXPECT_NE(error_of(R"({"effects": {"capillary": {"water": 0.7}}})").find("bin.json: effects.capillary.water: must be in [0, 0.45]"), std::string::npos);
  EXPECT_NE(error_of(R"({"soil": {"porosity": 0.95}})").find("soil.porosity"), std::string::npos);
  const std::string obj = ::testing::TempDir() + "/flat.obj";
  std::ofstream(obj) << "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n";
  EXPECT_NE(error_of(R"({"tool": {"mesh_file": ")" + obj + R"("}})").find("tool.mesh_file"), std::string::npos);
}

TEST(SoilBinSteadyState, AcceptsANoisyPlateauAndRefusesADrift) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 50.0);
  std::vector<double> plateau, drift;
  for (int i = 0; i < 400; ++i) {
    const double rise = i < 80 ? 1000.0 * i / 80.0 : 1000.0;  // transient then steady
    plateau.push_back(rise + noise(rng));
    drift.push_back(5.0 * i + noise(rng));  // never steady
  }
  const SteadyWindow w = detect_steady_state(plateau);
  ASSERT_TRUE(w.steady) << w.note;
  EXPECT_GE(w.first, 60u);
  EXPECT_LE(w.first, 120u);
  EXPECT_NEAR(w.mean, 1000.0, 4.0 * w.se + 1.0);
  EXPECT_GT(w.se, 0.0);
  const SteadyWindow d = detect_steady_state(drift);
  EXPECT_FALSE(d.steady);
  EXPECT_NE(d.note.find("no steady state"), std::string::npos);
}

TEST(SoilBinSteadyState, AResultWithoutSteadyStateSaysSoInsteadOfAMean) {
  SoilBinResult r;
  r.steady = false;
  r.steady_note = "no steady state: the best truncation lies beyond half of the series";
  r.draft_N = 123.0;  // must not be reported
  const nlohmann::json j = r.to_json(false);
  EXPECT_FALSE(j.at("steady").get<bool>());
  EXPECT_NE(j.at("steady_note").get<std::string>().find("no steady state"), std::string::npos);
  EXPECT_FALSE(j.contains("draft_N"));
  EXPECT_FALSE(j.contains("vertical_N"));
  EXPECT_FALSE(j.contains("window_tip_x_m"));
}
