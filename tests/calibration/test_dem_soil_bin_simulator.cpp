// dem.soil_bin through the simulator registry: NAMES.md parameters in, observables with standard
// errors out; the same request is bit-identical (common random numbers); a request differing only
// in cut-only parameters reuses the cached specimen, one changing mu settles a new one; bad input
// comes back as ok = false naming the field.
#include <filesystem>

#include <gtest/gtest.h>

#include "tilth/calibration/builtin_simulators.hpp"
#include "tilth/calibration/simulation.hpp"

using namespace tilth::calibration;

namespace {
std::size_t files_in(const std::string& dir) {
  std::size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) n += e.path().extension() == ".h5";
  return n;
}
SimulationRequest request(const std::string& cache) {
  SimulationRequest r;
  r.simulator = "dem.soil_bin";
  r.scenario = {{"fidelity", "reduced"}, {"speed_m_s", 2.1}, {"depth_m", 0.15}, {"kind", "soil_bin"},
                {"covariates", {{"speed_m_s", 2.1}}}, {"bin", {{"length", 0.8}, {"width", 0.4}, {"height", 0.35}}},
                {"cache_dir", cache}};
  r.parameters = {{"E_c", 0.55e6}, {"mu", 0.6}};
  r.seed = 3;
  return r;
}
}  // namespace

TEST(DemSoilBin, ObservablesCommonRandomNumbersAndSpecimenCache) {
  register_builtin_simulators();
  const std::string cache = ::testing::TempDir() + "/dem_soil_bin_cache";
  std::filesystem::remove_all(cache);
  const Simulator& sim = simulator("dem.soil_bin");
  const SimulationResult a = sim(request(cache), 1);
  ASSERT_TRUE(a.ok) << a.error;
  for (const char* k : {"draft_N", "vertical_N", "porosity", "coordination_number", "sliding_fraction"})
    ASSERT_TRUE(a.observables.count(k)) << k;
  EXPECT_GT(a.observables.at("draft_N").value, 0.0);
  EXPECT_GT(a.observables.at("draft_N").std_error, 0.0);
  EXPECT_GT(a.observables.at("porosity").value, 0.3);
  EXPECT_LT(a.observables.at("porosity").value, 0.7);
  EXPECT_FALSE(a.observables.count("bonds_broken_fraction"));  // no pb_* given: no bonds
  EXPECT_EQ(files_in(cache), 1u);
  const SimulationResult b = sim(request(cache), 1);  // from the cache, bit-identical
  EXPECT_EQ(a.observables.at("draft_N").value, b.observables.at("draft_N").value);
  // The settled surface is the specimen's (the same after a cut-only change below). The reduced bin
  // is grown full to 0.35 m; lifting the lid lets the packing swell, by less than a ball diameter
  // (r_max 31.8 mm), and settling does not sink it below 0.30 m.
  ASSERT_TRUE(a.observables.count("fill_height_m"));
  EXPECT_GT(a.observables.at("fill_height_m").value, 0.30);
  EXPECT_LT(a.observables.at("fill_height_m").value, 0.35 + 2 * 0.0318);
  // Cut-only parameters (damping line, tool friction) reuse the specimen and change the draft.
  SimulationRequest c = request(cache);
  c.parameters["tool_mu_ratio"] = 0.5;
  const SimulationResult rc = sim(c, 1);
  ASSERT_TRUE(rc.ok) << rc.error;
  EXPECT_EQ(files_in(cache), 1u);
  EXPECT_NE(rc.observables.at("draft_N").value, a.observables.at("draft_N").value);
  EXPECT_EQ(rc.observables.at("fill_height_m").value, a.observables.at("fill_height_m").value);
  // Bonds are installed on the cached packing too.
  SimulationRequest d = request(cache);
  d.parameters["pb_sigma"] = 2e4;
  d.parameters["pb_tau"] = 1e4;
  const SimulationResult rd = sim(d, 1);
  EXPECT_EQ(files_in(cache), 1u);
  ASSERT_TRUE(rd.observables.count("bonds_broken_fraction"));
  EXPECT_GT(rd.observables.at("bonds_broken_fraction").value, 0.0);
  EXPECT_LE(rd.observables.at("bonds_broken_fraction").value, 1.0);
  ASSERT_TRUE(rd.observables.count("bonds_broken_in_path_fraction"));
  ASSERT_TRUE(rd.observables.count("bonds_broken_outside_path_fraction"));
  EXPECT_GT(rd.observables.at("bonds_broken_in_path_fraction").value, rd.observables.at("bonds_broken_outside_path_fraction").value);
  // mu shapes the settled packing: a new specimen.
  SimulationRequest e = request(cache);
  e.parameters["mu"] = 0.3;
  (void)sim(e, 1);
  EXPECT_EQ(files_in(cache), 2u);
}

TEST(DemSoilBin, BadInputIsAFailedResultNamingTheField) {
  register_builtin_simulators();
  SimulationRequest r = request(::testing::TempDir() + "/dem_soil_bin_cache_bad");
  r.scenario["speed_m_s"] = 0.0;
  const SimulationResult res = simulator("dem.soil_bin")(r, 1);
  EXPECT_FALSE(res.ok);
  EXPECT_NE(res.error.find("speed_m_s"), std::string::npos) << res.error;
}
