// The tutorial "Adding a fifth effect" (docs/effects.md), built and checked: a loading-rate-dependent bond
// strength, declared in one function with its analytic surrogate, registered with one call, and
// found by the unchanged diagnosis on data generated with it.
#include <cmath>

#include <gtest/gtest.h>

#include "test_diag_support.hpp"
#include "tilth/calibration/diagnosis/add_effect.hpp"
#include "tilth/calibration/diagnosis/diagnosis.hpp"
#include "tilth/calibration/effects/effect.hpp"

// ---- tutorial code (docs/effects.md, "Adding a fifth effect") -------------------------------
namespace tilth::calibration {

// Bonds (and the cohesion they give the soil) are stronger when loaded faster: logarithmic rate
// strengthening, σ̄(ε̇) = σ̄ (1 + β ln(1 + ε̇/ε̇_ref)), as in rate-and-state friction (Dieterich 1979)
// and rate-dependent cemented sands. In the soil bin the loading rate scales with tool speed.
void register_rate_bond_strength_effect() {
  Effect e;
  e.name = "rate_bond_strength";
  e.description = "parallel-bond strengths grow with loading rate: x (1 + beta ln(1 + v / 1 m/s))";
  e.citation = "Dieterich (1979), J. Geophys. Res. 84:2161 (logarithmic rate strengthening)";
  EffectParameter beta;
  beta.name = "bond_rate_beta";
  beta.unit = "-";
  beta.lower = 0.0;
  beta.upper = 1.0;
  beta.neutral = 0.0;  // β = 0: rate-independent bonds, the model without the effect
  beta.fd_step = 0.02;
  beta.meaning = "strength gain per e-fold of loading rate";
  e.parameters = {beta};
  e.covariates = {"speed_m_s", "depth_m"};
  // Analytic surrogate (fast tests only): the soil's cohesion follows the bond strength.
  e.analytic_surrogate = [](SurrogateContext& ctx) {
    const double b = effect_parameter(ctx.request, "bond_rate_beta");
    ctx.base["cohesion_Pa"] *= 1.0 + b * std::log1p(ctx.speed_m_s / 1.0);
  };
  register_effect(std::move(e));
}

}  // namespace tilth::calibration
// ---- end of tutorial code ---------------------------------------------------------------------

using namespace tilth::calibration;

TEST(EffectsTutorial, FifthEffectIsRegisteredListedAndRankedFirst) {
  diagtest::register_all();
  if (!has_effect("rate_bond_strength")) register_rate_bond_strength_effect();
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
