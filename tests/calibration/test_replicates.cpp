// Replicates (job "datasets": [{"file", "replicates": k}]): k independent seeds per prediction,
// averaged, with the standard error of their scatter; bad values named with their field.
#include <gtest/gtest.h>

#include <cmath>

#include "test_fit_support.hpp"
#include "tilth/calibration/fit/job.hpp"
#include "tilth/calibration/models/evaluate.hpp"

using namespace tilth::calibration;
using namespace tilth::calibration::testing;

namespace {

// A "chaotic" model: the draft is c + 10·v (c: the cohesion_Pa parameter, a name the job accepts) plus a seed-dependent draw (known in closed form), and
// reports a within-run standard error `within` (scenario field), as a DEM run does.
double draw(std::uint64_t seed) { return static_cast<double>(static_cast<int>(seed % 7) - 3); }  // −3..3

SimulationResult noisy_line(const SimulationRequest& r, int) {
  SimulationResult s;
  const double v = r.scenario.at("speed_m_s").get<double>();
  const double within = r.scenario.value("within", 0.0);
  s.observables["draft_N"] = {r.parameters.at("cohesion_Pa") + 10.0 * v + draw(r.seed), within};
  s.ok = true;
  return s;
}

Job noisy_job(const std::string& name, int replicates, double within, std::uint64_t seed) {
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
  Prediction p1{5.0, 2.0, true, ""}, p2{5.0, 2.0, true, ""};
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
  EXPECT_NEAR(p.points[0].value, 50 + 10 + draw(9), 1e-12);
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
