// Effects planted OUTSIDE the registry: the data come from a modified analytic draft model (the
// registered surrogate plus a term no registered effect has), and the generic covariate tests must
// say along which covariate, and in what shape, the fitted model fails. The fit re-tunes bulk
// density and cohesion, so part of each planted term is absorbed; the tests see only the rest.
// Nothing here is tuned to the outcome: the strengths are stated, the decision rule is the
// library's (Bonferroni p < 0.01 over the generic family), and the seeds are the first ones tried.
#include <gtest/gtest.h>

#include "test_diag_support.hpp"
#include "tilth/calibration/diagnosis/diagnosis.hpp"

using namespace tilth::calibration;

namespace {
// The registered surrogate plus `extra(speed, depth)` newtons of draft.
diagtest::Model planted(std::function<double(double, double)> extra) {
  const auto base = diagtest::registered("analytic.draft_effects");
  return [base, extra](const SimulationRequest& r) {
    auto out = base(r);
    out["draft_N"] += extra(r.scenario.at("speed_m_s").get<double>(), r.scenario.at("depth_m").get<double>());
    return out;
  };
}

const GenericTest& best_significant(const Diagnosis& d) {
  for (const auto& g : d.generic)
    if (g.significant) return g;
  throw std::runtime_error("no generic test is significant");
}

Diagnosis diagnose_planted(const std::string& name, const diagtest::Model& model, std::uint64_t seed) {
  diagtest::register_all();
  const auto dir = diagtest::temp_dir(name);
  const auto data = diagtest::write_draft_data(dir, diagtest::soil(), seed, 0.02, model);
  auto exec = diagtest::executor();
  const auto f = diagtest::fit_job(diagtest::write_job(dir, data, {"gamma_kg_m3", "cohesion_Pa"}), *exec);
  EXPECT_LT(f.fit.p_value, 1e-4) << "the baseline must miss the planted term";
  const Diagnosis d = diagnose(f.job, f.fit, *exec);
  std::cout << diagnosis_summary_text(d);
  for (std::size_t i = 0; i < std::min<std::size_t>(d.generic.size(), 5); ++i)
    std::cout << "  generic " << i + 1 << ": " << d.generic[i].sentence << "  LM " << d.generic[i].test.LM
              << "  p_bonf " << d.generic[i].p_bonferroni << "\n";
  return d;
}
}  // namespace

// A drag term growing with the square of speed: 30 N per (m/s)², about 500 N at 4.1 m/s.
TEST(GenericPlanted, SpeedSquaredTermIsFoundAlongSpeedAsQuadratic) {
  const Diagnosis d = diagnose_planted("v2", planted([](double v, double) { return 30.0 * v * v; }), 201);
  const GenericTest& g = best_significant(d);
  EXPECT_EQ(g.observable, "draft_N");
  EXPECT_EQ(g.covariate, "speed_m_s");
  EXPECT_EQ(g.shape, "quadratic");
  EXPECT_LT(g.p_bonferroni, 0.01);
  EXPECT_GT(g.test.gamma_one_step(0), 0.0) << "the residual rises with v²";
  EXPECT_NE(g.sentence.find("speed_m_s²"), std::string::npos) << g.sentence;
}

// A regime change: 300 N more draft above 2.5 m/s (a step, not a smooth law).
TEST(GenericPlanted, SpeedStepIsFoundAlongSpeedAsStep) {
  const Diagnosis d = diagnose_planted("step", planted([](double v, double) { return v > 2.5 ? 300.0 : 0.0; }), 202);
  const GenericTest& g = best_significant(d);
  EXPECT_EQ(g.observable, "draft_N");
  EXPECT_EQ(g.covariate, "speed_m_s");
  EXPECT_EQ(g.shape, "step");
  EXPECT_LT(g.p_bonferroni, 0.01);
}
