// `tilth reproduce --path both` on the committed stand-in plans: the finite-difference path and
// the emulator path run into OUT/lm and OUT/emulator, and OUT/paths.{json,md} set them side by side.
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "test_reproduce_support.hpp"

using namespace reproapp;

namespace {

fs::path scratch(const std::string& name, bool with_emulator_plan) {
  const auto dir = temp_dir(name);
  fs::copy(source("experiments_data/paper"), dir / "paper", fs::copy_options::recursive);
  fs::create_directories(dir / "reference");
  for (const char* f : {"reproduce_standin.json", "standin_shear_box.json", "standin_triaxial.json", "standin_soil_bin.json"})
    fs::copy_file(source("experiments_data/reference/") / f, dir / "reference" / f);
  if (with_emulator_plan)
    fs::copy_file(source("experiments_data/reference/reproduce_standin_emulator.json"),
                  dir / "reference" / "reproduce_standin_emulator.json");
  return dir;
}

}  // namespace

TEST(ReproducePathsCli, BothPathsRecoverThePlantedValuesSideBySide) {
  const auto dir = scratch("paths", true);
  const CmdResult r = reproapp::tilth("reproduce --plan reference/reproduce_standin.json --path both --out out --quiet", dir);
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* f : {"out/lm/report.json", "out/emulator/report.json", "out/paths.json", "out/paths.md"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  const auto c = nlohmann::json::parse(slurp(dir / "out/paths.json"));
  ASSERT_EQ(c["paths"].size(), 2u);
  EXPECT_EQ(c["paths"][0]["path"], "lm");
  EXPECT_EQ(c["paths"][1]["path"], "emulator");
  for (const auto& p : c["paths"]) {
    // The data were synthesized with the paper's damping line: both paths find and add it, and
    // every planted value lies inside its interval.
    EXPECT_EQ(p["top"], "damping_line") << p.dump();
    EXPECT_EQ(p["effect"], "damping_line") << p.dump();
    EXPECT_EQ(p["planted_inside"][0], p["planted_inside"][1]) << p.dump();
    EXPECT_GE(p["planted_inside"][1].get<int>(), 5) << p.dump();
    EXPECT_LT(p["rms_after"].get<double>(), 0.25 * p["rms_before"].get<double>()) << p.dump();
  }
  // The emulator path learned from designs of runs, not from the LM path's store.
  const auto emu = nlohmann::json::parse(slurp(dir / "out/emulator/report.json"));
  EXPECT_GT(emu["timing"]["simulations"].get<int>(), 0);
  // Its damping line is as sharp as the data allow: half-widths within 1.3x the Cramér–Rao bound
  // from the data's sigma (issue 28's efficiency requirement).
  for (const auto& p : c["parameters"]) {
    if (p["name"] != "damping_c0" && p["name"] != "damping_c1") continue;
    const auto& e = p["by_path"]["emulator"];
    ASSERT_TRUE(e["half_width_vs_data_only"].is_number()) << p.dump();
    EXPECT_GE(e["half_width_vs_data_only"].get<double>(), 0.99) << "no interval is narrower than the data allow: " << p.dump();
    EXPECT_LE(e["half_width_vs_data_only"].get<double>(), 1.3) << p.dump();
  }
  const std::string md = slurp(dir / "out/paths.md");
  EXPECT_NE(md.find("emulator: fitted [95%]"), std::string::npos) << md;
  EXPECT_NE(md.find("lm: fitted [95%]"), std::string::npos) << md;
}

TEST(ReproducePathsCli, AMissingEmulatorPlanIsNamedBeforeAnyRun) {
  const auto dir = scratch("paths_missing", false);
  const CmdResult r = reproapp::tilth("reproduce --plan reference/reproduce_standin.json --path emulator --out out", dir);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("reproduce_standin_emulator.json"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("does not exist"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out" / "store")) << "nothing ran";
}

TEST(ReproducePathsCli, AFaultyEmulatorPlanIsRefusedBeforeTheFirstPathRuns) {
  const auto dir = scratch("paths_faulty", true);
  auto plan = nlohmann::json::parse(slurp(dir / "reference" / "reproduce_standin_emulator.json"));
  plan["datasets"][0]["sha256"] = std::string(64, '0');  // a data file it does not match
  std::ofstream(dir / "reference" / "reproduce_standin_emulator.json") << plan.dump(2);
  const CmdResult r = reproapp::tilth("reproduce --plan reference/reproduce_standin.json --path both --out out", dir);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("reproduce_standin_emulator.json"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out" / "lm" / "store")) << "the finite-difference path did not start";
}
