// `tilth reproduce` end to end on the committed stand-in plan and data: report files, a store that
// refuses reuse without --resume and answers everything with it, and data-file faults named.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "test_reproduce_support.hpp"

// reproapp::tilth is spelt out below: scratch_dir.hpp brings in namespace tilth, which a bare
// `tilth(...)` would be ambiguous with.
using namespace reproapp;

namespace {

// A scratch copy of experiments_data/{paper,reference} so the tests may damage files.
fs::path scratch(const std::string& name) {
  const auto dir = temp_dir(name);
  fs::copy(source("experiments_data/paper"), dir / "paper", fs::copy_options::recursive);
  fs::create_directories(dir / "reference");
  for (const char* f : {"reproduce_standin.json", "standin_shear_box.json", "standin_triaxial.json", "standin_soil_bin.json"})
    fs::copy_file(source("experiments_data/reference/") / f, dir / "reference" / f);
  return dir;
}

TEST(ReproduceCli, RunsWritesReportAndResumesFromItsStore) {
  const auto dir = scratch("run");
  const CmdResult a = reproapp::tilth("reproduce --plan reference/reproduce_standin.json --out out --quiet", dir);
  ASSERT_EQ(a.status, 0) << a.output;
  EXPECT_TRUE(a.output.empty()) << a.output;  // quiet
  for (const char* f : {"out/report.json", "out/report.md", "out/report.html", "out/store/runs"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  const auto report = nlohmann::json::parse(slurp(dir / "out/report.json"));
  EXPECT_EQ(report["effect_added"], "damping_line");
  const std::string md = slurp(dir / "out/report.md");
  EXPECT_NE(md.find("Fitted values beside the paper's"), std::string::npos);
  EXPECT_NE(md.find("Draft per speed, before and after"), std::string::npos);

  // The same output directory again: refused without --resume...
  const CmdResult b = reproapp::tilth("reproduce --plan reference/reproduce_standin.json --out out --quiet", dir);
  EXPECT_EQ(b.status, 2) << b.output;
  EXPECT_NE(b.output.find("--resume"), std::string::npos) << b.output;
  // ...and with it, every run comes from the store and the values are the same.
  const CmdResult c =
      reproapp::tilth("reproduce --plan reference/reproduce_standin.json --out out --quiet --resume", dir);
  ASSERT_EQ(c.status, 0) << c.output;
  const auto again = nlohmann::json::parse(slurp(dir / "out/report.json"));
  EXPECT_EQ(again["timing"]["simulations"], 0);
  EXPECT_GT(again["timing"]["cache_hits"].get<int>(), 0);
  EXPECT_EQ(again["parameters"], report["parameters"]);

  // Without --quiet the run ends on the report's path and its one-screen summary, in plain text:
  // the verdict and the error before and after the added effect, with the report's numbers.
  const CmdResult d = reproapp::tilth("reproduce --plan reference/reproduce_standin.json --out out --resume", dir);
  ASSERT_EQ(d.status, 0) << d.output;
  EXPECT_NE(d.output.find("Summary (out/report.html):"), std::string::npos) << d.output;
  EXPECT_NE(d.output.find("verdict"), std::string::npos) << d.output;
  EXPECT_NE(d.output.find("with damping_line"), std::string::npos) << d.output;
  EXPECT_EQ(d.output.find("**"), std::string::npos) << d.output;
  char rms[64];
  std::snprintf(rms, sizeof rms, "%.3g", report["before_after"]["rms_after"].get<double>());
  EXPECT_NE(d.output.find(rms), std::string::npos) << rms << "\n" << d.output;
}

TEST(ReproduceCli, MissingAndModifiedDataFilesAreNamed) {
  const auto dir = scratch("faults");
  fs::rename(dir / "reference/standin_shear_box.json", dir / "reference/moved.json");
  const CmdResult a = reproapp::tilth("reproduce --plan reference/reproduce_standin.json --out out --quiet", dir);
  EXPECT_EQ(a.status, 2) << a.output;
  EXPECT_NE(a.output.find("standin_shear_box.json"), std::string::npos) << a.output;
  EXPECT_NE(a.output.find("missing"), std::string::npos) << a.output;
  EXPECT_FALSE(fs::exists(dir / "out/store")) << "no store may be opened before the data are checked";

  fs::rename(dir / "reference/moved.json", dir / "reference/standin_shear_box.json");
  std::string text = slurp(dir / "reference/standin_triaxial.json");
  text.replace(text.find("\"value\": "), 9, "\"value\":  ");  // same JSON, modified file
  std::ofstream(dir / "reference/standin_triaxial.json", std::ios::binary) << text;
  const CmdResult b = reproapp::tilth("reproduce --plan reference/reproduce_standin.json --out out --quiet", dir);
  EXPECT_EQ(b.status, 2) << b.output;
  EXPECT_NE(b.output.find("standin_triaxial.json"), std::string::npos) << b.output;
  EXPECT_NE(b.output.find("modified"), std::string::npos) << b.output;

  const CmdResult c = reproapp::tilth("reproduce --plan reference/no_such_plan.json --out out", dir);
  EXPECT_EQ(c.status, 2) << c.output;
  EXPECT_NE(c.output.find("no_such_plan.json"), std::string::npos) << c.output;
}

}  // namespace
