// The tutorial "Adding a fifth effect" (docs/effects.md), built and checked: a loading-rate-dependent
// bond strength, written as the tutorial's two files (fifth_effect/rate_bond_strength_part.cpp,
// the solver part; fifth_effect/rate_bond_strength_effect.cpp, the calibration effect) and
// registered with their two calls; found by the unchanged diagnosis on analytic data generated
// with it, and acting in the DEM through the simulators' generic pass-through. Its planted DEM
// diagnosis is test_diag_planted_fifth_effect_dem.cpp.
#include <cmath>
#include <filesystem>
#include <memory>

#include <gtest/gtest.h>

#include "fifth_effect/fifth_effect.hpp"
#include "scratch_dir.hpp"
#include "test_diag_support.hpp"
#include "tilth/calibration/builtin_simulators.hpp"
#include "tilth/calibration/diagnosis/add_effect.hpp"
#include "tilth/calibration/diagnosis/diagnosis.hpp"
#include "tilth/calibration/effects/effect.hpp"
#include "tilth/solver/effect_parts.hpp"

using namespace tilth::calibration;

TEST(EffectsTutorial, FifthEffectIsRegisteredListedAndRankedFirst) {
  register_fifth_effect();
  ASSERT_TRUE(has_effect("rate_bond_strength"));
  EXPECT_EQ(effect_names().size(), 5u);
  EXPECT_EQ(find_effect("rate_bond_strength").parameter("bond_rate_beta").resolved_step_rule(), StepRule::Forward);
  // Neutral reproduces the model; on, it changes the draft.
  SimulationRequest r;
  r.simulator = "analytic.draft_effects";
  r.scenario = {{"speed_m_s", 2.0}, {"depth_m", 0.2}};
  r.parameters = diagtest::soil();
  const double off = run_analytic_draft_effects(r, 1).observables.at("draft_N").value;
  r.parameters["bond_rate_beta"] = 0.0;
  EXPECT_EQ(run_analytic_draft_effects(r, 1).observables.at("draft_N").value, off);
  r.parameters["bond_rate_beta"] = 0.3;
  EXPECT_GT(run_analytic_draft_effects(r, 1).observables.at("draft_N").value, off);

  const auto dir = diagtest::temp_dir("tutorial");
  auto truth = diagtest::soil();
  truth["bond_rate_beta"] = 0.3;
  const auto data = diagtest::write_draft_data(dir, truth, 2025);
  auto exec = diagtest::executor();
  const auto f = diagtest::fit_job(diagtest::write_job(dir, data, {"gamma_kg_m3"}), *exec);
  const Diagnosis d = diagnose(f.job, f.fit, *exec);
  std::cout << diagnosis_summary_text(d);
  EXPECT_EQ(d.candidates.front().effect, "rate_bond_strength");
  EXPECT_TRUE(d.candidates.front().significant);
  EXPECT_LT(d.candidates.front().test.p_value, 0.01);
  const AddEffectResult a = add_effect(f.job, f.fit, "rate_bond_strength", *exec);
  EXPECT_LE(a.after.rms, 1.5);
  EXPECT_GT(a.drop_ratio, 0.5);
  EXPECT_LT(a.drop_ratio, 2.0);
}

// The same effect in the DEM, with no change to any simulator: dem.soil_bin passes bond_rate_beta
// to the solver part, which scales the bond strengths at the tool speed. Independent expectation:
// beta at speed v is exactly the baseline with pb_sigma and pb_tau multiplied by
// 1 + beta ln(1 + v / 1 m/s), bit for bit; and stronger bonds break less.
TEST(EffectsTutorial, FifthEffectActsInTheDemThroughTheGenericPassThrough) {
  register_fifth_effect();
  register_builtin_simulators();
  const auto cache = tilth::testing_support::scratch_dir("tutorial_dem");
  const double v = 2.1, beta = 0.5;
  auto request = [&](double sigma, double tau, double b) {
    SimulationRequest r;
    r.simulator = "dem.soil_bin";
    r.scenario = {{"fidelity", "reduced"}, {"speed_m_s", v}, {"depth_m", 0.25}, {"cache_dir", cache.string()}};
    r.parameters = {{"pb_sigma", sigma}, {"pb_tau", tau}};
    if (b > 0.0) r.parameters["bond_rate_beta"] = b;
    return simulator("dem.soil_bin")(r, 1);
  };
  const double gain = 1.0 + beta * std::log1p(v / 1.0);
  const SimulationResult base = request(2e4, 1e4, 0.0);
  const SimulationResult rate = request(2e4, 1e4, beta);
  const SimulationResult scaled = request(2e4 * gain, 1e4 * gain, 0.0);
  ASSERT_TRUE(base.ok && rate.ok && scaled.ok) << base.error << rate.error << scaled.error;
  EXPECT_EQ(rate.observables.at("draft_N").value, scaled.observables.at("draft_N").value);
  EXPECT_EQ(rate.series.at("draft_N"), scaled.series.at("draft_N"));
  EXPECT_EQ(rate.observables.at("bonds_broken_fraction").value, scaled.observables.at("bonds_broken_fraction").value);
  EXPECT_LT(rate.observables.at("bonds_broken_fraction").value, base.observables.at("bonds_broken_fraction").value);
  // Outside the part's bounds: an error naming our parameter and the part's field, before any run.
  SimulationRequest bad;
  bad.simulator = "dem.soil_bin";
  bad.scenario = {{"fidelity", "reduced"}, {"cache_dir", cache.string()}};
  bad.parameters = {{"bond_rate_beta", 3.0}};
  const SimulationResult e = simulator("dem.soil_bin")(bad, 1);
  EXPECT_FALSE(e.ok);
  EXPECT_NE(e.error.find("bond_rate_beta (solver effects.rate_bond_strength.beta): must be in [0, 2]"), std::string::npos) << e.error;
}
