// The tutorial's fifth effect (docs/effects.md, "Adding a fifth effect": a loading-rate-dependent
// bond strength, fifth_effect/*.cpp) planted in the reduced DEM and found there by the unchanged
// diagnosis (label slow). This file is also the script that plants it: the data sets are made by
// `synthesize` (what `tilth synthesize` runs) from the specs below, with the fifth effect
// registered, into the test's scratch directory; nothing is committed.
//
// Planted: the paper's final values WITH its damping line and WITH rate-strengthening bonds,
// bond_rate_beta 0.6 (bond strengths x 1.35 at 0.8 m/s, x 1.90 at 3.5 m/s): the user's next step
// after the paper's story. The model holds the damping line (it is on, so not a candidate);
// undamped, its c0 + c1 v mimics a rate law on draft data and ranks first.
// The soil bin: the reduced 228 mm sweep at 0.25 m, draft and vertical force at six speeds from
// 0.8 to 3.5 m/s (at 4.1 m/s the strengthened bonds' draft reaches no steady state on some
// specimens); beside it the reduced shear box at four normal stresses (peak, residual, pre-peak
// stiffness), where the 0.1 m/s shear velocity strengthens the bonds by 6% only, so it holds E_c.
// Each data value is the mean of four specimens (seeds 301-304, none of them the fits'), 2% noise,
// σ stating their scatter beside it; the model averages two specimens (seeds 7, 8), as the
// tool-friction test does. The job: the paper's damped model with E_c free, run as
// `tilth fit JOB && tilth diagnose DIR && tilth diagnose DIR --add rate_bond_strength`
// (planted_dem_support.hpp).
//
// Measured (this test, 2 threads, 24 Dec 2026, ~530 core-seconds): RMS 2.05 (χ² p 9e-12); the
// fifth effect first, Bonferroni p 3.0e-9 (its step 0.1 measured again at 0.5), rolling
// resistance second (0.04); `--add`: RMS 0.94, drop 79.7 against the predicted 73.9 (ratio 1.08),
// beta 0.566 [0.461, 0.671].
#include <gtest/gtest.h>

#include <fstream>

#include "fifth_effect/fifth_effect.hpp"
#include "planted_dem_support.hpp"
#include "tilth/calibration/reproduce/synthesize.hpp"

namespace {

using nlohmann::json;
constexpr double kPlantedBeta = 0.6;

// The paper's final values with its damping line, with the fifth effect at kPlantedBeta.
const char* kParameters = R"J({"E_c": 550000, "kappa": 2, "mu": 0.6, "pb_sigma": 20000, "pb_tau": 10000,
                               "pb_kn": 5000000, "pb_ks": 2500000, "damping_c0": 31.5, "damping_c1": -13.6,
                               "bond_rate_beta": 0.6})J";

// A synthesis spec on the four data specimens with 2% noise: one point per covariate value, each
// with the observables given.
json planted_spec(const std::string& kind, const json& scenario, const std::string& covariate,
                  const std::vector<double>& values, const json& observables, int noise_seed) {
  json spec = {{"format", "tilth.synthesis_spec/1"},
               {"name", "planted_rate_bond_strength_" + kind},
               {"description", "Synthetic reduced " + kind + " with rate-strengthening bonds (bond_rate_beta 0.6), the "
                               "tutorial's fifth effect, for its planted DEM test. NOT a measurement."},
               {"kind", kind},
               {"simulator", "dem." + kind},
               {"scenario", scenario},
               {"parameters", json::parse(kParameters)},
               {"noise", {{"relative", 0.02}}},
               {"seed", noise_seed},
               {"model_seeds", json::array({301, 302, 303, 304})},
               {"points", json::array()}};
  for (double v : values) {
    json point = {{"observables", observables}};
    point["covariates"][covariate] = v;
    spec["points"].push_back(point);
  }
  return spec;
}

json soil_bin_spec() {
  return planted_spec("soil_bin", {{"fidelity", "reduced"}, {"depth_m", 0.25}}, "speed_m_s", {0.8, 1.1, 1.5, 2.1, 2.8, 3.5},
                      json::array({"draft_N", "vertical_N"}), 5171);
}

json shear_box_spec() {
  return planted_spec("shear_box", {{"fidelity", "reduced"}}, "normal_stress_Pa", {10e3, 20e3, 30e3, 40e3},
                      json::array({"peak_shear_Pa", "residual_shear_Pa", "shear_stiffness_Pa_m"}), 5172);
}

json baseline_job() {
  return json::parse(R"J({
    "name": "the paper's damped model beside data planted with rate-strengthening bonds (the tutorial's fifth effect)",
    "datasets": [
      {"file": "soil_bin.json", "id": "soil_bin", "simulator": "dem.soil_bin", "replicates": 2},
      {"file": "shear_box.json", "id": "shear_box", "simulator": "dem.shear_box", "replicates": 2}],
    "parameters": {
      "E_c": {"bounds": [200000, 4000000], "scale": "log", "start": 550000},
      "kappa": 2, "mu": 0.6, "pb_kn": 5000000, "pb_ks": 2500000, "pb_sigma": 20000, "pb_tau": 10000,
      "damping_c0": 31.5, "damping_c1": -13.6},
    "optimiser": {"method": "lm", "max_evaluations": 10, "diff_step": 0.05},
    "seed": 7})J");
}

void write(const std::filesystem::path& file, const json& j) { std::ofstream(file) << j.dump(2) << "\n"; }

const planteddem::PlantedRun& shared() {
  static const planteddem::PlantedRun run = [] {
    using namespace tilth::calibration;
    register_fifth_effect();
    const auto dir = diagtest::temp_dir("planted_fifth_effect_dem");
    {
      auto exec = diagtest::executor();
      write(dir / "soil_bin.json", synthesize(soil_bin_spec(), "soil_bin_spec.json", "test", *exec).dataset);
      write(dir / "shear_box.json", synthesize(shear_box_spec(), "shear_box_spec.json", "test", *exec).dataset);
    }
    write(dir / "job.json", baseline_job());
    return planteddem::run_planted_job((dir / "job.json").string(), "rate_bond_strength", dir);
  }();
  return run;
}

}  // namespace

TEST(PlantedFifthEffectDem, BaselineMissesAndTheFifthEffectRanksFirst) {
  planteddem::expect_baseline_misses_and_effect_ranks_first(shared(), "rate_bond_strength");
}

TEST(PlantedFifthEffectDem, AddFallsToTheNoiseWithThePlantedValueInside) {
  const auto& r = shared();
  planteddem::expect_add_falls_to_the_noise_with_the_predicted_drop(r, "rate_bond_strength");
  planteddem::expect_planted_inside(r, kPlantedBeta);
}
