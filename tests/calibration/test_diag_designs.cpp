// The diagnosis through designs (design_test.hpp) on a chaotic stand-in: the analytic draft with
// its effects' surrogates, each run one draw 4% around it that reports no error (like a reduced
// soil-bin cut on one specimen: a nearby parameter set is another draw). Data generated IN the
// test from the noise-free model with 2% noise, on seeds of their own; the job fits on the
// emulator path, so `diagnose` tests every candidate through its joint fit on a design.
//  - a planted damping line: ranked first and significant; `--add` refits it, the error falls, the
//    planted strength inside its interval (rolling resistance on the DEM: test_diag_designs_dem);
//  - a held parameter off its value: lands on its held:NAME candidate;
//  - data from the baseline model: nothing significant, over several draws.
#include <gtest/gtest.h>

#include <fstream>

#include "test_diag_support.hpp"
#include "test_simulator_wrappers.hpp"
#include "tilth/calibration/diagnosis/add_effect.hpp"
#include "tilth/calibration/diagnosis/diagnosis.hpp"

using namespace tilth::calibration;

namespace {

constexpr double kScatter = 0.04;

SimulationResult chaotic_draft(const SimulationRequest& r, int threads) {
  return tilth::calibration::testing::chaotic_run("analytic.draft_effects", r, threads, kScatter, false);
}

// Three depths of the grid keep the emulators few (one per data point).
void keep_depths(const std::string& data_path, const std::vector<double>& depths) {
  nlohmann::json doc = nlohmann::json::parse(std::ifstream(data_path));
  nlohmann::json kept = nlohmann::json::array();
  for (const auto& p : doc.at("points")) {
    const double d = p.at("covariates").at("depth_m").get<double>();
    for (double k : depths)
      if (std::abs(d - k) < 1e-9) kept.push_back(p);
  }
  doc["points"] = kept;
  std::ofstream(data_path) << doc.dump(2);
}

// The job of test_diag_support.hpp on the emulator path, with `held` held at its value and a range.
std::string emulator_job(const std::filesystem::path& dir, const std::string& data, const std::vector<std::string>& free,
                         const std::map<std::string, std::pair<double, double>>& held = {}) {
  const auto path = diagtest::write_job(dir, data, free, "test.chaotic_draft_designs");
  nlohmann::json job = nlohmann::json::parse(std::ifstream(path));
  job["optimiser"] = nlohmann::json::parse(R"({"method": "emulator"})");
  for (const auto& [name, range] : held) {
    nlohmann::json spec = nlohmann::json::object();
    spec["value"] = diagtest::soil().at(name);
    spec["fixed"] = true;
    spec["bounds"] = {range.first, range.second};
    job["parameters"][name] = spec;
  }
  std::ofstream(path) << job.dump(2);
  return path;
}

struct Planted {
  Diagnosis diagnosis;
  diagtest::Fitted baseline;
};

Planted fit_and_diagnose(const std::string& name, const std::map<std::string, double>& planted, std::uint64_t seed,
                         Executor& exec, const std::map<std::string, std::pair<double, double>>& held = {}) {
  diagtest::register_all();
  register_simulator("test.chaotic_draft_designs", chaotic_draft);
  const auto dir = diagtest::temp_dir("designs_" + name);
  auto truth = diagtest::soil();
  for (const auto& [k, v] : planted) truth[k] = v;
  const auto data = diagtest::write_draft_data(dir, truth, seed);
  keep_depths(data, {0.10, 0.25, 0.40});
  Planted out;
  out.baseline = diagtest::fit_job(emulator_job(dir, data, {"gamma_kg_m3"}, held), exec);
  out.diagnosis = diagnose(out.baseline.job, out.baseline.fit, exec);
  return out;
}

}  // namespace

TEST(DiagnosisThroughDesigns, PlantedDampingLineIsFirstAndItsRefitRecoversIt) {
  auto exec = diagtest::executor();
  const std::map<std::string, double> planted = {{"damping_c0", 40.0}, {"damping_c1", -8.0}};
  const Planted p = fit_and_diagnose("damping", planted, 4101, *exec);
  const Diagnosis& d = p.diagnosis;
  std::cout << diagnosis_summary_text(d);
  for (const auto& c : d.candidates) std::cout << c.effect << " " << c.design.dump() << "\n";
  EXPECT_EQ(d.method, "designs");
  ASSERT_FALSE(d.candidates.empty());
  const Candidate& top = d.candidates.front();
  EXPECT_EQ(top.effect, "damping_line");
  EXPECT_TRUE(top.significant);
  EXPECT_FALSE(top.design.is_null());
  EXPECT_GE(top.design.at("parameter_sets").get<int>(), 30);  // the default design for 3 parameters
  // The candidates were tested by designs, not by differences: no straight-line signature.
  EXPECT_EQ(top.Z.size(), 0);
  // Its refit is the design test's joint fit, confirmed on the model.
  const AddEffectResult a = add_effect(p.baseline.job, p.baseline.fit, "damping_line", *exec);
  std::cout << before_after_markdown(a);
  EXPECT_FALSE(a.refit_worse_than_baseline());
  EXPECT_LT(a.after.rms, a.before.rms);
  EXPECT_LE(a.after.rms, 1.5);
  EXPECT_GT(a.drop_ratio, 0.5);
  EXPECT_LT(a.drop_ratio, 2.0);
  // The planted strength within the reported interval, at the 3.5σ-equivalent band the other
  // planted tests use (a single 95% interval misses one case in twenty by design; the battery
  // counts the rate).
  for (const auto& ep : a.effect_parameters) {
    std::cout << ep.name << " " << ep.value << " [" << ep.interval_lo << ", " << ep.interval_hi << "]\n";
    EXPECT_NEAR(ep.value, planted.at(ep.name), 0.5 * (ep.interval_hi - ep.interval_lo) * 3.5 / 1.96) << ep.name;
  }
}

TEST(DiagnosisThroughDesigns, AHeldParameterOffItsValueLandsOnItsName) {
  auto exec = diagtest::executor();
  // The soil's cohesion is 30% above the value the job holds; no registered effect is planted.
  const Planted p = fit_and_diagnose("held", {{"cohesion_Pa", 3900.0}}, 4303, *exec, {{"cohesion_Pa", {1000.0, 8000.0}}});
  std::cout << diagnosis_summary_text(p.diagnosis);
  ASSERT_FALSE(p.diagnosis.candidates.empty());
  EXPECT_EQ(p.diagnosis.candidates.front().effect, "held:cohesion_Pa");
  EXPECT_TRUE(p.diagnosis.candidates.front().significant);
}

TEST(DiagnosisThroughDesigns, NullDataFlagNothing) {
  auto exec = diagtest::executor();
  const int draws = 3;
  int family_rejections = 0, tests = 0;
  for (int s = 0; s < draws; ++s) {
    const Planted p = fit_and_diagnose("null", {}, 4400 + static_cast<std::uint64_t>(s), *exec);
    bool any = false;
    for (const auto& c : p.diagnosis.candidates) {
      if (c.status != "ranked") continue;
      ++tests;
      any = any || c.significant;
      std::cout << "null " << s << " " << c.effect << " LM " << c.test.LM << " p " << c.test.p_value << "\n";
    }
    family_rejections += any;
  }
  EXPECT_GE(tests, 4 * draws);
  // Binomial(3, 0.01) ≥ 2 has probability < 0.0003.
  EXPECT_LE(family_rejections, 1);
}
