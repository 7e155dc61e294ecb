// `tilth effects` lists each effect with its solver part, the part's parameters (units, valid
// range, default) and the scenarios it acts in; a scenario effect block that names a part unable to
// act there exits 2 naming file, field and the allowed parts, before anything runs.
#include <gtest/gtest.h>

#include <string>

#include <nlohmann/json.hpp>

#include "cli_support.hpp"

TEST(EffectsCli, ListsTheSolverPartOfEveryEffect) {
  const auto dir = cliapp::fresh_dir("effects_cli", "list");
  const cliapp::CmdResult text = cliapp::run_in("effects", dir);
  ASSERT_EQ(text.status, 0) << text.err;
  EXPECT_NE(text.out.find("DEM: solver part rolling_resistance (\"effects\": {\"rolling_resistance\": {...}}), acts in: soil_bin, "
                          "shear_box, triaxial"),
            std::string::npos) << text.out;
  EXPECT_NE(text.out.find("DEM: solver part tool_friction (\"effects\": {\"tool_friction\": {...}}), acts in: soil_bin\n"),
            std::string::npos) << text.out;
  // The damping line acts in the soil bin only, although its part could act in the static tests.
  EXPECT_NE(text.out.find("DEM: solver part damping_line (\"effects\": {\"damping_line\": {...}}), acts in: soil_bin\n"),
            std::string::npos) << text.out;
  const cliapp::CmdResult js = cliapp::run_in("effects --json", dir);
  ASSERT_EQ(js.status, 0) << js.err;
  const auto a = nlohmann::json::parse(js.out);
  ASSERT_EQ(a.size(), 4u);
  for (const auto& e : a) {
    ASSERT_TRUE(e.contains("solver_part")) << e.dump();
    EXPECT_FALSE(e.at("solver_part").at("parameters").empty());
  }
  EXPECT_EQ(a[2].at("solver_part").at("parameters").at("capillary_water"), "water");
}

TEST(EffectsCli, ToolPartInAShearBoxExitsTwoBeforeRunning) {
  const auto dir = cliapp::fresh_dir("effects_cli", "bad");
  cliapp::write_json(dir / "box.json", {{"kind", "shear_box"},
                                        {"normal_stress_Pa", 30e3},
                                        {"fidelity", "reduced"},
                                        {"effects", {{"tool_friction", {{"mu_ratio", 0.5}}}}}});
  const cliapp::CmdResult r = cliapp::run_in("simulate box.json", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("box.json: effects.tool_friction: cannot act in a shear_box scenario (it acts in: soil_bin); parts that "
                       "act here: damping_line, rolling_resistance, capillary"),
            std::string::npos) << r.err;
}
