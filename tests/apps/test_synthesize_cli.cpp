// `tilth synthesize`: deterministic (same spec → byte-identical file), a complete synthetic
// provenance block, a valid data set, and bad specs named by file and field.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "scratch_dir.hpp"
#include "test_reproduce_support.hpp"
#include "tilth/calibration/data/dataset.hpp"

namespace fs = std::filesystem;

namespace {

using reproapp::CmdResult;
using reproapp::slurp;
CmdResult run(const std::string& args, const fs::path& cwd) { return reproapp::tilth(args, cwd); }
fs::path temp_dir(const std::string& name) { return tilth::testing_support::scratch_dir("synth_" + name); }

TEST(SynthesizeCli, SameSpecGivesByteIdenticalFileWithSyntheticProvenance) {
  const auto dir = temp_dir("det");
  const fs::path spec = fs::path(TILTH_SOURCE_DIR) / "experiments_data/reference/specs/standin_soil_bin.json";
  fs::copy_file(spec, dir / "spec.json");
  const CmdResult a = run("synthesize spec.json --out a.json --quiet", dir);
  ASSERT_EQ(a.status, 0) << a.output;
  fs::rename(dir / "a.json", dir / "first.json");
  const CmdResult b = run("synthesize spec.json --out a.json --quiet --threads 1", dir);
  ASSERT_EQ(b.status, 0) << b.output;
  const auto j1 = nlohmann::json::parse(slurp(dir / "first.json"));
  const auto j2 = nlohmann::json::parse(slurp(dir / "a.json"));
  // Everything but the recorded command line (which names --threads) is identical.
  auto strip = [](nlohmann::json j) {
    j["provenance"].erase("command");
    return j.dump();
  };
  EXPECT_EQ(strip(j1), strip(j2));
  const CmdResult c = run("synthesize spec.json --out a.json --quiet", dir);
  ASSERT_EQ(c.status, 0) << c.output;
  EXPECT_EQ(slurp(dir / "first.json"), slurp(dir / "a.json"));  // the same command: the same bytes

  const auto& prov = j1["provenance"];
  EXPECT_EQ(prov["type"], "synthetic");
  EXPECT_EQ(prov["command"], "tilth synthesize spec.json --out a.json --quiet");
  EXPECT_EQ(prov["seed"], 103);
  EXPECT_DOUBLE_EQ(prov["noise"].get<double>(), 0.02);
  EXPECT_DOUBLE_EQ(prov["parameters"]["damping_c0"].get<double>(), 31.5);
  EXPECT_TRUE(prov["spec"].is_object());
  EXPECT_TRUE(prov["solver_version"].is_string());
  EXPECT_EQ(slurp(dir / "first.json").find("timestamp"), std::string::npos);

  // A valid data set (docs/datasets.md); values scattered around the model by ~2%.
  const auto d = tilth::calibration::load_dataset((dir / "first.json").string());
  ASSERT_EQ(d.points.size(), 6u);
  for (const auto& p : d.points) {
    EXPECT_EQ(p.observable, "draft_N");
    EXPECT_NEAR(p.sigma / p.value, 0.02, 0.004);
  }
}

TEST(SynthesizeCli, DifferentNoiseSeedChangesValuesNotModel) {
  const auto dir = temp_dir("seed");
  const fs::path spec = fs::path(TILTH_SOURCE_DIR) / "experiments_data/reference/specs/standin_shear_box.json";
  auto j = nlohmann::json::parse(slurp(spec));
  std::ofstream(dir / "s1.json") << j.dump();
  j["seed"] = 999;
  std::ofstream(dir / "s2.json") << j.dump();
  ASSERT_EQ(run("synthesize s1.json --out d1.json --quiet", dir).status, 0);
  ASSERT_EQ(run("synthesize s2.json --out d2.json --quiet", dir).status, 0);
  const auto d1 = tilth::calibration::load_dataset((dir / "d1.json").string());
  const auto d2 = tilth::calibration::load_dataset((dir / "d2.json").string());
  ASSERT_EQ(d1.points.size(), d2.points.size());
  int differ = 0;
  for (std::size_t i = 0; i < d1.points.size(); ++i) {
    differ += d1.points[i].value != d2.points[i].value;
    // Both scatter around the same model value: within 5σ of each other.
    EXPECT_NEAR(d1.points[i].value, d2.points[i].value, 5 * d1.points[i].sigma);
  }
  EXPECT_EQ(differ, static_cast<int>(d1.points.size()));
}

TEST(SynthesizeCli, BadSpecIsNamedByFileAndField) {
  const auto dir = temp_dir("bad");
  nlohmann::json j = {{"format", "tilth.synthesis_spec/1"},
                      {"kind", "soil_bin"},
                      {"simulator", "no.such_simulator"},
                      {"parameters", {{"E_c", 5e5}, {"not_a_parameter", 1.0}}},
                      {"points", {{{"covariates", {{"speed_m_s", 1.0}}}, {"observables", {"draft_N"}}}}},
                      {"noise", {{"relative", -0.1}}},
                      {"seed", 1}};
  std::ofstream(dir / "bad.json") << j.dump();
  const CmdResult r = run("synthesize bad.json --out out.json", dir);
  EXPECT_EQ(r.status, 2) << r.output;
  for (const char* s : {"bad.json", "simulator", "no.such_simulator", "parameters.not_a_parameter", "noise.relative"})
    EXPECT_NE(r.output.find(s), std::string::npos) << s << "\n" << r.output;
  EXPECT_FALSE(fs::exists(dir / "out.json"));
  // Zero noise would state σ = 0: refused.
  j = nlohmann::json::parse(slurp(fs::path(TILTH_SOURCE_DIR) / "experiments_data/reference/specs/standin_shear_box.json"));
  j["noise"] = {{"relative", 0.0}};
  std::ofstream(dir / "zero.json") << j.dump();
  const CmdResult z = run("synthesize zero.json --out out.json", dir);
  EXPECT_EQ(z.status, 2) << z.output;
  EXPECT_NE(z.output.find("sigma = 0"), std::string::npos) << z.output;
}

}  // namespace
