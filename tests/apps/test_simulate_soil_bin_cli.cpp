// `tilth simulate` with a soil-bin scenario file ("kind": "soil_bin"): result.json equals what is
// printed; the settled specimen is cached and reused with the same draft; above the speed where the
// paper's damping line reaches zero (31.5/13.6 = 2.32 m/s) the damped run is the undamped one,
// bit for bit; bad fields exit 2 naming file and field.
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
fs::path temp_dir(const std::string& name) { return cliapp::fresh_dir("simbin", name); }
void write(const fs::path& p, const nlohmann::json& j) { cliapp::write_json(p, j); }

// The reduced bin at 2.5 m/s: a short cut (~1,500 steps).
nlohmann::json bin(const nlohmann::json& damping) {
  return {{"kind", "soil_bin"}, {"fidelity", "reduced"}, {"seed", 3}, {"speed_m_s", 2.5}, {"depth_m", 0.2},
          {"bonds", {{"enabled", true}}}, {"effects", {{"damping_line", damping}}}, {"cache_dir", "cache"}};
}

}  // namespace

TEST(SimulateSoilBinCli, WritesResultAndClampedDampingLineIsOffAboveItsZero) {
  const auto dir = temp_dir("run");
  write(dir / "off.json", bin("off"));
  write(dir / "line.json", bin({{"c0", 31.5}, {"c1", -13.6}}));
  const CmdResult off = run_in("simulate off.json --out off", dir);
  ASSERT_EQ(off.status, 0) << off.err;
  const auto printed = nlohmann::json::parse(off.out);
  std::ifstream f(dir / "off" / "result.json");
  const auto saved = nlohmann::json::parse(f);
  EXPECT_EQ(printed.at("draft_N"), saved.at("draft_N"));
  EXPECT_TRUE(saved.at("steady").get<bool>()) << saved.at("steady_note");
  EXPECT_GT(saved.at("draft_N").at("value").get<double>(), 0.0);
  EXPECT_FALSE(saved.at("specimen_from_cache").get<bool>());
  EXPECT_TRUE(saved.contains("series")) << "result.json keeps the force series";

  const CmdResult line = run_in("simulate line.json --out line", dir);
  ASSERT_EQ(line.status, 0) << line.err;
  const auto damped = nlohmann::json::parse(line.out);
  EXPECT_TRUE(damped.at("specimen_from_cache").get<bool>()) << "same soil and seed: the cached specimen";
  EXPECT_EQ(damped.at("damping_c_Ns_m").get<double>(), 0.0);
  EXPECT_EQ(damped.at("draft_N"), printed.at("draft_N")) << "c(2.5) = max(0, 31.5 - 13.6*2.5) = 0";
}

TEST(SimulateSoilBinCli, BadFieldExitsTwoNamingFileAndField) {
  const auto dir = temp_dir("bad");
  auto j = bin("off");
  j["effects"] = {{"damping_line", "sometimes"}};
  write(dir / "bad.json", j);
  const CmdResult r = run_in("simulate bad.json", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("bad.json"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("effects.damping_line"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("\"paper\""), std::string::npos) << "names the allowed values: " << r.err;
  auto k = bin("off");
  k["bin"] = {{"width", -1.0}};
  write(dir / "neg.json", k);
  const CmdResult r2 = run_in("simulate neg.json", dir);
  EXPECT_EQ(r2.status, 2);
  EXPECT_NE(r2.err.find("bin.width"), std::string::npos) << r2.err;
}
