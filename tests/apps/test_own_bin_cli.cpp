// The user's own bin (experiments_data/examples/own_bin): the shipped data set and job validate;
// a job that starts the tool inside the packing is named by `tilth validate` (file, field, what
// was expected; exit 1) and refused by `tilth fit` before any run (exit 2).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "cli_support.hpp"

namespace fs = std::filesystem;

namespace {
const fs::path kOwnBin = fs::path("experiments_data") / "examples" / "own_bin";
// A scratch directory holding the example under its repository path, to run tilth from: the data
// set's mesh path is relative to the working directory (and run_in writes err.txt there).
fs::path example_copy(const std::string& name) {
  const fs::path dir = cliapp::fresh_dir("own_bin", name);
  fs::create_directories(dir / kOwnBin);
  for (const char* f : {"blade.stl", "own_bin_liggghts.json", "job_own_bin.json"})
    fs::copy_file(fs::path(TILTH_SOURCE_DIR) / kOwnBin / f, dir / kOwnBin / f);
  return dir;
}
}  // namespace

TEST(OwnBinCli, ShippedExampleValidates) {
  const fs::path dir = example_copy("validates");
  const auto r = cliapp::run_in("validate " + (kOwnBin / "own_bin_liggghts.json").string() + " " + (kOwnBin / "job_own_bin.json").string(), dir);
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("job_own_bin.json: ok (job)"), std::string::npos) << r.out;
}

TEST(OwnBinCli, ABadPoseIsNamedBeforeAnyRun) {
  const fs::path dir = example_copy("bad_pose");
  const fs::path job = dir / "job.json";
  std::ofstream(job) << R"({"simulator": "dem.soil_bin", "datasets": [{"file": ")" << (dir / kOwnBin / "own_bin_liggghts.json").string()
                     << R"(", "scenario": {"tool": {"mesh_file": "experiments_data/examples/own_bin/blade.stl", "x_start": 0.2, "y": 0.25}}}],
                          "parameters": {"mu": {"bounds": [0.2, 1.2], "start": 0.5}, "kn": 17300}})";
  const auto v = cliapp::run_in("validate " + job.string(), dir);
  EXPECT_EQ(v.status, 1) << v.out << v.err;
  EXPECT_NE(v.err.find(job.string() + ": datasets[0].scenario.tool.x_start: the tool's front starts 0.200000 m inside the packing "
                                      "(its face is x = 0); expected x_start <= 0"),
            std::string::npos)
      << v.err;
  const fs::path out = dir / "fit";
  const auto f = cliapp::run_in("fit " + job.string() + " --out " + out.string() + " --quiet", dir);
  EXPECT_EQ(f.status, 2) << f.out << f.err;
  EXPECT_NE(f.err.find("datasets[0].scenario.tool.x_start"), std::string::npos) << f.err;
  EXPECT_FALSE(fs::exists(out));  // refused before the output directory is made
}
