#pragma once
// A candidate tested through a design of runs, not finite differences (CALIBRATION.md §6).
//
// On a chaotic simulator (the DEM) a sensitivity at one step is the difference of two random
// draws, and a score test built on it ranks effects by noise. Here the candidate's joint job
// (joint_job.hpp: the fit's free parameters and the candidate's, one stage over all data) is fitted
// on the emulator path: a space-filling design over the joint box, Gaussian-process emulators that
// carry the scatter as noise, refinement waves and a confirmation run of the model at the mode
// (emulator_stage.hpp). One wave more on the candidate's neutral face (the nested mode and the
// nested versions of the best design runs) pins the emulator down there as well, since the waves
// gather where the joint posterior is. On that emulator the nested model, the candidate at
// neutral, has its own mode; the likelihood-ratio statistic
//     T = 2 (−ln p(neutral mode) + ln p(full mode))
// (each point weighed alike at both modes, divided by the full mode's misfit per degree of freedom
// when that exceeds 1: design_test.cpp says why) is χ²(q) under "the candidate is absent", or
// chi-bar-squared when neutral sits on a bound of the
// candidate's range (restriction.hpp, the weights from the emulator's information at the nested
// mode). The predicted drop is the weighted SS the fit's points would show at the nested mode less
// at the full one (the emulator's mean, its variance and a confirmation's scatter); the
// joint fit, confirmed on the model, is what `tilth diagnose --add` then reports (the same job on
// the same design: the run store serves its runs).
#include <cstddef>
#include <string>
#include <vector>

#include "tilth/calibration/diagnosis/diagnosis.hpp"
#include "tilth/calibration/effects/effect.hpp"
#include "tilth/calibration/fit/fit_result.hpp"
#include "tilth/calibration/fit/job.hpp"
#include "tilth/calibration/simulation.hpp"

namespace tilth::calibration {

// The optimiser of a design test and of its refit: the job's own when its top level is on the
// emulator path, else the last emulator stage's, else the emulator path's defaults.
OptimiserOptions design_test_optimiser(const Job& job);

// Whether a diagnosis of this job tests through designs when its method is "auto": any of its
// stages (or its top level) is fitted on the emulator path.
bool job_uses_emulator(const Job& job);

struct DesignTest {
  FitResult fit;                       // the joint fit on the emulator, its points the confirmation's runs
  double statistic = 0.0;              // T above (≥ 0), in units of `scale`
  double scale = 1.0;                  // max(1, the full mode's χ² on the emulator per degree of freedom)
  double chi2_nested = 0.0, chi2_full = 0.0;  // the weighted SS a fit's points would show at the two modes (design_test.cpp)
  std::vector<double> chi_bar_weights; // the null law of T (w_q = 1: χ²(q))
  double p_value = 1.0;
  std::vector<double> estimate;        // the candidate's parameters at the full mode
  std::size_t parameter_sets = 0;      // the design and its waves
  std::size_t simulations = 0;         // model runs the joint fit issued
  bool confirmation_agrees = true;
  double confirmation_p = 1.0;
  std::vector<std::string> findings;   // the joint fit's own (a failed leave-one-out check, a disagreement)
};

// `joint` from joint_job(); its optimiser is replaced by design_test_optimiser(joint). Throws what
// run_fit throws (a budget too small names the job and field; every run of a point failing is a
// std::runtime_error).
DesignTest run_design_test(const Job& joint, const Effect& candidate, Executor& executor);

// The diagnosis's candidates (sources[i] describes d.candidates[i]) tested through designs, each
// not already in the model: its joint fit and likelihood-ratio test, put into the candidate's
// score-test fields (LM = T, p, ΔBIC = −T + q ln n, predicted drop, the estimate as one-step and
// start) and its `design` account. A design test that throws leaves its candidate "untested" with
// the reason. Adds the design tests' runs to d.simulations.
void test_candidates_by_designs(Diagnosis& d, const std::vector<Effect>& sources, const Job& job, const FitResult& fit,
                                Executor& executor);

// The drop in weighted SS from `before`'s points to `after`'s, both means of model runs on specimens
// of their own, and the sd of that difference from their scatter alone (each point's prediction
// error): Var(r²) = 4 μ² κ + 2 κ², κ = se²/(σ² + se²), μ² estimated by r² − κ (at least 0),
// summed over both fits' points.
struct ConfirmedDrop {
  double drop = 0.0, sd = 0.0;
  int points = 0;
};
ConfirmedDrop confirmed_drop(const FitResult& before, const FitResult& after);

// A candidate significant on its emulator stays significant only when its joint fit's
// confirmation, run on the model, fell below the baseline's by more than kConfirmZ times that
// drop's sd: the emulator's mean errors let a candidate's freedom find a better fit that the model
// does not have (design_candidates.cpp says what was measured). Demoted ones say so in their
// reason. One-sided 5%: a second test on specimens of its own, beside the emulator's at 1%.
inline constexpr double kConfirmZ = 1.645;
void require_confirmed_drops(Diagnosis& d);

// Through designs every significant candidate has been fitted the whole way, so `--add best` refits
// each (the run store serves their runs) and keeps the one whose confirmed refit fits best, rather
// than trusting the emulator's order (design_candidates.cpp).
void settle_by_refits(Diagnosis& d);

}  // namespace tilth::calibration
