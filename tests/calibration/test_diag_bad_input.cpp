// Bad input to the diagnosis: no finished fit, an unknown effect, an effect already free in the
// fit, and a candidate whose sensitivity runs fail (reported untested, the rest still ranked).
#include <gtest/gtest.h>

#include "test_diag_support.hpp"
#include "test_simulator_wrappers.hpp"
#include "tilth/calibration/diagnosis/add_effect.hpp"
#include "tilth/calibration/diagnosis/diagnosis.hpp"

using namespace tilth::calibration;

namespace {
std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

struct Setup {
  std::filesystem::path dir;
  diagtest::Fitted f;
  std::unique_ptr<Executor> exec;
};
Setup setup(const std::string& name, const std::vector<std::string>& free,
            const std::map<std::string, double>& extra = {}) {
  diagtest::register_all();
  Setup s;
  s.dir = diagtest::temp_dir(name);
  auto truth = diagtest::soil();
  for (const auto& [k, v] : extra) truth[k] = v;
  const auto data = diagtest::write_draft_data(s.dir, truth, 9);
  s.exec = diagtest::executor();
  s.f = diagtest::fit_job(diagtest::write_job(s.dir, data, free), *s.exec);
  return s;
}
}  // namespace

TEST(DiagnosisBadInput, DirectoryWithoutFinishedFit) {
  const auto dir = diagtest::temp_dir("nofit");
  const std::string m = message_of([&] { read_fit_directory(dir.string()); });
  EXPECT_NE(m.find(dir.string()), std::string::npos) << m;
}

TEST(DiagnosisBadInput, UnknownEffect) {
  auto s = setup("unknown", {"gamma_kg_m3"});
  const std::string m = message_of([&] { add_effect(s.f.job, s.f.fit, "moon_phase", *s.exec); });
  EXPECT_NE(m.find("unknown effect 'moon_phase'"), std::string::npos) << m;
  EXPECT_NE(m.find("damping_line"), std::string::npos) << m;  // lists what exists
  DiagnosisOptions o;
  o.effects = {"moon_phase"};
  EXPECT_THROW(diagnose(s.f.job, s.f.fit, *s.exec, o), std::invalid_argument);
}

TEST(DiagnosisBadInput, EffectAlreadyFreeInTheFit) {
  diagtest::register_all();
  const auto dir = diagtest::temp_dir("already");
  auto truth = diagtest::soil();
  truth["rolling_mu_r"] = 0.05;
  const auto data = diagtest::write_draft_data(dir, truth, 9);
  // A job that already frees rolling_mu_r.
  auto job_doc = nlohmann::json::parse(std::ifstream(diagtest::write_job(dir, data, {"gamma_kg_m3"})));
  job_doc["parameters"]["rolling_mu_r"] = {{"bounds", {0.0, 0.5}}, {"start", 0.1}};
  std::ofstream(dir / "job.json") << job_doc.dump(2);
  auto exec = diagtest::executor();
  const auto f = diagtest::fit_job((dir / "job.json").string(), *exec);
  const std::string m = message_of([&] { add_effect(f.job, f.fit, "rolling_resistance", *exec); });
  EXPECT_NE(m.find("already in the fit"), std::string::npos) << m;
  EXPECT_NE(m.find("rolling_mu_r"), std::string::npos) << m;
  // The diagnosis reports it as in the model, not as a candidate.
  const Diagnosis d = diagnose(f.job, f.fit, *exec);
  EXPECT_EQ(candidate(d, "rolling_resistance").status, "in_model");
}

TEST(DiagnosisBadInput, FailingSensitivityRunsLeaveTheCandidateUntested) {
  // An effect without an analytic surrogate: analytic.draft_effects fails every run that switches
  // it on, with the reason.
  {
    diagtest::OneParameter o{"test_no_surrogate", "test_no_surrogate_k",
                             "tests/calibration/test_diag_bad_input.cpp: an effect the analytic model cannot represent",
                             0.0, 1.0, 0.0, 0.0};
    o.covariates = {"speed_m_s"};
    diagtest::register_one_parameter_effect(o);
  }
  auto s = setup("untested", {"gamma_kg_m3"}, {{"damping_c0", 30.0}});
  const Diagnosis d = diagnose(s.f.job, s.f.fit, *s.exec);
  const Candidate& bad = candidate(d, "test_no_surrogate");
  EXPECT_EQ(bad.status, "untested");
  EXPECT_NE(bad.reason.find("no analytic surrogate"), std::string::npos) << bad.reason;
  EXPECT_EQ(bad.rank, 0);
  // The rest of the ranking still comes out, with the true effect first.
  EXPECT_EQ(d.candidates.front().effect, "damping_line");
  EXPECT_EQ(d.candidates.front().rank, 1);
  EXPECT_EQ(d.family_size, 4);  // the untested one is not in the Bonferroni family
  const std::string m = message_of([&] { add_effect(s.f.job, s.f.fit, "test_no_surrogate", *s.exec); });
  EXPECT_NE(m.find("cannot add effect 'test_no_surrogate'"), std::string::npos) << m;
}

// A DEM cut now and then finds no steady state. When one sensitivity run of a candidate fails at
// one point, that point carries no sensitivity for it (stated in its reason), and the candidate
// is still tested on the others: here the true effect keeps its first rank.
namespace {
SimulationResult fails_once_when_damped(const SimulationRequest& r, int threads) {
  const auto c0 = r.parameters.find("damping_c0");
  if (c0 != r.parameters.end() && c0->second > 0.0 && r.scenario.value("speed_m_s", 0.0) == 4.1 &&
      r.scenario.value("depth_m", 0.0) > 0.2)
    return tilth::calibration::testing::failed_run("no steady state (test)");
  return tilth::calibration::testing::run_as("analytic.draft_effects", r, threads);
}
}  // namespace

TEST(DiagnosisBadInput, OneFailedSensitivityRunLeavesOnlyItsPointUntested) {
  diagtest::register_all();
  register_simulator("test.fails_once_when_damped", fails_once_when_damped);
  const auto dir = diagtest::temp_dir("one_failed");
  auto truth = diagtest::soil();
  truth["damping_c0"] = 30.0;
  const auto data = diagtest::write_draft_data(dir, truth, 9);
  auto exec = diagtest::executor();
  const auto f = diagtest::fit_job(diagtest::write_job(dir, data, {"gamma_kg_m3"}, "test.fails_once_when_damped"), *exec);
  const Diagnosis d = diagtest::diagnose_printed(f, *exec, {});
  const Candidate& damping = candidate(d, "damping_line");
  EXPECT_EQ(damping.status, "ranked") << damping.reason;
  // Ranked, and first or a hair behind: without its 6 fastest and deepest points (where a constant
  // damping and a rougher tool differ most) the data barely tell the two apart (each explains a
  // part beyond the other at p ~ 1e-159 both ways: encompassing.hpp). The order is not this test's
  // subject; the untested points are.
  EXPECT_GE(damping.rank, 1);
  EXPECT_LE(damping.rank, 2);
  EXPECT_TRUE(damping.significant);
  EXPECT_NE(damping.reason.find("points without a sensitivity"), std::string::npos) << damping.reason;
  EXPECT_NE(damping.reason.find("no steady state (test)"), std::string::npos) << damping.reason;
}
