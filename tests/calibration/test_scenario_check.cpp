// check_job_scenarios: a dem.soil_bin job's bad pose or depth is named before any run, at the file
// and path where the user wrote it (the job's scenario, a data-set entry's, the data set's, or a
// point's covariates); a sound job passes.
#include <gtest/gtest.h>

#include "test_fit_support.hpp"
#include "tilth/calibration/builtin_simulators.hpp"
#include "tilth/calibration/models/dem_soil_bin.hpp"
#include "tilth/calibration/fit/job.hpp"
#include "tilth/calibration/models/scenario_check.hpp"

using namespace tilth::calibration;
using namespace tilth::calibration::testing;
namespace fs = std::filesystem;

namespace {

// A reduced-fidelity soil-bin data set (bin 0.35 m high) at two depths.
nlohmann::json bin_data(double second_depth, const nlohmann::json& scenario = nlohmann::json::object()) {
  nlohmann::json pts = nlohmann::json::array();
  for (double depth : {0.2, second_depth})
    pts.push_back({{"observable", "draft_N"}, {"value", 500.0}, {"sigma", 20.0}, {"covariates", {{"speed_m_s", 1.5}, {"depth_m", depth}}}});
  nlohmann::json d = {{"kind", "soil_bin"},
                      {"provenance", {{"type", "measured"}, {"source", "lab"}}},
                      {"units", {{"draft_N", "N"}, {"speed_m_s", "m/s"}, {"depth_m", "m"}}},
                      {"points", pts}};
  if (!scenario.empty()) d["scenario"] = scenario;
  return d;
}

std::vector<Fault> faults_of(const fs::path& dir, const nlohmann::json& job_scenario, const nlohmann::json& entry_scenario = {}) {
  nlohmann::json entry = {{"file", "bin.json"}};
  if (!entry_scenario.is_null()) entry["scenario"] = entry_scenario;
  nlohmann::json job = {{"simulator", "dem.soil_bin"},
                        {"datasets", {entry}},
                        {"parameters", {{"mu", {{"bounds", {0.2, 1.0}}, {"start", 0.6}}}}}};
  if (!job_scenario.is_null()) job["scenario"] = job_scenario;
  write_json(dir / "job.json", job);
  return check_job_scenarios(load_job((dir / "job.json").string()), "job.json");
}

}  // namespace

TEST(ScenarioCheck, NamesTheFileAndFieldOfABadPose) {
  register_builtin_simulators();
  const auto dir = temp_dir("scenario_check");
  write_json(dir / "bin.json", bin_data(0.25));
  EXPECT_TRUE(faults_of(dir, nullptr).empty());

  auto one = [](const std::vector<Fault>& f) {
    EXPECT_EQ(f.size(), 1u);
    return f.empty() ? Fault{} : f[0];
  };
  // In the job's scenario: a start inside the packing.
  const Fault inside = one(faults_of(dir, {{"tool", {{"x_start", 0.1}}}}));
  EXPECT_EQ(inside.file, "job.json");
  EXPECT_EQ(inside.field, "scenario.tool.x_start");
  EXPECT_NE(inside.message.find("inside the packing (its face is x = 0); expected x_start <= 0"), std::string::npos) << inside.message;
  // In the data-set entry of the job: a tool across the side wall.
  const Fault wall = one(faults_of(dir, nullptr, {{"tool", {{"y", 0.05}}}}));
  EXPECT_EQ(wall.file, "job.json");
  EXPECT_EQ(wall.field, "datasets[0].scenario.tool.y");
  EXPECT_NE(wall.message.find("crosses a side wall"), std::string::npos) << wall.message;
  // In the data set's own scenario.
  write_json(dir / "bin.json", bin_data(0.25, {{"tool", {{"y", 0.05}}}}));
  const Fault ds = one(faults_of(dir, nullptr));
  EXPECT_EQ(ds.file, (dir / "bin.json").string());
  EXPECT_EQ(ds.field, "scenario.tool.y");
  // A point's depth below the soil (bin.height 0.35 m): the second point's covariate.
  write_json(dir / "bin.json", bin_data(0.4));
  const Fault deep = one(faults_of(dir, nullptr));
  EXPECT_EQ(deep.file, (dir / "bin.json").string());
  EXPECT_EQ(deep.field, "points[1].covariates.depth_m");
  EXPECT_NE(deep.message.find("deeper than the soil"), std::string::npos) << deep.message;
}

TEST(ScenarioCheck, TheUsersBinKeysReachTheSoilBin) {
  // Each key travels from the scenario into the spec a run would build: its bad value is named.
  auto error_of = [](const nlohmann::json& scenario, const std::map<std::string, double>& params = {}) {
    SimulationRequest r;
    r.simulator = "dem.soil_bin";
    r.scenario = scenario;
    r.parameters = params;
    try {
      check_dem_soil_bin_scenario(r, "bin.json");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error_of({{"depth_m", 0.2}}), "");
  EXPECT_NE(error_of({{"packing", {{"method", "pour"}, {"count", 100000}}}}).find("bin.json: packing.count:"), std::string::npos);
  EXPECT_NE(error_of({{"soil", {{"density", -5.0}}}}).find("bin.json: soil.density:"), std::string::npos);
  EXPECT_NE(error_of({{"contact", {{"kn", 1e4}, {"ks", -1.0}}}}).find("bin.json: contact.ks:"), std::string::npos);
  EXPECT_NE(error_of({{"effects", {{"damping_line", "sometimes"}}}}).find("bin.json: effects.damping_line"), std::string::npos)
      << error_of({{"effects", {{"damping_line", "sometimes"}}}});
  // A parameter of the same name wins over the scenario's value.
  EXPECT_EQ(error_of({{"contact", {{"kn", 1e4}, {"ks", -1.0}}}}, {{"ks", 5e3}}), "");
}
