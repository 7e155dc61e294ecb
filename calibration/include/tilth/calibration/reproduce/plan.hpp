#pragma once
// The reproduction plan (experiments_data/reference/reproduce_<fidelity>.json): which data sets,
// parameters, bounds and stages `tilth reproduce` runs, so the pipeline itself is generic.
//
// {
//   "format": "tilth.reproduce_plan/1",
//   "name": "...", "description": "...", "fidelity": "reduced",
//   "paper_parameters": "../paper/parameters.json",          // relative to the plan file
//   "seed": 7,                                               // the fits' seed (common random numbers)
//   "datasets": [ {"id": "shear_box", "file": "shear_box_reduced.json", "simulator": "dem.shear_box",
//                  "sha256": "<hex>", "scenario": {...optional}} ...],
//   "parameters": { job parameter syntax (docs/job-file.md): bounds, scale, start, ties, fixed values },
//   "optimiser": {...}, "uncertainty": {...},               // job defaults for every stage
//   "static":  {"datasets": ["shear_box", "triaxial"], "free": ["E_c", "pb_tau", "mu"], "optimiser": {...}},
//   "dynamic": {"datasets": ["soil_bin"], "free": ["E_c"], "optimiser": {...}},
//   "diagnosis": {"effects": [...] (optional restriction), "add": "top" | "best" | "<effect name>",
//                 ("best": the first significant effect and every runner-up in refit_to_settle,
//                 each refitted and the best refit kept; pipeline.hpp),
//                 "datasets": "all" (default: every effect tested against every data set, the
//                 static and dynamic parameters re-tunable) | "dynamic" (the dynamic stage's only)},
//   "compare": [ {"parameter": "E_c", "paper": "parameter_sets.final_fitted.values.E_c_Pa"} ...],
//   "draft": {"dataset": "soil_bin", "observable": "draft_N", "covariate": "speed_m_s"},
//   "paper_wall_hours_per_run": [1, 28]
// }
// Parameters not free in a stage are held: at their plan value in the static stage, at the static
// stage's fitted value in the dynamic stage (a parameter free in both starts there).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace tilth::calibration {

struct PlanDataSet {
  std::string id, file_as_written, file, simulator, sha256;
  int replicates = 1;      // independent specimens per prediction (JobDataSet::replicates)
  int min_replicates = 0;  // replicates that must succeed for a point (JobDataSet::min_replicates; 0 = all)
  int scatter_probes = 0;  // further specimens at the fitted values (JobDataSet::scatter_probes)
  nlohmann::json scenario;  // null when absent
};

struct PlanStage {
  std::vector<std::string> datasets, free;
  nlohmann::json optimiser;  // null = the plan's
  // Dynamic stage only: a parameter free here that the static stage fitted gets a normal prior
  // at the static value with the static standard error, so the soil bin refines what the
  // laboratory tests measured instead of forgetting it (sequential calibration). Without it a
  // free E_c alone can mimic a missing speed-dependent effect on a DEM draft series.
  bool prior_from_static = false;
};

struct PlanComparison {
  std::string parameter;  // tilth name
  std::string paper;      // dotted path into the paper parameters file
};

struct ReproducePlan {
  std::string path, dir;   // absolute plan file and its directory
  std::string name, description, fidelity;
  std::string paper_file;  // absolute
  std::uint64_t seed = 1;
  std::vector<PlanDataSet> datasets;
  nlohmann::json parameters, optimiser, uncertainty;
  PlanStage static_stage, dynamic_stage;
  std::vector<std::string> diagnosis_effects;
  std::string add_effect = "top";
  // Whether the diagnosis sees every data set (an effect that also changes the shear box, which
  // the static stage already matches, pays for it there) or the dynamic stage's only.
  bool diagnosis_all_datasets = true;
  std::vector<PlanComparison> compare;
  std::string draft_dataset, draft_observable = "draft_N", draft_covariate = "speed_m_s";
  double paper_hours_lo = 1.0, paper_hours_hi = 28.0;
  nlohmann::json raw;

  const PlanDataSet& dataset(const std::string& id) const;  // throws std::invalid_argument
};

// Reads and validates (every fault named "FILE: FIELD: problem"; throws InputError). Does not
// open the data files: verify_plan_files does that.
ReproducePlan load_plan(const std::string& path);

// Every data file exists and its SHA-256 matches the plan; the paper parameters file exists.
// Throws std::runtime_error naming the file and why (missing, unreadable, or modified: recorded vs
// actual checksum and how to regenerate). Runs before any simulation.
void verify_plan_files(const ReproducePlan& plan);

// Rewrites the plan file with the current checksums of its data files (after an intended
// regeneration). Returns the number of checksums that changed.
int refresh_plan_checksums(const std::string& path);

// The plan file of a fidelity in the source tree: <root>/experiments_data/reference/reproduce_<f>.json
std::string default_plan_path(const std::string& source_root, const std::string& fidelity);

// Value at a dotted path ("parameter_sets.final_fitted.values.E_c_Pa") of a JSON document, or null.
nlohmann::json json_at_path(const nlohmann::json& doc, const std::string& dotted);

}  // namespace tilth::calibration
