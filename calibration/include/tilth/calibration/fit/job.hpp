#pragma once
// A fitting job (JSON, schema in docs/job-file.md): data sets, simulator and scenario
// defaults, parameter space, laws, optimiser, robust loss, seed, uncertainty options and stages.
// load_job validates everything (collecting every fault, naming file and field) BEFORE any
// simulation can run.
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "tilth/calibration/data/dataset.hpp"
#include "tilth/calibration/params/laws.hpp"
#include "tilth/calibration/params/parameters.hpp"

namespace tilth::calibration {

enum class LossType { none, huber, cauchy };

struct LossOptions {
  LossType type = LossType::none;
  double scale = 1.0;  // in units of the whitened residual (σ)
};

// "optimiser" block. Unknown option names are faults. Options and their defaults:
//   method          bobyqa | sbplx | lm | global                        (bobyqa)
//   max_evaluations parameter sets evaluated, all methods              (200 · max(1,p)... see .cpp)
//   xtol            stop when the unit-box step is below this (bobyqa, sbplx, lm)  (1e-4)
//   ftol            relative objective change to stop (bobyqa, sbplx, lm)          (1e-8)
//   initial_step    unit-box initial step (bobyqa, sbplx)                          (0.15)
//   diff_step       unit-box central-difference step (lm, and the final Jacobian)  (0.02)
//   points          space-filling start points (global)                            (8·p)
//   design          lhs | sobol (global)                                            (lhs)
//   local           bobyqa | sbplx | lm, local polish after the design (global)     (bobyqa)
// method "emulator" (a design of runs, a Gaussian-process emulator per data point, the fit on
// it; emulator/emulator_stage.hpp) takes design (lhs: maximin Latin hypercube | sobol),
// max_evaluations (parameter sets in all, design and waves; default design + 4 waves) and:
//   design_points   runs of the first design                                      (max(10 p, 12))
//   wave_points     runs added per refinement wave where the posterior is           (max(4 p, 6))
//   design_points_per_parameter, wave_points_per_parameter: the same as k·p (design at
//                   least p + 3, waves at least 3), for a job whose candidates' joint fits
//                   (the diagnosis through designs) have different p           (none)
//   budget_runs     DEM runs in all, confirmation included (caps max_evaluations)   (none)
//   specimens       fresh: each parameter set on its own specimens, so the emulator
//                   learns the mean over packings | common: every set on the job's  (fresh)
//   confirm_sets    prediction sets at the fitted point that confirm the emulator  (2)
//   interval_tolerance  refinement stops when no mode or 95% half-width moves by more
//                   than this fraction of its half-width                            (0.1)
struct OptimiserOptions {
  std::string method = "bobyqa";
  int max_evaluations = 0;  // 0 → method default
  double xtol = 1e-4;
  double ftol = 1e-8;
  double initial_step = 0.15;
  double diff_step = 0.02;
  int points = 0;           // 0 → 8·p
  std::string design = "lhs";
  std::string local = "bobyqa";
  int design_points = 0;      // 0 → max(10 p, 12)
  int wave_points = 0;        // 0 → max(4 p, 6)
  int design_points_per_parameter = 0;  // 0 → design_points' rule
  int wave_points_per_parameter = 0;    // 0 → wave_points' rule
  int budget_runs = 0;        // 0 → no cap beyond max_evaluations
  std::string specimens = "fresh";
  int confirm_sets = 2;
  double interval_tolerance = 0.1;
};

// "uncertainty" block:
//   scale_by_chi2   multiply the covariance by σ̂² = χ²/(n − p) (Σ not absolute)   (false)
//   birge_ratio     multiply the covariance by max(1, χ²/(n − p)): Σ is stated, but a fit whose
//                   misfit exceeds it (a chaotic model's scatter between neighbouring parameter
//                   sets, a model error) widens its intervals by √(χ²/dof); never narrows them.
//                   The diagnosis keeps σ² = 1 (the stated Σ).                      (false)
//   rank_tolerance  relative singular value below which a direction is null        (1e-6)
struct UncertaintyOptions {
  bool scale_by_chi2 = false;
  bool birge_ratio = false;
  double rank_tolerance = 1e-6;
  // The factor these rules put on a covariance from χ² on dof degrees of freedom (1 when dof ≤ 0).
  double covariance_factor(double chi2, int dof) const;
};

struct JobDataSet {
  std::string id;            // "id" field or the file stem; stages refer to it
  std::string file;          // absolute path
  std::string simulator;     // per-data-set simulator (defaults to the job's)
  nlohmann::json scenario;   // job scenario ⊕ data set "scenario" ⊕ this entry's "scenario"
  // Independent specimens (seeds job.seed, job.seed+1, ...) averaged per prediction. A chaotic DEM
  // run is one draw of its scatter; the mean of k draws has 1/sqrt(k) of it, and its standard
  // error is measured from the k draws (see models/evaluate.hpp).
  int replicates = 1;
  // How many of the replicates must succeed for a point to be predicted (their mean); 0 = all.
  // A failed cut (no steady state) otherwise fails its point, and with it the whole evaluation:
  // the more replicates, the more often (16 replicates x 6 speeds: 3 of 10 LM evaluations).
  int min_replicates = 0;
  // After the fit, the prediction at θ̂ is re-run on this many further sets of specimens (seeds
  // job.seed + (2 + j)·replicates: past the fit's block and the diagnosis's), and each point's
  // scatter between them, over √replicates, joins its error in the intervals whenever it exceeds
  // the prediction's own standard error. Why: a chaotic DEM run is one draw, and a nearby
  // parameter set is another, so a single specimen's within-run error understates how far the
  // objective jumps between neighbouring θ (the static stage's intervals missed the truth).
  // 0 = off (deterministic models need none).
  int scatter_probes = 0;
  DataSet data;
};

// The "uncertainty" block, shared by jobs and reproduction plans: valid values are stored in `out`;
// each bad one is returned as {field, what was expected}, for the caller to report at its own path.
std::vector<std::pair<std::string, std::string>> read_uncertainty_fields(const nlohmann::json& u, UncertaintyOptions& out);

// The specimen fields of a data-set entry, shared by jobs and reproduction plans: "replicates"
// (1 to 1000), "min_replicates" (2 to replicates) and "scatter_probes" (0 to 100). Valid values are
// stored; each bad one is returned as {field, what was expected}, for the caller to report at its
// own path.
struct SpecimenFields {
  int& replicates;
  int& min_replicates;
  int& scatter_probes;
};
std::vector<std::pair<std::string, std::string>> read_specimen_fields(const nlohmann::json& entry, SpecimenFields out);
// The inverse: writes the fields that differ from their defaults into a data-set entry.
void write_specimen_fields(nlohmann::json& entry, int replicates, int min_replicates, int scatter_probes);

enum class StageType { fit, per_point_then_line };

// A stage fits `free` on `datasets`; every other parameter is held at its current value (start,
// or the value fitted by an earlier stage). per_point_then_line (the paper's way for c(v)): for
// each distinct value of `covariate`, a 1-D fit of the line's level c (intercept = c, slope = 0)
// on that value's points, then a weighted least-squares line c = intercept + slope·x through the
// per-value c's (values within 2 se of the clamp
// bound max(0, lower) are left out: the clamped line is flat there).
struct Stage {
  std::string name;
  StageType type = StageType::fit;
  std::vector<std::string> datasets;  // ids; empty = all
  std::vector<std::string> free;      // fit: the free parameters
  OptimiserOptions optimiser;
  // per_point_then_line:
  std::string intercept, slope, covariate;
};

struct Job {
  std::string path;              // absolute path of the job file
  std::string name;
  std::string simulator;         // default simulator
  nlohmann::json scenario;       // default scenario
  std::vector<JobDataSet> datasets;
  ParameterSpace parameters;
  std::vector<Law> laws;
  OptimiserOptions optimiser;
  LossOptions loss;
  UncertaintyOptions uncertainty;
  std::uint64_t seed = 1;
  std::vector<Stage> stages;     // empty → one fit stage over all data and all free parameters
  nlohmann::json raw;            // the job as written

  // Total number of data points over all data sets, in data order.
  std::size_t n_points() const;
  // Resolved job as JSON: absolute data paths, defaults filled in (written to DIR/job.json).
  nlohmann::json to_json() const;
};

// Every fault in a job document; data sets named by the job are loaded and validated too.
std::vector<Fault> validate_job(const nlohmann::json& doc, const std::string& file);
Job load_job(const std::string& path);   // throws InputError with every fault
Job job_from_json(const nlohmann::json& doc, const std::string& file);

// "data set" or "job": what `tilth validate` sees in a JSON document.
enum class DocumentKind { dataset, job, unknown };
DocumentKind detect_document_kind(const nlohmann::json& doc);

nlohmann::json optimiser_to_json(const OptimiserOptions& o);
OptimiserOptions parse_optimiser(const nlohmann::json& j, const std::string& file, const std::string& field,
                                 std::vector<Fault>& faults, const OptimiserOptions& defaults = {});

}  // namespace tilth::calibration
