// `tilth synthesize` with "min_replicates" (reproduce/synthesize.hpp): a model seed that finds no
// steady state at one point no longer fails the synthesis when enough seeds succeeded there; the
// point is the mean of the others, and the data set's provenance and the result name the seed
// left out and why. A closed-form simulator stands in for the DEM.
#include <gtest/gtest.h>

#include <cmath>

#include "test_fit_support.hpp"
#include "tilth/calibration/data/dataset.hpp"
#include "tilth/calibration/reproduce/synthesize.hpp"

using namespace tilth::calibration;
using namespace tilth::calibration::testing;

namespace {

// draft = c + 10·v + seed_draw(seed), and a flat shear-stress curve of the same level; the specimen of
// seed `fail_seed` finds no steady state at the speeds listed in `fail_speeds`.
SimulationResult flaky_line(const SimulationRequest& r, int) {
  SimulationResult s;
  const double v = r.scenario.at("speed_m_s").get<double>();
  for (const auto& f : r.scenario.value("fail_speeds", nlohmann::json::array()))
    if (f.get<double>() == v && r.seed == r.scenario.at("fail_seed").get<std::uint64_t>()) {
      s.ok = false;
      s.error = "no steady state: the force keeps changing";
      return s;
    }
  const double f = r.parameters.at("cohesion_Pa") + 10.0 * v + seed_draw(r.seed);
  s.observables["draft_N"] = {f, 0.0};
  s.series["displacement_m"] = {0.0, 1.0};
  s.series["shear_stress_Pa"] = {f, f};
  s.ok = true;
  return s;
}

// Points: draft at 1 and 2 m/s, a two-sample curve at 3 m/s; seeds 20..23; seed 21 fails at 2 and 3.
nlohmann::json spec(const nlohmann::json& extra = nlohmann::json::object()) {
  register_simulator("test.flaky_line", flaky_line);
  nlohmann::json j = {
      {"format", "tilth.synthesis_spec/1"},
      {"name", "flaky"},
      {"kind", "soil_bin"},
      {"simulator", "test.flaky_line"},
      {"scenario", {{"fail_seed", 21u}, {"fail_speeds", {2.0, 3.0}}}},
      {"parameters", {{"cohesion_Pa", 50.0}}},
      {"points",
       {{{"covariates", {{"speed_m_s", 1.0}}}, {"observables", {"draft_N"}}},
        {{"covariates", {{"speed_m_s", 2.0}}}, {"observables", {"draft_N"}}},
        {{"covariates", {{"speed_m_s", 3.0}}},
         {"series", {{"axis", "displacement_m"}, {"x", {0.25, 0.75}}, {"observable", "shear_stress_Pa"}}}}}},
      // Noise far below the seeds' scatter: the values are the model means to 1e-9.
      {"noise", {{"relative", 1e-12}}},
      {"seed", 5u},
      {"model_seeds", {20u, 21u, 22u, 23u}}};
  for (const auto& [k, v] : extra.items()) j[k] = v;
  return j;
}

// Mean and standard error (sd/√k) of the draws of `seeds`, as combine_replicates states them.
std::pair<double, double> mean_se(const std::vector<std::uint64_t>& seeds) {
  double sum = 0;
  for (auto s : seeds) sum += seed_draw(s);
  const double k = static_cast<double>(seeds.size()), mean = sum / k;
  double ss = 0;
  for (auto s : seeds) ss += (seed_draw(s) - mean) * (seed_draw(s) - mean);
  return {mean, std::sqrt(ss / (k - 1) / k)};
}

}  // namespace

TEST(SynthesizeReplicates, APointStandsOnTheSeedsThatSucceededAndNamesTheOneLeftOut) {
  auto ex = executor(1);
  const SynthesisResult r = synthesize(spec({{"min_replicates", 3}}), "flaky.json", "tilth synthesize flaky.json", *ex);
  const auto all = mean_se({20, 21, 22, 23}), survivors = mean_se({20, 22, 23});
  const DataSet d = dataset_from_json(r.dataset, "flaky.json");
  ASSERT_EQ(d.points.size(), 4u);
  EXPECT_NEAR(d.points[0].value, 60.0 + all.first, 1e-9);  // every seed at 1 m/s
  EXPECT_NEAR(d.points[0].sigma, all.second, 1e-9);
  EXPECT_NEAR(d.points[1].value, 70.0 + survivors.first, 1e-9);  // 2 m/s: without seed 21
  EXPECT_NEAR(d.points[1].sigma, survivors.second, 1e-9);
  for (std::size_t i : {2u, 3u}) EXPECT_NEAR(d.points[i].value, 80.0 + survivors.first, 1e-9);

  const auto& prov = r.dataset.at("provenance");
  EXPECT_EQ(prov.at("min_replicates"), 3);
  ASSERT_TRUE(prov.contains("replicates_dropped"));
  const auto& dropped = prov.at("replicates_dropped");
  ASSERT_EQ(dropped.size(), 2u) << dropped.dump(1);  // the 2 m/s point, and the curve once
  EXPECT_EQ(dropped[0].at("point"), "points[1]");
  EXPECT_EQ(dropped[0].at("observable"), "draft_N");
  EXPECT_EQ(dropped[0].at("covariates").at("speed_m_s"), 2.0);
  ASSERT_EQ(dropped[0].at("dropped").size(), 1u);
  EXPECT_EQ(dropped[0].at("dropped")[0], "seed 21: simulation failed: no steady state: the force keeps changing");
  EXPECT_EQ(dropped[1].at("point"), "points[2]");
  EXPECT_FALSE(dropped[1].at("covariates").contains("displacement_m"));
  ASSERT_EQ(r.dropped.size(), 2u);
  EXPECT_EQ(r.dropped[0],
            "points[1] (draft_N, speed_m_s 2.0): the mean of the model seeds that succeeded, without seed 21: "
            "simulation failed: no steady state: the force keeps changing");
  EXPECT_EQ(r.simulations, 12u);  // 3 speeds × 4 seeds, the failed ones included
}

TEST(SynthesizeReplicates, WithoutEnoughSurvivorsTheSynthesisFailsNamingThePoint) {
  auto ex = executor(1);
  // Default: every seed must succeed, as before.
  try {
    synthesize(spec(), "flaky.json", "c", *ex);
    ADD_FAILURE() << "a failed seed was accepted without min_replicates";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("flaky.json"), std::string::npos) << what;
    EXPECT_NE(what.find("seed 21"), std::string::npos) << what;
    EXPECT_NE(what.find("no steady state"), std::string::npos) << what;
  }
  // min_replicates 4 of 4: three survivors are too few.
  try {
    synthesize(spec({{"min_replicates", 4}}), "flaky.json", "c", *ex);
    ADD_FAILURE() << "3 survivors passed min_replicates 4";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("flaky.json: point points[1] (draft_N): 3 of 4 model seeds succeeded, min_replicates 4"),
              std::string::npos)
        << what;
  }
  // Without any failure the data set has no replicates_dropped entry.
  nlohmann::json clean = spec({{"min_replicates", 3}});
  clean["scenario"]["fail_speeds"] = nlohmann::json::array();
  const SynthesisResult r = synthesize(clean, "clean.json", "c", *ex);
  EXPECT_FALSE(r.dataset.at("provenance").contains("replicates_dropped"));
  EXPECT_TRUE(r.dropped.empty());
}

TEST(SynthesizeReplicates, BadMinReplicatesIsNamedBeforeAnyRun) {
  auto ex = executor(1);
  for (const nlohmann::json& extra : {nlohmann::json{{"min_replicates", 5}}, nlohmann::json{{"min_replicates", 1}},
                                      nlohmann::json{{"min_replicates", "three"}},
                                      nlohmann::json{{"min_replicates", 2}, {"model_seeds", {20u}}}}) {
    SCOPED_TRACE(extra.dump());
    try {
      synthesize(spec(extra), "bad.json", "c", *ex);
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      ASSERT_EQ(e.faults().size(), 1u) << e.what();
      EXPECT_EQ(e.faults()[0].file, "bad.json");
      EXPECT_EQ(e.faults()[0].field, "min_replicates") << e.what();
      EXPECT_NE(e.faults()[0].message.find("model_seeds"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(ex->simulations_run(), 0u);
}
