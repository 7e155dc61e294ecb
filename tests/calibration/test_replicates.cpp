// Replicates (job "datasets": [{"file", "replicates": k}]): k independent seeds per prediction,
// averaged, with the standard error of their scatter; bad values named with their field.
#include <gtest/gtest.h>

#include <cmath>

#include "test_fit_support.hpp"
#include "tilth/calibration/fit/fit.hpp"
#include "tilth/calibration/fit/fit_result.hpp"
#include "tilth/calibration/fit/job.hpp"
#include "tilth/calibration/models/evaluate.hpp"
#include "tilth/calibration/report_writer.hpp"

using namespace tilth::calibration;
using namespace tilth::calibration::testing;

namespace {

// A "chaotic" model: the draft is c + 10·v (c: the cohesion_Pa parameter, a name the job accepts) plus a seed-dependent draw (known in closed form), and
// reports a within-run standard error `within` (scenario field), as a DEM run does.
SimulationResult noisy_line(const SimulationRequest& r, int) {
  SimulationResult s;
  const double v = r.scenario.at("speed_m_s").get<double>();
  const double within = r.scenario.value("within", 0.0);
  // A specimen whose cut finds no steady state, as a DEM cut now and then does.
  if (r.scenario.contains("fail_seed") && r.seed == r.scenario.at("fail_seed").get<std::uint64_t>()) {
    s.ok = false;
    s.error = "no steady state: the force keeps changing";
    return s;
  }
  s.observables["draft_N"] = {r.parameters.at("cohesion_Pa") + 10.0 * v + seed_draw(r.seed), within};
  s.ok = true;
  return s;
}

Job noisy_job(const std::string& name, int replicates, double within, std::uint64_t seed,
              const nlohmann::json& entry_extra = nlohmann::json::object()) {
  register_simulator("test.noisy_line", noisy_line);
  const auto dir = temp_dir("replicates_" + name);
  nlohmann::json pts = nlohmann::json::array();
  for (double v : {1.0, 2.0}) pts.push_back({{"observable", "draft_N"}, {"value", 100.0}, {"sigma", 1.0}, {"covariates", {{"speed_m_s", v}}}});
  write_json(dir / "bin.json", {{"kind", "soil_bin"},
                                {"provenance", provenance_synthetic(1, 0.0, {{"cohesion_Pa", 0}})},
                                {"units", {{"draft_N", "N"}, {"speed_m_s", "m/s"}}},
                                {"points", pts}});
  nlohmann::json ds = {{"file", "bin.json"}, {"scenario", {{"within", within}}}};
  if (replicates > 0) ds["replicates"] = replicates;
  for (const auto& [k, v] : entry_extra.items()) {
    if (k == "fail_seed") ds["scenario"][k] = v;
    else ds[k] = v;
  }
  write_json(dir / "job.json", {{"simulator", "test.noisy_line"}, {"datasets", {ds}},
                                {"parameters", {{"cohesion_Pa", {{"bounds", {0, 100}}, {"start", 50}}}}}, {"seed", seed}});
  return load_job((dir / "job.json").string());
}

}  // namespace

TEST(Replicates, OneRequestPerSeedAndGroupWithConsecutiveSeeds) {
  const Job job = noisy_job("plan", 4, 0.0, 20);
  const auto plan = plan_requests(job, {{"cohesion_Pa", 50}});
  ASSERT_EQ(plan.requests.size(), 8u);  // 2 speeds × 4 seeds
  ASSERT_EQ(plan.point_request.size(), 2u);
  for (const auto& reqs : plan.point_request) {
    ASSERT_EQ(reqs.size(), 4u);
    for (std::size_t r = 0; r < 4; ++r) EXPECT_EQ(plan.requests[reqs[r]].seed, 20u + r);
  }
}

TEST(Replicates, MeanAndBetweenSeedStandardError) {
  // Seeds 20..23 draw 20%7−3 = 3, then −3, −2, −1: mean −0.75, sample sd sqrt(22.75/3).
  const Job job = noisy_job("mean", 4, 0.0, 20);
  auto ex = executor(2);
  const auto p = evaluate(job, {{"cohesion_Pa", 50}}, *ex);
  ASSERT_EQ(p.points.size(), 2u);
  ASSERT_TRUE(p.points[0].ok) << p.points[0].error;
  EXPECT_NEAR(p.points[0].value, 50 + 10 - 0.75, 1e-12);
  EXPECT_NEAR(p.points[1].value, 50 + 20 - 0.75, 1e-12);
  const double sd = std::sqrt((3.75 * 3.75 + 2.25 * 2.25 + 1.25 * 1.25 + 0.25 * 0.25) / 3.0);
  EXPECT_NEAR(p.points[0].std_error, sd / 2.0, 1e-12);
  EXPECT_EQ(p.requests, 8u);
}

TEST(Replicates, WithinRunErrorIsTheFloorWhenSeedsHappenToAgree) {
  // Seeds 0 and 7 draw the same value (−3): the between-seed sd is 0 by chance; the mean's SE is
  // then the within-run one over sqrt(k), not zero.
  Prediction p1{5.0, 2.0, true, "", {}}, p2{5.0, 2.0, true, "", {}};
  const Prediction m = combine_replicates({p1, p2});
  EXPECT_DOUBLE_EQ(m.value, 5.0);
  EXPECT_NEAR(m.std_error, std::sqrt(4.0 / 2.0), 1e-12);
  // A failed replicate fails the point (the fit penalises it) instead of averaging the rest.
  Prediction bad;
  bad.error = "simulation failed: unstable";
  const Prediction f = combine_replicates({p1, bad});
  EXPECT_FALSE(f.ok);
  EXPECT_NE(f.error.find("unstable"), std::string::npos);
}

TEST(Replicates, DefaultIsOneSeedAsBefore) {
  const Job job = noisy_job("default", 0, 1.5, 9);
  auto ex = executor(1);
  const auto p = evaluate(job, {{"cohesion_Pa", 50}}, *ex);
  EXPECT_EQ(p.requests, 2u);
  EXPECT_NEAR(p.points[0].value, 50 + 10 + seed_draw(9), 1e-12);
  EXPECT_DOUBLE_EQ(p.points[0].std_error, 1.5);
}

TEST(Replicates, BadValueIsNamedWithItsField) {
  for (const nlohmann::json& bad : {nlohmann::json(0), nlohmann::json(2.5), nlohmann::json("four")}) {
    register_simulator("test.noisy_line", noisy_line);
    const auto dir = temp_dir("replicates_bad");
    write_json(dir / "bin.json", {{"kind", "soil_bin"},
                                  {"provenance", provenance_synthetic(1, 0.0, {{"cohesion_Pa", 0}})},
                                  {"units", {{"draft_N", "N"}, {"speed_m_s", "m/s"}}},
                                  {"points", {{{"observable", "draft_N"}, {"value", 1.0}, {"sigma", 1.0}, {"covariates", {{"speed_m_s", 1.0}}}}}}});
    write_json(dir / "job.json", {{"simulator", "test.noisy_line"}, {"datasets", {{{"file", "bin.json"}, {"replicates", bad}}}},
                                  {"parameters", {{"cohesion_Pa", {{"bounds", {0, 100}}, {"start", 50}}}}}});
    try {
      load_job((dir / "job.json").string());
      ADD_FAILURE() << "replicates " << bad.dump() << " was accepted";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("datasets[0].replicates"), std::string::npos) << what;
      EXPECT_NE(what.find((dir / "job.json").string()), std::string::npos) << what;
    }
  }
}

// "min_replicates": m lets a point stand on the replicates that succeeded, if at least m did.
// Seeds 20..23 draw 3, −3, −2, −1; seed 21 fails. The survivors 3, −2, −1 have mean 0 and sample
// sd √7, so the point is 50 + 10 v with standard error √7/√3.
TEST(Replicates, MinReplicatesAveragesTheSurvivorsAndFailsBelowIt) {
  auto ex = executor(2);
  const Job strict = noisy_job("min_strict", 4, 0.0, 20, {{"fail_seed", 21}});
  const auto f = evaluate(strict, {{"cohesion_Pa", 50}}, *ex);
  ASSERT_EQ(f.points.size(), 2u);
  EXPECT_FALSE(f.points[0].ok) << "without min_replicates one failed specimen fails the point";
  EXPECT_NE(f.points[0].error.find("no steady state"), std::string::npos) << f.points[0].error;

  const Job lenient = noisy_job("min_three", 4, 0.0, 20, {{"fail_seed", 21}, {"min_replicates", 3}});
  EXPECT_EQ(lenient.datasets[0].min_replicates, 3);
  const auto p = evaluate(lenient, {{"cohesion_Pa", 50}}, *ex);
  for (std::size_t i = 0; i < 2; ++i) {
    ASSERT_TRUE(p.points[i].ok) << p.points[i].error;
    EXPECT_NEAR(p.points[i].value, 50 + 10.0 * static_cast<double>(i + 1), 1e-12);
    EXPECT_NEAR(p.points[i].std_error, std::sqrt(7.0) / std::sqrt(3.0), 1e-12);
    // The point names the specimen it stands without, and why.
    ASSERT_EQ(p.points[i].dropped.size(), 1u);
    EXPECT_EQ(p.points[i].dropped[0], "seed 21: simulation failed: no steady state: the force keeps changing");
  }
  EXPECT_EQ(p.failed_requests, 2u) << "the failed specimens are still counted";
  // The job written back keeps the field.
  EXPECT_EQ(lenient.to_json().at("datasets").at(0).at("min_replicates"), 3);

  const Job all = noisy_job("min_four", 4, 0.0, 20, {{"fail_seed", 21}, {"min_replicates", 4}});
  EXPECT_FALSE(evaluate(all, {{"cohesion_Pa", 50}}, *ex).points[0].ok) << "3 survivors < min_replicates 4";
}

// The left-out specimen reaches the user: fit.json's point (read back the same), the fit summary's
// sentence and the report's point table. A point on all its replicates writes no such field.
TEST(Replicates, ALeftOutSpecimenIsReportedInFitJsonAndTheReport) {
  auto ex = executor(2);
  const Job lenient = noisy_job("min_report", 4, 0.0, 20, {{"fail_seed", 21}, {"min_replicates", 3}});
  const FitResult r = evaluate_fit(lenient, *ex);
  ASSERT_EQ(r.points.size(), 2u);
  EXPECT_EQ(r.points[1].dropped, std::vector<std::string>{"seed 21: simulation failed: no steady state: the force keeps changing"});
  const auto j = fit_result_to_json(r);
  EXPECT_EQ(j.at("points").at(0).at("replicates_dropped").size(), 1u);
  EXPECT_EQ(fit_result_from_json(j).points[0].dropped, r.points[0].dropped);
  EXPECT_NE(describe_dropped_replicates(r.points[0]).find("the mean of the replicates that succeeded, without seed 21"),
            std::string::npos)
      << describe_dropped_replicates(r.points[0]);

  const auto dir = temp_dir("min_report_dir");
  write_fit_directory(dir.string(), lenient, r);
  ReportOptions no_plots;
  no_plots.gnuplot = "";
  const auto files = write_reports_from_directory(dir.string(), no_plots);
  std::ifstream md(files.markdown);
  const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("mean without seed 21: simulation failed"), std::string::npos) << text;

  const FitResult complete = evaluate_fit(noisy_job("min_complete", 4, 0.0, 20, {{"min_replicates", 3}}), *ex);
  EXPECT_TRUE(complete.points[0].dropped.empty());
  EXPECT_FALSE(fit_result_to_json(complete).at("points").at(0).contains("replicates_dropped"));
  EXPECT_EQ(describe_dropped_replicates(complete.points[0]), "");
}

TEST(Replicates, CombineNeverStandsOnOneSurvivor) {
  Prediction good{5.0, 2.0, true, "", {}}, bad;
  bad.error = "simulation failed: unstable";
  // min_ok 1 is read as 2: a single survivor has no spread to measure its error by.
  EXPECT_FALSE(combine_replicates({good, bad, bad}, 1).ok);
  const Prediction two = combine_replicates({good, good, bad}, 2);
  ASSERT_TRUE(two.ok);
  EXPECT_DOUBLE_EQ(two.value, 5.0);
  EXPECT_NEAR(two.std_error, std::sqrt(4.0 / 2.0), 1e-12);  // the within-run floor over √2
}

TEST(Replicates, BadMinReplicatesIsNamedWithItsField) {
  register_simulator("test.noisy_line", noisy_line);
  struct Case {
    nlohmann::json replicates, min;
    const char* expect;
  };
  for (const Case& c : {Case{4, 1, "from 2 to 4"}, Case{4, 5, "from 2 to 4"}, Case{4, "three", "from 2 to 4"},
                        Case{nullptr, 2, "needs replicates >= 2"}}) {
    const auto dir = temp_dir("min_replicates_bad");
    write_json(dir / "bin.json", {{"kind", "soil_bin"},
                                  {"provenance", provenance_synthetic(1, 0.0, {{"cohesion_Pa", 0}})},
                                  {"units", {{"draft_N", "N"}, {"speed_m_s", "m/s"}}},
                                  {"points", {{{"observable", "draft_N"}, {"value", 1.0}, {"sigma", 1.0}, {"covariates", {{"speed_m_s", 1.0}}}}}}});
    nlohmann::json entry = {{"file", "bin.json"}, {"min_replicates", c.min}};
    if (!c.replicates.is_null()) entry["replicates"] = c.replicates;
    write_json(dir / "job.json", {{"simulator", "test.noisy_line"}, {"datasets", {entry}},
                                  {"parameters", {{"cohesion_Pa", {{"bounds", {0, 100}}, {"start", 50}}}}}});
    try {
      load_job((dir / "job.json").string());
      ADD_FAILURE() << "min_replicates " << c.min.dump() << " was accepted";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("datasets[0].min_replicates"), std::string::npos) << what;
      EXPECT_NE(what.find(c.expect), std::string::npos) << what;
    }
  }
}
