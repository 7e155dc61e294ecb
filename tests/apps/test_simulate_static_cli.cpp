// `tilth simulate` with triaxial / shear-box scenario files: a short triaxial run writes its curve
// and result.json (same as printed) and reports E50 beside E_c; bad files exit 2 naming file and
// field; options that do not apply are refused.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_support.hpp"

namespace fs = std::filesystem;

namespace {

using cliapp::CmdResult;
using cliapp::run_in;
fs::path temp_dir(const std::string& name) { return cliapp::fresh_dir("simstatic", name); }
void write(const fs::path& p, const nlohmann::json& j) { cliapp::write_json(p, j); }

nlohmann::json short_triaxial() {
  return {{"kind", "triaxial"}, {"confining_Pa", 48698}, {"seed", 5},
          {"specimen", {{"cache_dir", "cache"}}}, {"test", {{"max_axial_strain", 0.04}}}};
}

}  // namespace

TEST(SimulateStaticCli, ShortTriaxialWritesCurveAndResult) {
  const auto dir = temp_dir("run");
  write(dir / "tx.json", short_triaxial());
  const CmdResult r = run_in("simulate tx.json --out out", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto printed = nlohmann::json::parse(r.out);
  std::ifstream f(dir / "out" / "result.json");
  const auto saved = nlohmann::json::parse(f);
  EXPECT_EQ(printed, saved);
  ASSERT_EQ(saved.at("runs").size(), 1u);
  const auto& run0 = saved["runs"][0];
  EXPECT_EQ(run0.at("curve_csv"), "triaxial_48698Pa_seed5.csv");
  EXPECT_TRUE(fs::exists(dir / "out" / "triaxial_48698Pa_seed5.csv"));
  EXPECT_TRUE(fs::exists(dir / "cache")) << "specimen cache relative to the scenario file";
  const auto& st = saved["stresses"][0];
  EXPECT_EQ(st.at("se_source"), "within_run");
  EXPECT_NEAR(st.at("young_modulus_over_E_c").get<double>(), st.at("young_modulus_Pa").get<double>() / 1e6, 1e-12);
  EXPECT_NE(r.err.find("peak q"), std::string::npos) << "progress on stderr";
}

TEST(SimulateStaticCli, BadFilesExitTwoNamingFileAndField) {
  const auto dir = temp_dir("bad");
  auto j = short_triaxial();
  j["soil"] = {{"porosity", 1.2}};
  write(dir / "porous.json", j);
  CmdResult r = run_in("simulate porous.json", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("porous.json: soil.porosity: must lie in (0, 1)"), std::string::npos) << r.err;
  j = short_triaxial();
  j["bonds"] = {{"sigma_c", -1.0}};
  write(dir / "weak.json", j);
  r = run_in("simulate weak.json", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("weak.json: bonds.sigma_c: must be >= 0"), std::string::npos) << r.err;
  r = run_in("simulate weak.json --checkpoint x.h5", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("do not apply"), std::string::npos) << r.err;
}
