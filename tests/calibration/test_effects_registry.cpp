// The effects registry: the four built-in effects with the names of NAMES.md, nesting (neutral =
// the model without the effect), step rules, validation of bad declarations, parameter lookup.
#include <gtest/gtest.h>

#include "tilth/calibration/effects/analytic_surrogate.hpp"
#include "tilth/calibration/effects/effect.hpp"

using namespace tilth::calibration;

TEST(EffectsRegistry, BuiltinsCarryTheProjectNames) {
  register_builtin_effects();
  register_builtin_effects();  // idempotent
  const std::vector<std::string> want = {"damping_line", "rolling_resistance", "capillary", "tool_friction"};
  ASSERT_GE(effect_names().size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_EQ(effect_names()[i], want[i]);
  const Effect& d = find_effect("damping_line");
  EXPECT_EQ(d.parameter("damping_c0").unit, "Ns/m");
  EXPECT_EQ(d.parameter("damping_c1").unit, "Ns^2/m");
  EXPECT_EQ(find_effect("rolling_resistance").parameter("rolling_mu_r").neutral, 0.0);
  EXPECT_EQ(find_effect("capillary").parameter("capillary_water").neutral, 0.0);
  EXPECT_EQ(find_effect("capillary").constants.at("capillary_surface_tension"), 0.072);
  EXPECT_EQ(find_effect("tool_friction").parameter("tool_mu_ratio").neutral, 1.0);
  for (const auto& e : registered_effects()) {
    EXPECT_FALSE(e.citation.empty()) << e.name;
    EXPECT_FALSE(e.covariates.empty()) << e.name;
    EXPECT_TRUE(static_cast<bool>(e.analytic_surrogate)) << e.name;
  }
}

TEST(EffectsRegistry, StepRulesFollowTheBounds) {
  register_builtin_effects();
  // c0 = 0 on its lower bound: forward. c1 = 0 is interior but the clamp has a kink there: forward.
  EXPECT_EQ(find_effect("damping_line").parameter("damping_c0").resolved_step_rule(), StepRule::Forward);
  EXPECT_EQ(find_effect("damping_line").parameter("damping_c1").resolved_step_rule(), StepRule::Forward);
  EXPECT_EQ(find_effect("tool_friction").parameter("tool_mu_ratio").resolved_step_rule(), StepRule::BackwardFirst);
  EXPECT_EQ(find_effect("capillary").parameter("capillary_water").resolved_step_rule(), StepRule::Forward);
}

TEST(EffectsRegistry, ParameterLookupDefaultsToNeutral) {
  register_builtin_effects();
  std::map<std::string, double> p = {{"damping_c0", 12.0}};
  EXPECT_EQ(effect_parameter(p, "damping_c0"), 12.0);
  EXPECT_EQ(effect_parameter(p, "damping_c1"), 0.0);
  EXPECT_EQ(effect_parameter(p, "tool_mu_ratio"), 1.0);
  EXPECT_EQ(effect_constant(p, "capillary", "capillary_surface_tension"), 0.072);
  EXPECT_TRUE(effect_active(p, "damping_line"));
  EXPECT_FALSE(effect_active(p, "tool_friction"));
  p["tool_mu_ratio"] = 1.0;
  EXPECT_FALSE(effect_active(p, "tool_friction"));  // present at neutral = off
  EXPECT_THROW(effect_parameter(p, "no_such_parameter"), std::invalid_argument);
  EXPECT_THROW(find_effect("no_such_effect"), std::invalid_argument);
  EXPECT_EQ(effect_owning("rolling_mu_r")->name, "rolling_resistance");
}

TEST(EffectsRegistry, BadDeclarationsAreRejectedWithTheField) {
  register_builtin_effects();
  auto message = [](Effect e) {
    try {
      register_effect(std::move(e));
    } catch (const std::invalid_argument& ex) {
      return std::string(ex.what());
    }
    return std::string();
  };
  Effect e;
  e.name = "bad_effect";
  e.citation = "test";
  EffectParameter p;
  p.name = "bad_k";
  p.lower = 1.0;
  p.upper = 0.0;
  e.parameters = {p};
  EXPECT_NE(message(e).find("expected lower < upper"), std::string::npos);
  e.parameters[0].lower = 0.0;
  e.parameters[0].upper = 1.0;
  e.parameters[0].neutral = 2.0;
  EXPECT_NE(message(e).find("neutral value must lie within"), std::string::npos);
  e.parameters[0].neutral = 0.0;
  e.parameters[0].step_rule = StepRule::Central;
  EXPECT_NE(message(e).find("central step needs the neutral value inside"), std::string::npos);
  e.parameters[0].step_rule = StepRule::Auto;
  e.parameters[0].name = "damping_c0";
  EXPECT_NE(message(e).find("already belongs to effect 'damping_line'"), std::string::npos);
  Effect dup = find_effect("capillary");
  EXPECT_NE(message(dup).find("already registered"), std::string::npos);
  EXPECT_FALSE(has_effect("bad_effect"));
}

TEST(EffectsRegistry, SurrogatesAreNestedAndActAsStated) {
  register_effect_simulators();
  SimulationRequest r;
  r.simulator = "analytic.draft_effects";
  r.scenario = {{"speed_m_s", 1.0}, {"depth_m", 0.25}, {"tool_width_m", 0.228}, {"rake_deg", 25.0}};
  r.parameters = {{"phi_deg", 32.0}, {"delta_deg", 20.0}, {"cohesion_Pa", 3000.0}, {"gamma_kg_m3", 1700.0}};
  auto draft = [&](const std::map<std::string, double>& extra) {
    SimulationRequest q = r;
    for (const auto& [k, v] : extra) q.parameters[k] = v;
    const auto res = run_analytic_draft_effects(q, 1);
    EXPECT_TRUE(res.ok) << res.error;
    return res.observables.at("draft_N").value;
  };
  const double base = draft({});
  // Neutral values reproduce the model exactly.
  EXPECT_EQ(draft(find_effect("damping_line").neutral_parameters()), base);
  EXPECT_EQ(draft({{"tool_mu_ratio", 1.0}, {"rolling_mu_r", 0.0}, {"capillary_water", 0.0}}), base);
  // Damping adds exactly c·v·0.05·d·w/(π r²) with r = 11.5 mm.
  const double c = 20.0;
  const double expect = c * 1.0 * 0.05 * 0.25 * 0.228 / (3.14159265358979323846 * 0.0115 * 0.0115);
  EXPECT_NEAR(draft({{"damping_c0", c}}) - base, expect, 1e-9 * base);
  // The clamp: a negative line adds nothing.
  EXPECT_EQ(draft({{"damping_c0", 0.0}, {"damping_c1", -5.0}}), base);
  // Each effect raises the draft.
  EXPECT_GT(draft({{"rolling_mu_r", 0.1}}), base);
  EXPECT_GT(draft({{"capillary_water", 0.1}}), base);
  EXPECT_GT(draft({{"tool_mu_ratio", 1.5}}), base);
}
