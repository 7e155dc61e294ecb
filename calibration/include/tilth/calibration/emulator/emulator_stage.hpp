#pragma once
// A stage fitted from designs of runs instead of finite differences (optimiser method
// "emulator"; CALIBRATION.md §6). A chaotic simulator's difference over a small step is the
// difference of two random draws; a design of runs spread over the box, with an emulator that
// carries the scatter as noise, learns the response from its spread instead.
//
//  1. Design: design_points parameter sets over the free parameters' unit box (a maximin Latin
//     hypercube, or Sobol points), each on its own specimens (specimens "fresh": seeds
//     job.seed + (kDesignSeedBlock + k)·block, block = the largest replicate count) or all on the
//     job's (specimens "common"). Every run goes through the executor and its run store, so a
//     stopped fit resumes with no finished run redone.
//  2. Emulator: one Gaussian process per data point (gaussian_process.hpp), its noise the runs'
//     replicate error plus a learned nugget; a leave-one-out check per point.
//  3. Fit on the emulator: the posterior mode (emulator_likelihood.hpp) and its Laplace
//     covariance from the Gauss–Newton information of the emulator's mean.
//  4. Sequential refinement: waves of wave_points sets where the posterior is (the mode, then
//     maximin points among candidates within ½ χ²_p(0.999) of the mode's −ln posterior), until no
//     mode or 95% half-width moves by more than interval_tolerance of its half-width, or the
//     budget (max_evaluations sets, budget_runs DEM runs) is spent.
//  5. Confirmation: confirm_sets prediction sets of the DEM at the mode, on specimens of their
//     own, against the emulator's prediction there; a disagreement beyond their errors is a
//     finding (χ² over the points, p < 0.01).
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tilth/calibration/emulator/emulator_likelihood.hpp"
#include "tilth/calibration/fit/job.hpp"
#include "tilth/calibration/fit/objective.hpp"
#include "tilth/calibration/fit/optimisers.hpp"

namespace tilth::calibration {

// Design specimens start this many seed blocks past the job's seed: past the blocks of the fit,
// its scatter probes (at most 100) and the diagnosis.
inline constexpr std::uint64_t kDesignSeedBlock = 1000;

// The option defaults for p free parameters: the first design, a wave, and the parameter sets in
// all (design and four waves, unless max_evaluations says otherwise).
std::size_t emulator_design_points(const OptimiserOptions& o, std::size_t p);
std::size_t emulator_wave_points(const OptimiserOptions& o, std::size_t p);
std::size_t emulator_max_sets(const OptimiserOptions& o, std::size_t p);

// What an emulator stage with p free parameters may spend, each parameter set costing `per_set`
// DEM runs: the first design and the most parameter sets (design, waves; the confirmation apart).
struct EmulatorBudget {
  std::size_t design = 0, wave = 0, max_sets = 0, confirm_sets = 0;
};
// Throws std::invalid_argument naming `where` (job and field) when the design is too small for p,
// `budget_runs` cannot buy the design and its confirmation, or max_evaluations is below the design.
EmulatorBudget emulator_budget(const OptimiserOptions& o, std::size_t p, std::size_t per_set, const std::string& where);

struct EmulatorConfirmation {
  std::vector<Prediction> dem;          // per point: the mean of confirm_sets prediction sets
  std::vector<GpPrediction> emulator;   // per point at the mode
  std::vector<double> z;                // (dem − emulator)/√(v + scatter/sets)
  double chi2 = 0.0, p_value = 1.0;
  bool agrees = true;                   // p ≥ 0.01
};

struct EmulatorStage {
  OptimiserOutcome outcome;             // u = the posterior mode
  std::vector<std::vector<double>> runs_u;  // every design run, unit box
  std::vector<Predictions> runs;        // their predictions, in the same order
  PointEmulators emulators;             // fitted on all of them
  std::vector<double> y, sigma;         // the stage's data
  std::vector<PriorTerm> priors;
  EmulatorConfirmation confirmation;
  std::vector<std::string> findings;    // what the user must know: failed checks, disagreement
  nlohmann::json report;                // design, waves, emulators, confirmation (fit.json "emulator")
  std::size_t dem_runs = 0;             // simulation requests the stage issued
};

// Runs the stage on `objective` (its job, space, data and executor). Throws InputError-like
// std::invalid_argument naming the job and field when the design or budget is too small for the
// free parameters, std::runtime_error when a point's runs all fail.
EmulatorStage run_emulator_stage(StageObjective& objective, const Job& job, const std::string& field,
                                 const OptimiserOptions& options);

// The likelihood of the stage's parameters on its emulators.
EmulatorLikelihood stage_likelihood(const EmulatorStage& stage);

}  // namespace tilth::calibration
