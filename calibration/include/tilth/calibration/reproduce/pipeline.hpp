#pragma once
// `tilth reproduce`: the paper's whole calibration story, driven by a plan (reproduce/plan.hpp).
//
//   1. verify every data file against the plan's checksums (before any simulation);
//   2. static stage: fit plan.static.free on the static data sets (shear box + triaxial);
//   3. dynamic baseline: fit plan.dynamic.free on the soil bin with the static values held and no
//      effect on (the paper's undamped model);
//   4. diagnosis of the baseline (diagnosis/diagnosis.hpp): which registered effect is missing;
//   5. add the effect (plan.diagnosis.add: "top" = the first ranked significant candidate; "best" =
//      that one and each runner-up whose order against it is not settled, each refitted and the
//      best refit kept; or a name) and refit its parameters with the dynamic free ones
//      (diagnosis/add_effect.hpp);
//   6. the report: every fitted value beside the paper's, with intervals, and the draft error per
//      speed before and after (reproduce/report.hpp).
// Layout of OUT: store/ (run store: cache and resume), static/, dynamic/ (fit directories; the
// diagnosis and dynamic/add_<effect>/ inside), report.json, report.md, report.html, plots/.
// All stages share one executor, so an interrupted run restarted with resume redoes no finished
// simulation (every optimiser is deterministic: the same requests come in the same order).
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "tilth/calibration/diagnosis/add_effect.hpp"
#include "tilth/calibration/diagnosis/diagnosis.hpp"
#include "tilth/calibration/fit/fit_result.hpp"
#include "tilth/calibration/fit/job.hpp"
#include "tilth/calibration/progress.hpp"
#include "tilth/calibration/reproduce/plan.hpp"
#include "tilth/calibration/simulation.hpp"

namespace tilth::calibration {

struct ReproduceOptions {
  std::string out_dir;               // required
  bool write_report = true;          // report.json/md/html in out_dir
  ProgressOptions progress;          // bar on a terminal, lines in CI, nothing when quiet
  std::function<void(const std::string&)> log;  // stage messages (may be empty)
};

struct Reproduction {
  ReproducePlan plan;
  Job static_job, dynamic_job;
  FitResult static_fit, baseline;
  // The diagnosis's own view: every data set at the baseline's values (plan diagnosis.datasets
  // "all"), or the dynamic job and baseline themselves ("dynamic").
  Job diagnosis_job;
  FitResult diagnosis_fit;
  Diagnosis diagnosis;
  bool effect_added = false;
  std::string effect;               // the effect added ("" if none was significant)
  AddEffectResult added;            // valid when effect_added
  // plan diagnosis.add "best": the other effects refitted because their order against the first was
  // not settled (Diagnosis::refit_to_settle), and which refit was kept and why.
  std::vector<std::string> also_refitted;
  std::string settle_finding;
  std::size_t simulations = 0;      // executed by this call (not cache hits)
  std::size_t cache_hits = 0;
  double simulation_wall_s = 0.0;   // summed wall time of the executed simulations
  double wall_s = 0.0;              // of the whole call
  nlohmann::json report;            // report.json ("format": "tilth.reproduction/1")
};

// The diagnosis job for plan diagnosis.datasets "all": every data set of the plan, the dynamic
// stage's free parameters, evaluated at the baseline's values (the static ones held), no priors:
// an effect that would change the static data as well is charged for it there.
nlohmann::json diagnosis_job_document(const ReproducePlan& plan, const FitResult& baseline);

// Runs the plan on `executor` (its store gives the cache and resume). Throws std::runtime_error
// (missing/modified file, failed stage) naming the file or stage.
Reproduction run_reproduction(const ReproducePlan& plan, Executor& executor, const ReproduceOptions& options);

// The job documents of the two stages (exposed for tests and for `tilth fit` users who want to run
// a stage by hand). The dynamic job holds the static fit's values; with the plan's
// dynamic.prior_from_static it also puts normal priors from the static fit on its free parameters.
nlohmann::json static_job_document(const ReproducePlan& plan);
nlohmann::json dynamic_job_document(const ReproducePlan& plan, const FitResult& static_fit);

}  // namespace tilth::calibration
