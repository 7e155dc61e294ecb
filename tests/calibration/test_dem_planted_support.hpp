#pragma once
// The planted-effect acceptance of issue 6 on the DEM itself: reduced-fidelity data with ONE
// registered effect on at a stated strength (experiments_data/planted/, see its README), the
// undamped, effect-free baseline at the static values (the paper's; E_c re-tunable, as
// `tilth reproduce` diagnoses; four specimens per soil-bin prediction, seeds 7-10), then the
// diagnosis and `--add` with the reproduction plan's dynamic optimiser (LM, 10 evaluations,
// difference step 0.05).
// Acceptance: the baseline misses; the planted effect ranks first, significant (Bonferroni
// p < 0.01); after adding it the RMS whitened residual is <= 1.5 and the actual drop is within a
// factor of two of the predicted one. Nothing here is tuned to these data: the job is the
// reproduction's, the rules are the diagnosis's own.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "tilth/calibration/builtin_simulators.hpp"
#include "tilth/calibration/diagnosis/add_effect.hpp"
#include "tilth/calibration/diagnosis/diagnosis.hpp"
#include "tilth/calibration/executors.hpp"
#include "tilth/calibration/fit/fit.hpp"
#include "tilth/calibration/fit/job.hpp"

namespace planted {

// stem: the data files experiments_data/planted/planted_<stem>_{soil_bin,shear_box}.json.
inline void run_planted_case(const std::string& effect, const std::string& stem) {
  using namespace tilth::calibration;
  namespace fs = std::filesystem;
  register_builtin_simulators();
  const fs::path dir = fs::temp_directory_path() / ("tilth_planted_" + effect + "_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string data = std::string(TILTH_SOURCE_DIR) + "/experiments_data/planted/planted_" + stem;
  const nlohmann::json job_doc = {
      {"name", "undamped baseline beside planted " + effect + " data"},
      {"datasets",
       {{{"file", data + "_soil_bin.json"}, {"id", "soil_bin"}, {"simulator", "dem.soil_bin"}, {"replicates", 4}},
        {{"file", data + "_shear_box.json"}, {"id", "shear_box"}, {"simulator", "dem.shear_box"}}}},
      {"parameters",
       {{"E_c", {{"bounds", {2e5, 4e6}}, {"scale", "log"}, {"start", 5.5e5}}},
        {"kappa", 2.0}, {"mu", 0.6}, {"pb_kn", 5e6}, {"pb_ks", 2.5e6}, {"pb_sigma", 2e4}, {"pb_tau", 1e4}}},
      {"optimiser", {{"method", "lm"}, {"max_evaluations", 10}, {"diff_step", 0.05}}},
      {"seed", 7}};
  std::ofstream(dir / "job.json") << job_doc.dump(2);
  const Job job = load_job((dir / "job.json").string());
  ExecutorOptions eo;
  eo.threads = 2;
  eo.quiet = true;
  auto exec = make_executor(eo);

  const FitResult fit = evaluate_fit(job, *exec);
  std::cout << effect << ": baseline E_c " << fit.values().at("E_c") << ", chi2 " << fit.chi2 << " on " << fit.dof
            << " dof, p " << fit.p_value << "\n";
  EXPECT_LT(fit.p_value, 1e-4) << "the baseline must miss data with " << effect << " on";

  const Diagnosis d = diagnose(job, fit, *exec);
  std::cout << diagnosis_summary_text(d);
  const auto top = std::find_if(d.candidates.begin(), d.candidates.end(), [](const Candidate& c) { return c.rank == 1; });
  ASSERT_NE(top, d.candidates.end());
  EXPECT_EQ(top->effect, effect);
  EXPECT_TRUE(top->significant);
  EXPECT_LT(top->p_bonferroni, 0.01);
  for (const auto& k : d.candidates) EXPECT_LE(k.evaluations, 2 * k.parameters.size()) << k.effect;

  const AddEffectResult a = add_effect(job, fit, effect, *exec);
  std::cout << before_after_markdown(a);
  EXPECT_LE(a.after.rms, 1.5) << effect;
  EXPECT_LT(a.after.rms, a.before.rms);
  EXPECT_GT(a.drop_ratio, 0.5) << effect;
  EXPECT_LT(a.drop_ratio, 2.0) << effect;
  fs::remove_all(dir);
}

}  // namespace planted
