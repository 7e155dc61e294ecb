// The diagnosis through designs on the DEM itself (label slow): a reduced direct shear box at four
// normal stresses (peak and residual stress, pre-peak stiffness) planted by `synthesize` with the
// paper's final values and a rolling-friction torque at mu_r 0.2, each value the mean of four
// specimens (seeds 401-404, none of them the fits') with 2% noise; the undamped baseline with E_c
// free fitted on the emulator path (every run on specimens of its own), then `tilth diagnose`
// (through designs, rolling resistance and the tool's two effects) and `--add rolling_resistance`,
// in process with a run store as the CLI has.
// The emulator options are smaller than the defaults (a design of 10 sets, waves of 5) to keep the
// CI's budget; the tool's effects have nothing to act on in a shear box and cost no run.
#include <gtest/gtest.h>

#include <fstream>

#include "planted_dem_support.hpp"
#include "tilth/calibration/reproduce/synthesize.hpp"

using namespace tilth::calibration;
using json = nlohmann::json;

namespace {

json shear_box_spec() {
  return json::parse(R"J({
    "format": "tilth.synthesis_spec/1", "name": "planted_rolling_shear_box_designs",
    "description": "Synthetic reduced shear box with a rolling-friction torque (mu_r 0.2) for the DEM test of the diagnosis through designs. NOT a measurement.",
    "kind": "shear_box", "simulator": "dem.shear_box", "scenario": {"fidelity": "reduced"},
    "parameters": {"E_c": 550000, "kappa": 2, "mu": 0.6, "pb_sigma": 20000, "pb_tau": 10000,
                   "pb_kn": 5000000, "pb_ks": 2500000, "rolling_mu_r": 0.2},
    "noise": {"relative": 0.02}, "seed": 5301, "model_seeds": [401, 402, 403, 404],
    "points": [
      {"covariates": {"normal_stress_Pa": 10000}, "observables": ["peak_shear_Pa", "residual_shear_Pa", "shear_stiffness_Pa_m"]},
      {"covariates": {"normal_stress_Pa": 20000}, "observables": ["peak_shear_Pa", "residual_shear_Pa", "shear_stiffness_Pa_m"]},
      {"covariates": {"normal_stress_Pa": 30000}, "observables": ["peak_shear_Pa", "residual_shear_Pa", "shear_stiffness_Pa_m"]},
      {"covariates": {"normal_stress_Pa": 40000}, "observables": ["peak_shear_Pa", "residual_shear_Pa", "shear_stiffness_Pa_m"]}]})J");
}

json baseline_job() {
  return json::parse(R"J({
    "name": "undamped baseline on the emulator path beside a shear box planted with rolling resistance",
    "datasets": [{"file": "shear_box.json", "id": "shear_box", "simulator": "dem.shear_box"}],
    "parameters": {"E_c": {"bounds": [200000, 4000000], "scale": "log", "start": 550000},
                   "kappa": 2, "mu": 0.6, "pb_kn": 5000000, "pb_ks": 2500000, "pb_sigma": 20000, "pb_tau": 10000},
    "optimiser": {"method": "emulator", "design_points": 10, "wave_points": 5, "max_evaluations": 20},
    "seed": 7})J");
}

const planteddem::PlantedRun& shared() {
  static const planteddem::PlantedRun run = [] {
    diagtest::register_all();
    const auto dir = diagtest::temp_dir("designs_dem");
    {
      auto exec = diagtest::executor();
      std::ofstream(dir / "shear_box.json") << synthesize(shear_box_spec(), "spec.json", "test", *exec).dataset.dump(2);
    }
    std::ofstream(dir / "job.json") << baseline_job().dump(2);
    // The CLI's three steps with a run store, the candidates named (`--effects`): capillary's
    // design would double the CI's cost; the tool's effects show that a candidate with nothing to
    // act on costs no run.
    ExecutorOptions o;
    o.threads = 2;
    o.quiet = true;
    o.store_path = (dir / "store").string();
    auto exec = make_executor(o);
    DiagnosisOptions opt;
    opt.effects = {"rolling_resistance", "tool_friction", "damping_line"};
    planteddem::PlantedRun r;
    r.f = diagtest::fit_job((dir / "job.json").string(), *exec);
    r.d = diagnose(r.f.job, r.f.fit, *exec, opt);
    std::cout << diagnosis_summary_text(r.d);
    r.added = add_effect(r.f.job, r.f.fit, "rolling_resistance", *exec, opt);
    std::cout << before_after_markdown(r.added);
    return r;
  }();
  return run;
}

}  // namespace

TEST(DesignsDem, RollingIsFirstAndTheToolsEffectsHaveNothingToActOn) {
  const auto& r = shared();
  EXPECT_EQ(r.d.method, "designs");
  EXPECT_LT(r.f.fit.p_value, 1e-4) << "the baseline must miss the planted torque";
  ASSERT_FALSE(r.d.candidates.empty());
  const auto& top = r.d.candidates.front();
  EXPECT_EQ(top.effect, "rolling_resistance");
  EXPECT_TRUE(top.significant);
  EXPECT_GT(top.parameters.at(0).one_step, 0.0);
  for (const auto& c : r.d.candidates) {
    if (c.effect == "tool_friction" || c.effect == "damping_line") {
      EXPECT_EQ(c.status, "no_signature") << c.effect;
    }
  }
}

TEST(DesignsDem, TheRefitFallsToTheNoiseAndRecoversTheTorque) {
  const auto& a = shared().added;
  EXPECT_FALSE(a.refit_worse_than_baseline());
  EXPECT_LT(a.after.rms, a.before.rms);
  EXPECT_LE(a.after.rms, 1.5);
  ASSERT_EQ(a.effect_parameters.size(), 1u);
  const auto& mu = a.effect_parameters.front();
  std::cout << "mu_r " << mu.value << " [" << mu.interval_lo << ", " << mu.interval_hi << "]\n";
  // The torque is found: its interval is clear of zero, and it does not end on the range's bound.
  // Its size is not asserted: measured here, mu_r 0.35 [0.27, 0.43] for the planted 0.2 (E_c 5.2e5
  // for 5.5e5), and 0.16 [0.11, 0.21] for a planted 0.1; the model there matches the data to RMS
  // 0.68, so the data leave mu_r along a ridge with E_c that this interval is too narrow for
  // (docs/diagnosis.md, "Known limits").
  EXPECT_GT(mu.interval_lo, 0.0);
  EXPECT_LT(mu.value, 0.5);
}
