// Held parameters as diagnosis candidates (held_parameters.hpp), on the analytic draft surrogate
// with 2% noise. The job fits cohesion and holds the bulk density with a stated range:
//  - held wrong (1500 kg/m³ against the data's 1700) and no effect in the data: held:gamma_kg_m3
//    ranks first and significant, and `--add best`'s refit frees it, ends with an RMS whitened
//    residual ≤ 1.5 and an interval holding 1700;
//  - held right: no candidate is significant;
//  - held right, the damping line planted: the damping line still ranks first.
// Seeds are the first ones tried; the decision rules are the library's.
#include <gtest/gtest.h>

#include "test_diag_held_support.hpp"
#include "tilth/calibration/diagnosis/add_effect.hpp"
#include "tilth/calibration/diagnosis/diagnosis.hpp"

using namespace tilth::calibration;

namespace {
const diagtest::Held kGammaWrong{1500.0, 1300.0, 2100.0};
const diagtest::Held kGammaRight{1700.0, 1300.0, 2100.0};

diagtest::Fitted fit_holding(const std::string& name, const std::map<std::string, double>& truth, std::uint64_t seed,
                             const diagtest::Held& gamma, Executor& exec) {
  diagtest::register_all();
  const auto dir = diagtest::temp_dir(name);
  const auto data = diagtest::write_draft_data(dir, truth, seed);
  return diagtest::fit_job(diagtest::write_job_holding(dir, data, {"cohesion_Pa"}, {{"gamma_kg_m3", gamma}}), exec);
}
}  // namespace

TEST(HeldParameter, WrongBulkDensityRanksFirstAndItsRefitRecoversIt) {
  auto exec = diagtest::executor();
  const auto f = fit_holding("held_wrong", diagtest::soil(), 411, kGammaWrong, *exec);
  EXPECT_LT(f.fit.p_value, 1e-4) << "holding the bulk density wrong must miss";
  const Diagnosis d = diagtest::diagnose_printed(f, *exec, {});
  const Candidate& first = d.candidates.front();
  EXPECT_EQ(first.effect, "held:gamma_kg_m3");
  EXPECT_TRUE(first.held_parameter);
  EXPECT_TRUE(first.significant);
  EXPECT_EQ(first.rank, 1);
  EXPECT_EQ(first.description, "held parameter gamma_kg_m3, held at 1500, range [1300, 2100]");
  EXPECT_EQ(d.family_size, 5) << "the four registered effects and the held parameter form one family";
  ASSERT_FALSE(d.refit_to_settle.empty());
  EXPECT_EQ(d.refit_to_settle.front(), "held:gamma_kg_m3");
  const nlohmann::json j = diagnosis_to_json(d);
  EXPECT_EQ(j.at("candidates").at(0).at("kind"), "held_parameter");
  EXPECT_EQ(j.at("candidates").at(0).at("held").at("value"), 1500.0);
  EXPECT_NE(diagnosis_markdown(d).find("held:gamma_kg_m3 (held parameter gamma_kg_m3, held at 1500"), std::string::npos);

  // `--add best`: every candidate of refit_to_settle refitted, the best refit kept.
  std::vector<AddEffectResult> refits;
  for (const auto& name : d.refit_to_settle) refits.push_back(add_effect(f.job, f.fit, name, *exec));
  const std::size_t keep = refits.size() > 1 ? compare_added_effects(refits).order.front() : 0;
  const AddEffectResult& r = refits[keep];
  for (const auto& s : r.findings) std::cout << "  " << s << "\n";
  EXPECT_EQ(r.effect, "held:gamma_kg_m3");
  EXPECT_LE(r.after.rms, 1.5);
  ASSERT_EQ(r.effect_parameters.size(), 1u);
  const FittedParameter& g = r.effect_parameters.front();
  EXPECT_EQ(g.name, "gamma_kg_m3");
  EXPECT_LE(g.interval_lo, 1700.0);
  EXPECT_GE(g.interval_hi, 1700.0);
  EXPECT_TRUE(r.stretched.empty());
  EXPECT_EQ(add_directory_name(r.effect), "add_held_gamma_kg_m3");
}

TEST(HeldParameter, RightBulkDensityIsNotSignificant) {
  auto exec = diagtest::executor();
  int significant = 0, held_tested = 0;
  for (std::uint64_t seed : {421, 422, 423, 424, 425}) {
    const auto f = fit_holding("held_right", diagtest::soil(), seed, kGammaRight, *exec);
    const Diagnosis d = diagtest::diagnose_printed(f, *exec, {});
    for (const auto& c : d.candidates) {
      significant += c.significant;
      held_tested += c.effect == "held:gamma_kg_m3" && (c.status == "ranked" || c.status == "confounded");
    }
  }
  EXPECT_EQ(held_tested, 5);
  EXPECT_EQ(significant, 0);
}

TEST(HeldParameter, PlantedEffectStillRanksFirst) {
  auto truth = diagtest::soil();
  truth["damping_c0"] = 30.0;
  truth["damping_c1"] = -8.0;
  auto exec = diagtest::executor();
  const auto f = fit_holding("held_planted", truth, 431, kGammaRight, *exec);
  const Diagnosis d = diagtest::diagnose_printed(f, *exec, {});
  EXPECT_EQ(d.candidates.front().effect, "damping_line");
  EXPECT_TRUE(d.candidates.front().significant);
  bool held_listed = false;
  for (const auto& c : d.candidates) held_listed = held_listed || c.effect == "held:gamma_kg_m3";
  EXPECT_TRUE(held_listed);
}

// Parameters held as bare numbers are no candidates: the family is the registered effects alone.
TEST(HeldParameter, BareNumbersAreNoCandidates) {
  diagtest::register_all();
  const auto dir = diagtest::temp_dir("held_bare");
  const auto data = diagtest::write_draft_data(dir, diagtest::soil(), 441);
  auto exec = diagtest::executor();
  const auto f = diagtest::fit_job(diagtest::write_job(dir, data, {"cohesion_Pa"}), *exec);
  const Diagnosis d = diagnose(f.job, f.fit, *exec);
  for (const auto& c : d.candidates) EXPECT_FALSE(c.held_parameter) << c.effect;
  EXPECT_EQ(d.candidates.size(), 4u);
  EXPECT_THROW(add_effect(f.job, f.fit, "held:gamma_kg_m3", *exec), std::invalid_argument);
}
