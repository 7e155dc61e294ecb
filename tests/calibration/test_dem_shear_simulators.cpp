// dem.shear_box and dem.triaxial through the simulator registry: NAMES.md parameters and
// covariates in, named observables with standard errors out; common random numbers (same seed →
// identical result); parameter changes move the observables; bad names are reported, not thrown.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iostream>

#include "scratch_dir.hpp"
#include "tilth/calibration/builtin_simulators.hpp"
#include "tilth/calibration/simulation.hpp"

using namespace tilth::calibration;

namespace {

std::string cache() {
  static const std::string d = tilth::testing_support::scratch_path("dem_sim").string();
  return d;
}

SimulationRequest shear(double sigma, std::map<std::string, double> p) {
  SimulationRequest r;
  r.simulator = "dem.shear_box";
  r.scenario = {{"normal_stress_Pa", sigma}, {"fidelity", "reduced"}, {"cache_dir", cache()}};
  r.parameters = std::move(p);
  r.seed = 5;
  return r;
}

}  // namespace

TEST(DemShearSimulators, ShearBoxObservablesAndCommonRandomNumbers) {
  register_builtin_simulators();
  const std::map<std::string, double> paper{{"E_c", 2.2e6}, {"mu", 0.6}, {"pb_sigma", 2e4}, {"pb_tau", 1e4}, {"pb_lambda", 0.5}};
  const SimulationResult a = simulator("dem.shear_box")(shear(30e3, paper), 1);
  ASSERT_TRUE(a.ok) << a.error;
  ASSERT_TRUE(a.observables.count("peak_shear_Pa"));
  ASSERT_TRUE(a.observables.count("residual_shear_Pa"));
  EXPECT_GT(a.observables.at("peak_shear_Pa").value, 0.0);
  EXPECT_GT(a.observables.at("peak_shear_Pa").std_error, 0.0);
  EXPECT_FALSE(a.series.at("shear_stress_Pa").empty());
  const SimulationResult again = simulator("dem.shear_box")(shear(30e3, paper), 1);
  ASSERT_TRUE(again.ok);
  EXPECT_EQ(again.observables.at("peak_shear_Pa").value, a.observables.at("peak_shear_Pa").value) << "same seed, same result";
  // Lower friction: a clearly lower peak on the same packing (common random numbers).
  auto low = paper;
  low["mu"] = 0.2;
  const SimulationResult b = simulator("dem.shear_box")(shear(30e3, low), 1);
  ASSERT_TRUE(b.ok) << b.error;
  EXPECT_LT(b.observables.at("peak_shear_Pa").value, 0.9 * a.observables.at("peak_shear_Pa").value);
}

// The registry's ball-ball effects act in the shear box as in the soil bin. Rolling resistance
// blocks the rolling that lets a dense packing dilate past its neighbours, so the peak rises
// (Iwashita & Oda 1998; Ai et al. 2011 report the peak friction angle rising with mu_r). There is
// no tool in a shear box: tool_mu_ratio changes nothing.
TEST(DemShearSimulators, RollingResistanceRaisesThePeakAndToolFrictionHasNothingToActOn) {
  register_builtin_simulators();
  const std::map<std::string, double> base{{"E_c", 2.2e6}, {"mu", 0.6}, {"pb_sigma", 2e4}, {"pb_tau", 1e4}, {"pb_lambda", 0.5}};
  const SimulationResult a = simulator("dem.shear_box")(shear(30e3, base), 1);
  ASSERT_TRUE(a.ok) << a.error;
  auto rolling = base;
  rolling["rolling_mu_r"] = 0.3;
  const SimulationResult b = simulator("dem.shear_box")(shear(30e3, rolling), 1);
  ASSERT_TRUE(b.ok) << b.error;
  std::cout << "peak " << a.observables.at("peak_shear_Pa").value << " Pa, with mu_r 0.3: " << b.observables.at("peak_shear_Pa").value
            << " Pa\n";
  EXPECT_GT(b.observables.at("peak_shear_Pa").value, 1.05 * a.observables.at("peak_shear_Pa").value);
  auto tool = base;
  tool["tool_mu_ratio"] = 1.5;
  const SimulationResult c = simulator("dem.shear_box")(shear(30e3, tool), 1);
  ASSERT_TRUE(c.ok) << c.error;
  EXPECT_EQ(c.observables.at("peak_shear_Pa").value, a.observables.at("peak_shear_Pa").value);
}

TEST(DemShearSimulators, BadRequestsAreReportedWithTheName) {
  register_builtin_simulators();
  SimulationResult r = simulator("dem.shear_box")(shear(30e3, {{"pb_strength", 1.0}}), 1);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("pb_strength"), std::string::npos) << r.error;
  r = simulator("dem.shear_box")(shear(30e3, {{"rolling_mu_r", -0.2}}), 1);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("rolling_mu_r"), std::string::npos) << r.error;
  SimulationRequest t;
  t.simulator = "dem.triaxial";
  t.scenario = {{"fidelity", "reduced"}};
  r = simulator("dem.triaxial")(t, 1);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("confining_Pa"), std::string::npos) << r.error;
  r = simulator("dem.shear_box")(shear(30e3, {{"pb_tau", -3.0}}), 1);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("pb_tau"), std::string::npos) << r.error;
  std::filesystem::remove_all(cache());
}
