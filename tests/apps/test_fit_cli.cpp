// The command line on good and bad files: `tilth validate` and `tilth fit` exit non-zero on bad
// input with a message naming file and field, and write nothing that looks like a finished fit.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>
#include <unistd.h>

#include "cli_support.hpp"
#include "scratch_dir.hpp"

namespace fs = std::filesystem;

namespace {
using cliapp::run;

fs::path examples() { return fs::path(TILTH_SOURCE_DIR) / "experiments_data" / "examples"; }

fs::path scratch(const std::string& name) {
  const fs::path d = tilth::testing_support::scratch_path("cli_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

using cliapp::read_json;
void write(const fs::path& p, const nlohmann::json& j) { std::ofstream(p) << j.dump(1); }
}  // namespace

TEST(ValidateCli, ShippedExamplesAreValid) {
  for (const char* f : {"soil_bin_analytic.json", "shear_box_analytic.json", "job_draft.json", "job_staged.json"}) {
    const auto r = run("validate " + (examples() / f).string());
    EXPECT_EQ(r.code, 0) << f << "\n" << r.out;
    EXPECT_NE(r.out.find("ok"), std::string::npos) << r.out;
  }
}

TEST(ValidateCli, BadDataFilesNameFileAndField) {
  const auto dir = scratch("validate_data");
  auto d = read_json(examples() / "soil_bin_analytic.json");
  d["points"][2].erase("sigma");
  d["points"][5]["covariates"]["velocity_m_s"] = 1.0;
  d["units"]["draft_N"] = "kN";
  write(dir / "bad.json", d);
  const auto r = run("validate " + (dir / "bad.json").string());
  EXPECT_NE(r.code, 0);
  for (const char* field : {"points[2].sigma", "points[5].covariates.velocity_m_s", "units.draft_N"}) {
    EXPECT_NE(r.out.find((dir / "bad.json").string() + ": " + field), std::string::npos) << field << "\n" << r.out;
  }
  // A NaN token.
  std::string text = d.dump();
  std::ofstream(dir / "nan.json") << text.replace(text.find("\"value\":") + 8, 0, "NaN, \"x\":");
  const auto r2 = run("validate " + (dir / "nan.json").string());
  EXPECT_NE(r2.code, 0);
  EXPECT_NE(r2.out.find("value"), std::string::npos) << r2.out;
}

TEST(ValidateCli, BadJobNamesFileAndField) {
  const auto dir = scratch("validate_job");
  fs::copy(examples() / "soil_bin_analytic.json", dir / "soil_bin_analytic.json");
  auto j = read_json(examples() / "job_draft.json");
  j["optimiser"]["trust_radius"] = 0.3;
  j["parameters"]["phi_deg"]["bounds"] = {45, 15};
  j["parameters"]["gamma_kg_m3"]["start"] = 5000;
  j["parameters"]["zeta"] = {{"bounds", {0, 1}}};
  write(dir / "job.json", j);
  const auto r = run("validate " + (dir / "job.json").string());
  EXPECT_NE(r.code, 0);
  for (const char* field : {"optimiser.trust_radius", "parameters.phi_deg.bounds", "parameters.gamma_kg_m3.start", "parameters.zeta"})
    EXPECT_NE(r.out.find((dir / "job.json").string() + ": " + field), std::string::npos) << field << "\n" << r.out;
}

TEST(FitCli, BadJobFailsBeforeAnySimulationAndLeavesNoFit) {
  const auto dir = scratch("fit_bad");
  fs::copy(examples() / "soil_bin_analytic.json", dir / "soil_bin_analytic.json");
  auto j = read_json(examples() / "job_draft.json");
  j["parameters"]["phi_deg"]["start"] = 60;
  write(dir / "job.json", j);
  const auto r = run("fit " + (dir / "job.json").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find((dir / "job.json").string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("parameters.phi_deg.start"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "out" / "fit.json"));
  EXPECT_FALSE(fs::exists(dir / "out" / "store"));  // nothing ran
}

TEST(FitCli, FitsTheExampleJobAndWritesTheFitDirectory) {
  const auto dir = scratch("fit_good");
  const auto r = run("fit " + (examples() / "job_draft.json").string() + " --out " + (dir / "out").string() + " --threads 2");
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* f : {"job.json", "fit.json", "report.json"}) EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
  const auto fit = read_json(dir / "out" / "fit.json");
  EXPECT_EQ(fit["format"], "tilth.fit/1");
  for (const char* key : {"parameters", "free_parameters", "covariance", "correlation", "identifiability", "points", "jacobian",
                          "chi2", "dof", "p_value", "simulations", "wall_s", "history", "optimiser", "seed"})
    EXPECT_TRUE(fit.contains(key)) << key;
  // The example was generated (by an independent Python implementation) at φ = 28°, c = 4 kPa,
  // γ = 1700 kg/m³: the intervals hold them.
  const std::map<std::string, double> truth = {{"phi_deg", 28.0}, {"cohesion_Pa", 4000.0}, {"gamma_kg_m3", 1700.0}};
  for (const auto& p : fit["parameters"]) {
    const std::string name = p["name"];
    if (!truth.count(name)) continue;
    EXPECT_LE(p["interval"][0].get<double>(), truth.at(name)) << name;
    EXPECT_GE(p["interval"][1].get<double>(), truth.at(name)) << name;
  }
  EXPECT_EQ(fit["points"].size(), 12u);
  EXPECT_EQ(fit["jacobian"]["values"].size(), 12u);
  // The job copy has absolute data paths and validates on its own.
  const auto job = read_json(dir / "out" / "job.json");
  EXPECT_TRUE(fs::path(job["datasets"][0]["file"].get<std::string>()).is_absolute());
  EXPECT_EQ(run("validate " + (dir / "out" / "job.json").string()).code, 0);
}

// An emulator budget that cannot buy the design: `tilth validate` names the field, and `tilth fit`
// refuses it before it creates the output directory or its run store.
TEST(FitCli, EmulatorBudgetTooSmallIsAFaultOfValidateAndFit) {
  const auto dir = scratch("emulator_budget");
  fs::copy(examples() / "soil_bin_analytic.json", dir / "soil_bin_analytic.json");
  auto j = read_json(examples() / "job_draft.json");
  j["optimiser"] = {{"method", "emulator"}, {"budget_runs", 10}};
  write(dir / "job.json", j);
  const auto v = run("validate " + (dir / "job.json").string());
  EXPECT_EQ(v.code, 1) << v.out;
  EXPECT_NE(v.out.find((dir / "job.json").string() + ": optimiser.budget_runs: 10 DEM runs buy"), std::string::npos) << v.out;
  const auto f = run("fit " + (dir / "job.json").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(f.code, 2) << f.out;
  EXPECT_NE(f.out.find("optimiser.budget_runs"), std::string::npos) << f.out;
  EXPECT_FALSE(fs::exists(dir / "out")) << "nothing is created for a refused job";
}
