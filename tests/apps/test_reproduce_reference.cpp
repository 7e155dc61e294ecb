// The committed reference data are exactly what the committed commands produce: the regeneration
// script is run into a scratch directory and every file compared byte for byte, and each committed
// plan's checksums match the committed files. Covered sets: the stand-ins, the reduced-fidelity
// DEM sets and the planted-effect DEM sets of experiments_data/planted (about 65 s of DEM); the paper-fidelity sets (minutes) are checked by their plan
// checksums only. DEM files are bit-exact for the same build flags and CPU family (synthesize pins
// one thread per simulation, so the core count does not matter).
#include <gtest/gtest.h>

#include "test_reproduce_support.hpp"
#include "tilth/calibration/reproduce/plan.hpp"

using namespace reproapp;

namespace {

struct Set {
  std::string name, folder;
  std::vector<std::string> files;
};
const std::vector<Set> kSets = {
    {"standin", "reference", {"standin_shear_box", "standin_triaxial", "standin_soil_bin"}},
    {"reduced", "reference", {"shear_box_reduced", "triaxial_reduced", "soil_bin_reduced"}},
    {"planted", "planted",
     {"planted_rolling_soil_bin", "planted_rolling_shear_box", "planted_capillary_soil_bin", "planted_capillary_shear_box",
      "planted_rolling_strong_soil_bin", "planted_rolling_strong_shear_box"}},
};

TEST(ReproduceReference, RegeneratedFilesAreByteIdenticalToTheCommittedOnes) {
  const auto dir = temp_dir("regen");
  std::string sets;
  for (const auto& set : kSets) sets += " " + set.name;
  const CmdResult r = shell("'" + source("scripts/regenerate_reference.sh").string() + "' --tilth '" + std::string(TILTH_BINARY) +
                          "' --into '" + dir.string() + "'" + sets,
                      dir);
  ASSERT_EQ(r.status, 0) << r.output;
  for (const auto& set : kSets)
    for (const auto& f : set.files) {
      const auto committed = source("experiments_data/" + set.folder + "/" + f + ".json");
      const auto regenerated = dir / "experiments_data" / set.folder / (f + ".json");
      ASSERT_TRUE(fs::exists(committed)) << committed;
      ASSERT_TRUE(fs::exists(regenerated)) << regenerated;
      EXPECT_EQ(slurp(committed), slurp(regenerated)) << f;
    }
  fs::remove_all(dir);
}

TEST(ReproduceReference, CommittedPlansMatchTheirDataFiles) {
  for (const auto& entry : fs::directory_iterator(source("experiments_data/reference"))) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("reproduce_", 0) != 0 || entry.path().extension() != ".json") continue;
    const auto plan = tilth::calibration::load_plan(entry.path().string());
    bool all_present = true;
    for (const auto& d : plan.datasets) all_present = all_present && fs::exists(d.file);
    if (!all_present) continue;  // a plan whose data are not generated yet (DEM sets) is not runnable
    EXPECT_NO_THROW(tilth::calibration::verify_plan_files(plan)) << name;
  }
}

}  // namespace
