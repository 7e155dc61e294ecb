#pragma once
// The result of `tilth fit job.json --out DIR`, and its on-disk form.
//
// DIR/job.json   the resolved job (absolute data paths, defaults filled in); load_job() reads it.
// DIR/fit.json   this FitResult; written LAST, to a temporary file then renamed, so a directory
//                without fit.json holds no finished fit.
// DIR/report.json a short summary for people and report tools (parameter table, χ², p-value).
//
// fit.json layout ("format": "tilth.fit/1"); numbers are SI, NaN/undefined are written as null:
// {
//   "format": "tilth.fit/1", "job_file": "<DIR>/job.json", "job_name": "...",
//   "optimiser": "bobyqa", "seed": 1, "loss": {"type": "none|huber|cauchy", "scale": 1},
//   "converged": true, "message": "optimiser stop reason",
//   "parameters": [ {"name", "unit", "value", "start", "lower", "upper", "scale": "linear|log",
//        "free": bool (free in some stage), "fixed": bool, "tie": "2*pb_tau" | null,
//        "se": standard error | null, "interval": [lo, hi] (95%; log-scaled: θ·exp(∓1.96 se_lnθ)),
//        "identified": bool, "at_bound": bool, "data_only_half_width": Cramér–Rao 95% | null } ...],
//   "free_parameters": ["E_c", ...],          // order of covariance/correlation/jacobian columns
//   "covariance":  [[...]] (p×p, physical units), "correlation": [[...]] (p×p),
//   "identifiability": { "rank": k, "n_free": p, "space": "unit box",
//        "singular_values": [...] (of the whitened Jacobian in unit-box coordinates, descending),
//        "null_space": [ {"log_vector": {"E_c": 0.71, "mu": -0.71},   // direction in ln θ space
//                         "combination": "E_c·mu",
//                         "description": "E_c·mu: only the product is identified"} ] },
//   "points": [ {"dataset": "id", "label": "points[3]", "observable": "draft_N",
//        "covariates": {...}, "series_axis": "" , "measured": y, "sigma": σ,
//        "prediction": f, "prediction_se": se, "ok": bool, "error": "",
//        "residual": (y − f)/sqrt(σ² + se²) } ...],   // data order
//   "jacobian": { "rows": n, "columns": ["E_c", ...],
//        "values": [[∂f_i/∂θ_j / sqrt(σ_i² + se_i²)] ...] },  // whitened, central differences at θ̂
//   "chi2": Σ r², "dof": n − p, "p_value": P(χ²_dof ≥ chi2), "n_points": n, "objective": Φ,
//   "simulations": executed, "requests": issued (incl. cache hits), "failed_simulations": k,
//   "wall_s": seconds,
//   "history": [ {"evaluation": k, "stage": "name", "objective": Φ_k, "best": min Φ so far} ...],
//   "failures": [ {"evaluation": k, "stage": "name", "parameters": {free θ}, "error": "why",
//        "points": ["soil_bin points[2]", ...]} ...],   // one per failed evaluation and reason,
//   "failures_omitted": m,                              // the first kMaxFailureRecords kept
//   "emulator": {STAGE: {design, waves, emulators, confirmation}} | absent,  "findings": ["..."] | absent,
//   "stages": [ {"name", "type": "fit|per_point_then_line", "datasets": [...], "free": [...],
//        "values": {...}, "se": {...}, "objective": Φ, "evaluations": k,
//        "per_point": [ {"covariate": "speed_m_s", "x": 0.8, "value": c, "se": s,
//                        "used_in_line": bool} ]   // per_point_then_line only
//        } ...]
// }
// Φ = ½ Σ ρ(r_i²) + ½ Σ prior_k², ρ the robust loss (identity for none).
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "tilth/calibration/fit/job.hpp"

namespace tilth::calibration {

struct FittedParameter {
  std::string name, unit;
  double value = 0, start = 0, lower = 0, upper = 0;
  Scale scale = Scale::linear;
  bool free = false, fixed = false;
  std::string tie;                 // "" if none
  double se = 0;                   // NaN when not identified / not free
  double interval_lo = 0, interval_hi = 0;
  bool identified = true, at_bound = false;
  // The 95% half-width the data alone allow: the Cramér–Rao bound from the data's σ and the
  // model's mean sensitivities and the job's priors, with no model scatter (delta method, physical
  // units). NaN when the parameter is not free or the data give it no information.
  double data_only_half_width = std::numeric_limits<double>::quiet_NaN();
};

struct NullDirection {
  std::map<std::string, double> log_vector;
  std::string combination;  // e.g. "E_c·mu"
  std::string description;  // e.g. "E_c·mu: only the product is identified"
};

// A column of the final Jacobian whose difference was within the noise it carries (a stochastic
// prediction's scatter), measured again at a wider step (fit.cpp, widen_noise_dominated_steps).
struct WidenedStep {
  std::string parameter;
  double step = 0, widened_step = 0;        // in the unit box
  double signal_to_noise = 0, widened_signal_to_noise = 0;  // energy of the difference over its noise's
};

// "PARAM: its final difference was within the prediction's scatter (...); measured again at X (S/N)",
// the one sentence the fit summary and `--add`'s findings both print.
std::string describe_widened_step(const WidenedStep& w);

struct Identifiability {
  int rank = 0;
  int n_free = 0;
  std::vector<double> singular_values;
  std::vector<NullDirection> null_space;
  std::vector<WidenedStep> widened_steps;
};

struct PointResult {
  std::string dataset, label, observable, series_axis;
  std::map<std::string, double> covariates;
  double measured = 0, sigma = 0, prediction = 0, prediction_se = 0, residual = 0;
  // Scatter of the prediction between specimens at θ̂ (JobDataSet::scatter_probes), as the error
  // of this prediction (sd / √replicates); NaN when not probed.
  double scatter_se = std::numeric_limits<double>::quiet_NaN();
  bool ok = true;
  std::string error;
  // Replicates the prediction's mean left out (the data set's min_replicates), "seed S: why".
  std::vector<std::string> dropped;
};

struct HistoryEntry {
  int evaluation = 0;
  std::string stage;
  double objective = 0, best = 0;
};

// Why an evaluation's points failed (a simulation without a steady state, an unstable run, a
// missing observable): one record per evaluation and distinct error, naming the points it took.
struct FailureRecord {
  int evaluation = 0;  // in the fit's history
  std::string stage;
  std::map<std::string, double> parameters;  // the free parameters at that evaluation
  std::string error;
  std::vector<std::string> points;  // "dataset label"
};
// A fit keeps this many failure records; the rest are counted in failures_omitted.
inline constexpr std::size_t kMaxFailureRecords = 50;
// Keeps `f` in `records` while fewer than kMaxFailureRecords are kept, else counts it in `omitted`:
// the one place the cap is applied (each stage's objective, and the fit that merges them).
inline void keep_failure(std::vector<FailureRecord>& records, std::size_t& omitted, FailureRecord f) {
  if (records.size() < kMaxFailureRecords)
    records.push_back(std::move(f));
  else
    ++omitted;
}

// The reasons of `failures`, each with the number of records that gave it: the text before the
// first '(' (the detail after it is per run), in order of first appearance.
std::vector<std::pair<std::string, std::size_t>> failure_reasons(const std::vector<FailureRecord>& failures);
// "DATASET LABEL (OBSERVABLE): the mean of the replicates that succeeded, without seed S: why; ..."
// for a point whose prediction left replicates out under min_replicates; empty when none was.
std::string describe_dropped_replicates(const PointResult& p);

struct PerPointValue {
  std::string covariate;
  double x = 0, value = 0, se = 0;
  bool used_in_line = false;
};

struct StageResult {
  std::string name, type;
  std::vector<std::string> datasets, free;
  std::map<std::string, double> values, se;
  double objective = 0;
  int evaluations = 0;
  std::vector<PerPointValue> per_point;
};

struct FitResult {
  std::string job_file, job_name, optimiser, message;
  std::uint64_t seed = 0;
  LossOptions loss;
  bool converged = false;
  std::vector<FittedParameter> parameters;
  std::vector<std::string> free_parameters;
  std::vector<std::vector<double>> covariance, correlation;
  Identifiability identifiability;
  std::vector<PointResult> points;
  std::vector<std::vector<double>> jacobian;  // rows = points, cols = free_parameters
  double chi2 = 0, p_value = 0, objective = 0, wall_s = 0;
  // The factor the covariance was multiplied by (uncertainty.scale_by_chi2 / birge_ratio; 1 when
  // neither applied).
  double covariance_scale = 1.0;
  int dof = 0, n_points = 0;
  std::size_t simulations = 0, requests = 0, failed_simulations = 0;
  std::vector<HistoryEntry> history;
  std::vector<FailureRecord> failures;  // why runs failed (at most kMaxFailureRecords)
  std::size_t failures_omitted = 0;
  std::vector<StageResult> stages;
  // The emulator path's account per stage that used it, by stage name
  // (emulator/emulator_stage.hpp): design, waves, emulators and their leave-one-out checks,
  // confirmation; null when no stage used it.
  nlohmann::json emulator;
  // What the user must know about this fit beyond its numbers (a failed emulator check, a
  // confirmation that disagrees); empty when there is nothing.
  std::vector<std::string> findings;

  // Fitted values of every parameter (free, fixed and tied), ready for evaluate().
  ParameterMap values() const;
  const FittedParameter& parameter(const std::string& name) const;  // throws if unknown
  std::vector<double> residuals() const;                            // whitened, data order
};

nlohmann::json fit_result_to_json(const FitResult& r);
FitResult fit_result_from_json(const nlohmann::json& j);

// Writes DIR/job.json, DIR/report.json, then DIR/fit.json atomically (temp file + rename).
void write_fit_directory(const std::string& dir, const Job& job, const FitResult& r);

struct FitDirectory {
  Job job;
  FitResult fit;
};
// Throws std::runtime_error naming DIR if it holds no finished fit (no fit.json) or is unreadable.
FitDirectory read_fit_directory(const std::string& dir);

// Writes `text` to `path` via a temporary file in the same directory and an atomic rename.
void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace tilth::calibration
