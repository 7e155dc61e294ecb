// The paper's story on the DEM itself (issue 6, issue 7), on the committed reduced soil-bin data
// (experiments_data/reference/soil_bin_reduced.json: the paper's final values WITH c(v) =
// max(0, 31.5 - 13.6 v), each draft the mean of four specimens, seeds 101-104). The static values
// are held at the paper's (the static stage is tested on its own); the undamped baseline fits E_c
// with four specimens per prediction (seeds 7-10, none of the data's). It must under-predict the
// low-speed draft, not the high-speed one, and the diagnosis must find damping_line significant
// with a positive one-step c0, first or indistinguishable from the first. Seen beside the committed shear-box data (as
// `tilth reproduce` diagnoses, at the static values), the damping line must rank first too. About
// 570 reduced cuts (label slow).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "tilth/calibration/builtin_simulators.hpp"
#include "tilth/calibration/diagnosis/diagnosis.hpp"
#include "tilth/calibration/executors.hpp"
#include "tilth/calibration/fit/fit.hpp"
#include "tilth/calibration/fit/job.hpp"

using namespace tilth::calibration;
namespace fs = std::filesystem;

TEST(DemSoilBinStory, UndampedBaselineUnderPredictsLowSpeedAndDampingLineIsSignificant) {
  register_builtin_simulators();
  const fs::path dir = fs::temp_directory_path() / ("tilth_dem_story_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string data = std::string(TILTH_SOURCE_DIR) + "/experiments_data/reference/soil_bin_reduced.json";
  const nlohmann::json job_doc = {
      {"name", "undamped baseline on the reduced DEM soil bin"},
      {"datasets", {{{"file", data}, {"id", "soil_bin"}, {"simulator", "dem.soil_bin"}, {"replicates", 4}}}},
      {"parameters",
       {{"E_c", {{"bounds", {2e5, 4e6}}, {"scale", "log"}, {"start", 5.5e5}, {"prior", {{"mean", 5.5e5}, {"sd", 1.1e4}}}}},
        {"kappa", 2.0}, {"mu", 0.6}, {"pb_kn", 5e6}, {"pb_ks", 2.5e6}, {"pb_sigma", 2e4}, {"pb_tau", 1e4}}},
      {"optimiser", {{"method", "lm"}, {"max_evaluations", 2}}},
      {"seed", 7}};
  std::ofstream(dir / "job.json") << job_doc.dump(2);
  const Job job = load_job((dir / "job.json").string());
  ExecutorOptions eo;
  eo.threads = 2;
  eo.quiet = true;
  auto exec = make_executor(eo);
  const FitResult fit = run_fit(job, *exec);
  ASSERT_EQ(fit.points.size(), 6u);
  for (const auto& p : fit.points) ASSERT_TRUE(p.ok) << p.label;
  std::cout << "baseline E_c " << fit.values().at("E_c") << "; draft error per speed:";
  for (const auto& p : fit.points) std::cout << " " << p.covariates.at("speed_m_s") << ": " << 100 * (p.prediction / p.measured - 1) << "%";
  std::cout << "\n";
  // Under-prediction at 0.8 and 1.1 m/s (c = 20.6 and 16.5 Ns/m there), beyond 3 σ each.
  for (std::size_t i : {0u, 1u}) {
    EXPECT_GT(fit.points[i].residual, 3.0) << fit.points[i].label;
    EXPECT_LT(fit.points[i].prediction, 0.9 * fit.points[i].measured) << fit.points[i].label;
  }
  // Above 2.32 m/s the line is clamped at zero: the undamped model has nothing to miss there.
  for (std::size_t i : {4u, 5u}) EXPECT_LT(std::fabs(fit.points[i].residual), 2.0) << fit.points[i].label;

  const Diagnosis d = diagnose(job, fit, *exec);
  const auto top = std::find_if(d.candidates.begin(), d.candidates.end(), [](const Candidate& c) { return c.rank == 1; });
  ASSERT_NE(top, d.candidates.end());
  for (const auto& c : d.candidates)
    std::cout << c.effect << ": rank " << c.rank << ", p " << c.test.p_value << ", Bonferroni " << c.p_bonferroni << ", "
              << c.status << ", delta BIC " << c.test.delta_bic
              << (c.tested_against_best ? ", p beyond best " + std::to_string(c.p_beyond_best) + ", best beyond it " +
                                              std::to_string(c.p_best_beyond)
                                        : std::string())
              << "\n";
  // The damping line explains the misfit significantly and switches on (c0 > 0). Before the
  // score test counted the noise of the chaotic sensitivities (score_test.hpp, SensitivityNoise),
  // rolling resistance ranked first here (ΔBIC −40.5 against −37.5) on scatter that correlated
  // with the low-speed miss by chance. Once rolling's difference is measured at a step that rises
  // above that scatter (signature.hpp: 0.01 → 0.05), it genuinely raises the low-speed draft too:
  // measured damping −9.8 (Bonferroni p 0.005), rolling −12.5, and neither explains a significant
  // part beyond the other (damping beyond rolling p 0.15, rolling beyond damping p 0.85). On draft
  // alone the two cannot be told apart, and the diagnosis must say so if it does not rank damping
  // first; the shear box below separates them.
  const auto damping = std::find_if(d.candidates.begin(), d.candidates.end(), [](const Candidate& c) { return c.effect == "damping_line"; });
  ASSERT_NE(damping, d.candidates.end());
  EXPECT_EQ(damping->status, "ranked");
  EXPECT_TRUE(damping->significant);
  EXPECT_LT(damping->p_bonferroni, 0.01);
  EXPECT_GT(damping->parameters.at(0).one_step, 0.0) << "the one-step c0 switches damping on";
  EXPECT_TRUE(damping->rank == 1 || damping->indistinguishable_from_best)
      << "damping_line is rank " << damping->rank << " and distinguishable from " << top->effect;
  EXPECT_TRUE(top->significant);

  // The same baseline beside the shear box it must also match, as `tilth reproduce` diagnoses it:
  // rolling resistance also raises the shear strength, which the static values already match, and
  // the score test charges it for that; the damping line (a function of tool speed) does not act
  // in the shear box. E_c is re-tunable; the static values stay held.
  nlohmann::json joint_doc = job_doc;
  joint_doc["name"] = "the undamped baseline beside the reduced shear box";
  joint_doc["datasets"].push_back({{"file", std::string(TILTH_SOURCE_DIR) + "/experiments_data/reference/shear_box_reduced.json"},
                                   {"id", "shear_box"},
                                   {"simulator", "dem.shear_box"}});
  // At the static values, as `tilth reproduce` diagnoses (its baseline hardly moves E_c off the
  // static fit): this soil-bin-only baseline's E_c is the best of three chaotic draws, 6% off.
  // The difference step of the reduced plan (0.05), which rises above the four-specimen scatter.
  joint_doc["parameters"]["E_c"] = {{"bounds", {2e5, 4e6}}, {"scale", "log"}, {"start", 5.5e5}};
  joint_doc["optimiser"] = {{"method", "lm"}, {"max_evaluations", 2}, {"diff_step", 0.05}};
  std::ofstream(dir / "joint.json") << joint_doc.dump(2);
  const Job joint = load_job((dir / "joint.json").string());
  const FitResult jf = evaluate_fit(joint, *exec);
  const Diagnosis dj = diagnose(joint, jf, *exec);
  for (const auto& c : dj.candidates)
    std::cout << "joint: " << c.effect << ": rank " << c.rank << ", p " << c.test.p_value << ", Bonferroni " << c.p_bonferroni
              << ", " << c.status << ", delta BIC " << c.test.delta_bic << (c.reason.empty() ? "" : "; " + c.reason) << "\n";
  const auto jtop = std::find_if(dj.candidates.begin(), dj.candidates.end(), [](const Candidate& c) { return c.rank == 1; });
  ASSERT_NE(jtop, dj.candidates.end());
  EXPECT_EQ(jtop->effect, "damping_line");
  EXPECT_TRUE(jtop->significant);
  EXPECT_LT(jtop->p_bonferroni, 0.01);
  fs::remove_all(dir);
}
