#pragma once
// Runs a job: every stage with its optimiser, then the final Jacobian (one parallel batch of
// central differences), uncertainty and identifiability over all data and all parameters free
// in any stage.
#include <functional>
#include <string>

#include "tilth/calibration/fit/fit_result.hpp"
#include "tilth/calibration/fit/job.hpp"
#include "tilth/calibration/simulation.hpp"

namespace tilth::calibration {

struct EmulatorStage;
class StageObjective;

struct FitProgress {
  std::string stage;
  int evaluation = 0;       // parameter sets evaluated so far in this stage
  int max_evaluations = 0;  // budget of the stage
  double objective = 0, best = 0;
};

struct FitOptions {
  // Called after each evaluated parameter set (from the calling thread); may be empty.
  std::function<void(const FitProgress&)> progress;
  // Called after each emulator stage with the stage and its objective (may be empty): the
  // diagnosis through designs reads the nested model's likelihood off the joint fit's emulator.
  std::function<void(const EmulatorStage&, StageObjective&)> emulator_stage;
};

// Runs every stage in order. Throws std::invalid_argument naming the job and field before any
// run when an emulator stage's design or budget cannot hold its free parameters.
FitResult run_fit(const Job& job, Executor& executor, const FitOptions& options = {});

// The emulator stages' designs against their budgets (check_emulator_budgets throws as run_fit
// does); `tilth validate` reports the same faults.
void check_emulator_budgets(const Job& job);

// The fit result at the job's start values without optimising: predictions, residuals, χ² and
// the Jacobian over its free parameters. For a joint view of data sets fitted in separate stages
// (the reproduction's diagnosis tests each effect against every data set).
FitResult evaluate_fit(const Job& job, Executor& executor);

}  // namespace tilth::calibration
