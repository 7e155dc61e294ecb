// "Stretched to its limit" (stretched.hpp). On the analytic surrogate the tool friction acts as
// tan δ_eff = ratio · tan δ, so a soil-tool angle held far too high (20° against the data's 3°)
// asks for a ratio of about 0.14, below tool_mu_ratio's lower bound 0.2: its refit ends on that
// bound, the before/after says so, and names the runner-up, held:delta_deg, whose one-step
// estimate lies inside its range. The near-tie preference is checked on its own.
#include <gtest/gtest.h>

#include "test_diag_held_support.hpp"
#include "tilth/calibration/diagnosis/add_effect.hpp"
#include "tilth/calibration/diagnosis/diagnosis.hpp"
#include "tilth/calibration/diagnosis/stretched.hpp"

using namespace tilth::calibration;

TEST(HeldStretched, ToolFrictionOnItsBoundNamesTheHeldRunnerUp) {
  diagtest::register_all();
  const auto dir = diagtest::temp_dir("held_stretched");
  auto truth = diagtest::soil();
  truth["delta_deg"] = 3.0;
  const auto data = diagtest::write_draft_data(dir, truth, 451);
  auto exec = diagtest::executor();
  const auto f = diagtest::fit_job(
      diagtest::write_job_holding(dir, data, {"cohesion_Pa"}, {{"delta_deg", {20.0, 0.0, 35.0}}}), *exec);
  const Diagnosis d = diagtest::diagnose_printed(f, *exec, {});
  const Candidate* held = nullptr;
  for (const auto& c : d.candidates)
    if (c.effect == "held:delta_deg") held = &c;
  ASSERT_NE(held, nullptr);
  EXPECT_TRUE(held->significant);

  AddEffectResult r = add_effect(f.job, f.fit, "tool_friction", *exec);
  ASSERT_EQ(r.stretched.size(), 1u);
  EXPECT_EQ(r.stretched.front().name, "tool_mu_ratio");
  EXPECT_EQ(r.stretched.front().bound, "lower");
  EXPECT_DOUBLE_EQ(r.stretched.front().limit, 0.2);
  note_alternative(r, d);
  for (const auto& s : r.findings) std::cout << "  " << s << "\n";
  EXPECT_EQ(r.alternative, "held:delta_deg");
  bool said = false;
  for (const auto& s : r.findings)
    said = said || (s.find("tool_mu_ratio ended on its lower bound 0.2: stretched to its limit; the runner-up "
                           "held:delta_deg") != std::string::npos &&
                    s.find("does not need a bound") != std::string::npos);
  EXPECT_TRUE(said);
  const nlohmann::json j = before_after_json(r, f.fit);
  EXPECT_EQ(j.at("stretched_to_limit").at(0).at("name"), "tool_mu_ratio");
  EXPECT_EQ(j.at("stretched_to_limit").at(0).at("bound"), "lower");
  EXPECT_TRUE(j.at("effect_parameters").at(0).at("stretched_to_limit").get<bool>());
  EXPECT_EQ(j.at("alternative"), "held:delta_deg");
  EXPECT_NE(before_after_markdown(r).find("stretched to its limit"), std::string::npos);

  // The runner-up refitted: inside its range, and the better refit.
  const AddEffectResult h = add_effect(f.job, f.fit, "held:delta_deg", *exec);
  for (const auto& s : h.findings) std::cout << "  " << s << "\n";
  EXPECT_TRUE(h.stretched.empty());
  EXPECT_LE(h.after.rms, 1.5);
  EXPECT_LE(h.effect_parameters.front().interval_lo, 3.0);
  EXPECT_GE(h.effect_parameters.front().interval_hi, 3.0);
  const AddedComparison c = compare_added_effects({r, h});
  std::cout << c.markdown << c.finding << "\n";
  EXPECT_EQ(c.order.front(), 1u);
}

TEST(HeldStretched, BoundsWithinTheToleranceOfTheRange) {
  CandidateParameter p;
  p.name = "x";
  p.lower = 0.1;
  p.upper = 2.1;
  FitResult f;
  FittedParameter fp;
  fp.name = "x";
  fp.value = 0.1 + 1e-6;  // within 1e-6 × 2.0 of the lower bound
  f.parameters = {fp};
  ASSERT_EQ(stretched_parameters({p}, f).size(), 1u);
  f.parameters[0].value = 0.1 + 3e-6;
  EXPECT_TRUE(stretched_parameters({p}, f).empty());
  f.parameters[0].value = 2.1;
  ASSERT_EQ(stretched_parameters({p}, f).size(), 1u);
  EXPECT_EQ(stretched_parameters({p}, f).front().bound, "upper");
}

// A stretched first refit gives way to an unstretched one within ΔBIC 2, never to one further off
// or to a refit worse than the baseline.
TEST(HeldStretched, NearTiePrefersTheRefitOffItsBounds) {
  std::vector<std::size_t> order = {0, 1, 2};
  EXPECT_EQ(prefer_unstretched(order, {-50.0, -49.0, -10.0}, {true, false, false}, {false, false, false}), 1u);
  EXPECT_EQ(order, (std::vector<std::size_t>{1, 0, 2}));
  order = {0, 1};
  EXPECT_EQ(prefer_unstretched(order, {-50.0, -47.0}, {true, false}, {false, false}), 2u);
  EXPECT_EQ(order, (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(prefer_unstretched(order, {-50.0, -49.5}, {true, false}, {false, true}), 2u);
  EXPECT_EQ(prefer_unstretched(order, {-50.0, -49.5}, {false, true}, {false, false}), 2u);
}
