// The effect-part registry: scenario "effects" blocks are read generically (errors name the file,
// the field and the allowed values), and the built parts change exactly what they declare.
#include <gtest/gtest.h>

#include <string>

#include "small_scenario.hpp"
#include "tilth/solver/effect_parts.hpp"
#include "tilth/solver/scenario.hpp"
#include "tilth/solver/scenarios/soil_bin.hpp"
#include "tilth/solver/scenarios/static_scenario.hpp"
#include "tilth/solver/system.hpp"

using namespace tilth::solver;
using nlohmann::json;

namespace {
std::string error_of(const json& effects, const std::string& kind) {
  try {
    read_effect_blocks(effects, "s.json", kind);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(EffectParts, TheShippedPartsDeclareTheirParametersAndScenarios) {
  std::vector<std::string> names;
  for (const auto* t : effect_part_types()) names.push_back(t->name);
  EXPECT_EQ(names, (std::vector<std::string>{"damping_line", "rolling_resistance", "capillary", "tool_friction"}));
  const EffectPartType* roll = find_effect_part("rolling_resistance");
  ASSERT_NE(roll, nullptr);
  EXPECT_EQ(roll->parameter("mu_r").neutral, 0.0);
  EXPECT_EQ(roll->parameter("eta_r").neutral, 0.3);  // Ai et al.'s viscous ratio
  EXPECT_TRUE(find_effect_part("tool_friction")->can_act_in("soil_bin"));
  EXPECT_FALSE(find_effect_part("tool_friction")->can_act_in("shear_box"));
  EXPECT_EQ(effect_parts_acting_in("triaxial"), (std::vector<std::string>{"damping_line", "rolling_resistance", "capillary"}));
  EXPECT_EQ(find_effect_part("wind"), nullptr);
}

TEST(EffectParts, BadBlocksNameFileFieldAndAllowedValues) {
  const std::string unknown = error_of({{"wind", json::object()}}, "soil_bin");
  EXPECT_NE(unknown.find("s.json: effects.wind: unknown effect part; expected one of: damping_line, rolling_resistance, capillary, tool_friction"),
            std::string::npos) << unknown;
  const std::string tool = error_of({{"tool_friction", {{"mu_ratio", 0.5}}}}, "shear_box");
  EXPECT_NE(tool.find("s.json: effects.tool_friction: cannot act in a shear_box scenario (it acts in: soil_bin); parts that act "
                      "here: damping_line, rolling_resistance, capillary"), std::string::npos) << tool;
  const std::string param = error_of({{"rolling_resistance", {{"mu", 0.1}}}}, "soil_bin");
  EXPECT_NE(param.find("s.json: effects.rolling_resistance.mu: unknown parameter; expected one of: mu_r, eta_r"), std::string::npos) << param;
  const std::string bound = error_of({{"rolling_resistance", {{"mu_r", -0.1}}}}, "soil_bin");
  EXPECT_NE(bound.find("s.json: effects.rolling_resistance.mu_r: must be in [0, 1] - (got -0.1)"), std::string::npos) << bound;
  EXPECT_NE(error_of({{"capillary", {{"water", "wet"}}}}, "soil_bin").find("effects.capillary.water: expected a number"), std::string::npos);
  EXPECT_NE(error_of({{"capillary", 0.1}}, "soil_bin").find("effects.capillary: expected an object"), std::string::npos);
  EXPECT_NE(error_of(json::array(), "soil_bin").find("s.json: effects: expected an object"), std::string::npos);
}

TEST(EffectParts, BlocksReplaceDefaultsAndOffRemovesThem) {
  const EffectBlocks defaults{{"damping_line", {{"c0", 31.5}, {"c1", -13.6}}}};
  const EffectBlocks b = read_effect_blocks({{"damping_line", "off"}, {"capillary", {{"water", 0.1}}}}, "s.json", "soil_bin", defaults);
  EXPECT_FALSE(b.count("damping_line"));
  EXPECT_DOUBLE_EQ(effect_value(b, "capillary", "water"), 0.1);
  EXPECT_DOUBLE_EQ(effect_value(b, "capillary", "surface_tension"), 0.072);  // left out: the part's default
  const EffectBlocks c = read_effect_blocks({{"damping_line", {{"c1", -2.0}}}}, "s.json", "soil_bin", defaults);
  EXPECT_DOUBLE_EQ(effect_value(c, "damping_line", "c0"), 0.0) << "a block replaces the default block whole";
}

TEST(EffectParts, BuiltPartsChangeWhatTheyDeclareAndNothingWhenOff) {
  // Dashpot: c(v) = max(0, c0 + c1 v) of the damping line.
  const EffectSet damped({{"damping_line", {{"c0", 30.0}, {"c1", -10.0}}}}, "s.json", "soil_bin");
  EXPECT_DOUBLE_EQ(damped.dashpot(1.0), 20.0);
  EXPECT_DOUBLE_EQ(damped.dashpot(4.0), 0.0);
  // Tool material: mu_tool = mu_ratio * mu.
  ContactModel tool;
  tool.mu = 0.6;
  EffectSet({{"tool_friction", {{"mu_ratio", 0.5}}}}, "s.json", "soil_bin").set_tool_material(tool);
  EXPECT_DOUBLE_EQ(tool.mu, 0.3);
  // Ball-ball parts: one ContactPart per effect that is on, in registration order.
  System on;
  EffectSet({{"capillary", {{"water", 0.05}}}, {"rolling_resistance", {{"mu_r", 0.2}}}}, "s.json", "shear_box")
      .add_contact_parts(on, EffectSite{});
  ASSERT_EQ(on.parts().size(), 2u);
  EXPECT_EQ(on.parts()[0]->name(), "rolling_resistance");
  EXPECT_EQ(on.parts()[1]->name(), "capillary");
  System off;
  const EffectSet neutral({{"capillary", {}}, {"rolling_resistance", {}}, {"damping_line", {}}}, "s.json", "triaxial");
  neutral.add_contact_parts(off, EffectSite{});
  EXPECT_TRUE(off.parts().empty()) << "a part that is off adds nothing to the step loop";
  EXPECT_EQ(neutral.dashpot(1.0), 0.0);
}

TEST(EffectParts, StaticScenarioFilesTakeTheSameBlock) {
  const json base = {{"kind", "shear_box"}, {"normal_stress_Pa", 30e3}, {"fidelity", "reduced"}};
  json j = base;
  j["effects"] = {{"rolling_resistance", {{"mu_r", 0.25}}}};
  const StaticScenario sc = parse_static_scenario(j, "box.json");
  EXPECT_DOUBLE_EQ(effect_value(sc.shear_box.effects, "rolling_resistance", "mu_r"), 0.25);
  j["effects"] = {{"tool_friction", {{"mu_ratio", 2.0}}}};
  try {
    parse_static_scenario(j, "box.json");
    FAIL() << "a tool part in a shear box must be refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("box.json: effects.tool_friction: cannot act in a shear_box scenario"), std::string::npos) << e.what();
  }
}

TEST(EffectParts, GenericScenariosTakeTheBallBallParts) {
  json j = small_soilbin_json(1);
  j["effects"] = {{"rolling_resistance", {{"mu_r", 0.2}}}, {"capillary", {{"water", 0.05}}}};
  j["porosity"] = 0.38;
  const Scenario sc = parse_scenario(j, "generic.json");
  EXPECT_DOUBLE_EQ(effect_value(sc.effects, "rolling_resistance", "mu_r"), 0.2);
  EXPECT_DOUBLE_EQ(sc.porosity, 0.38);
  const System on = build_system(sc);
  ASSERT_EQ(on.parts().size(), 2u);
  EXPECT_EQ(on.parts()[0]->name(), "rolling_resistance");
  EXPECT_EQ(on.parts()[1]->name(), "capillary");
  EXPECT_TRUE(build_system(parse_scenario(small_soilbin_json(1), "plain.json")).parts().empty());
  // A generic scenario has no loading speed and no tool: those parts are refused by name.
  for (const char* part : {"damping_line", "tool_friction"}) {
    json bad = small_soilbin_json(1);
    bad["effects"] = {{part, json::object()}};
    try {
      parse_scenario(bad, "generic.json");
      ADD_FAILURE() << part << " must be refused in a generic scenario";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("generic.json: effects.") + part +
                                           ": cannot act in a generic scenario"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("parts that act here: rolling_resistance, capillary"), std::string::npos) << e.what();
    }
  }
}

TEST(EffectParts, ScenarioDefaultsComeFromTheParts) {
  // The paper's soil bin starts damped by its line (the damping part's soil-bin default); the
  // static tests and generic scenarios start with no part on.
  const EffectBlocks bin = default_effect_blocks("soil_bin");
  ASSERT_EQ(bin.size(), 1u);
  EXPECT_DOUBLE_EQ(effect_value(bin, "damping_line", "c0"), 31.5);
  EXPECT_DOUBLE_EQ(effect_value(bin, "damping_line", "c1"), -13.6);
  EXPECT_TRUE(default_effect_blocks("shear_box").empty());
  EXPECT_TRUE(default_effect_blocks("generic").empty());
  EXPECT_EQ(SoilBinSpec{}.effects, bin);
}
