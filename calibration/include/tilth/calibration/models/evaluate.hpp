#pragma once
// The model interface of the engine: (job, full parameter map) → one prediction with standard
// error per data point, in data order (data sets in job order, points in file order).
//
// How points become simulations: the points of a data set that share the same covariates apart
// from their series axis share ONE SimulationRequest:
//   simulator = the data set's simulator
//   scenario  = job scenario ⊕ data-set scenario ⊕ {"kind": kind, "covariates": {...}} where the
//               covariates are also copied to the top level of the scenario (e.g. "speed_m_s")
//   parameters = full_params (extra effect parameters pass through) ⊕ law outputs at these covariates
//   seed      = job seed (common random numbers for every evaluation); a data set with
//               replicates = k gets k requests per group, seeds job.seed + 0 .. k-1
// Replicates: a point's prediction is the mean of its k runs' values; its standard error is
// sqrt(max(s², mean within-run se²) / k), s the sample sd of the k values. The between-run s is
// what a chaotic DEM run scatters by (its within-run, batch-means error can be far smaller: the
// shear box at paper size, docs/measurements.md); the max keeps a small k from claiming a tiny s by chance.
// A scalar point reads result.observables[observable]. A series point (series_axis = x) reads
// result.series[observable] against result.series[x], linearly interpolated at its x; its standard
// error is read from series[observable + "_se"] if present, else 0.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tilth/calibration/fit/job.hpp"
#include "tilth/calibration/simulation.hpp"

namespace tilth::calibration {

struct Prediction {
  double value = 0.0;
  double std_error = 0.0;
  bool ok = false;
  std::string error;  // why the simulation (or reading the observable) failed
  // Replicates a mean left out under min_replicates, each "seed S: why it failed", so a point
  // that stands on fewer specimens than asked says so (empty when every replicate counted).
  std::vector<std::string> dropped;
};

struct Predictions {
  std::vector<Prediction> points;   // in data order (of the selected data sets)
  std::size_t requests = 0;         // simulation requests issued
  std::size_t failed_requests = 0;
};

// Which data sets take part (indices into job.datasets); empty = all.
using DataSelection = std::vector<std::size_t>;

// The requests for one parameter map, and which request answers each point.
struct RequestPlan {
  std::vector<SimulationRequest> requests;
  std::vector<std::vector<std::size_t>> point_request;  // per selected point → its replicate requests
  std::vector<const DataPoint*> points;      // selected points in data order
  std::vector<std::size_t> point_min_ok;     // per selected point: replicates that must succeed
};
// seed, when given, replaces job.seed as the first replicate's seed (a design of runs that puts
// each parameter set on its own specimens).
RequestPlan plan_requests(const Job& job, const ParameterMap& full_params, const DataSelection& sel = {},
                          std::optional<std::uint64_t> seed = {});
Predictions read_predictions(const RequestPlan& plan, const std::vector<SimulationResult>& results);
// The mean of k replicate answers for one point, with the standard error of the rule above. With
// min_ok = 0 (the default) any failed replicate fails the point. With 2 <= min_ok < k the point
// is the mean of the replicates that succeeded, as long as at least min_ok did
// (JobDataSet::min_replicates): a DEM cut now and then finds no steady state, and at 16
// replicates x 6 speeds one such cut failed 3 of a baseline's 10 LM evaluations.
// seeds, when given (one per replicate), name the replicates a mean leaves out in `dropped`.
Prediction combine_replicates(const std::vector<Prediction>& reps, std::size_t min_ok = 0,
                              const std::vector<std::uint64_t>& seeds = {});

Predictions evaluate(const Job& job, const ParameterMap& full_params, Executor& executor,
                     const DataSelection& sel = {});
// Many parameter maps in ONE executor batch (global designs, finite differences, diagnosis).
// seeds (empty, or one per map): each map's first replicate seed in place of job.seed.
std::vector<Predictions> evaluate_batch(const Job& job, const std::vector<ParameterMap>& params,
                                        Executor& executor, const DataSelection& sel = {},
                                        const std::vector<std::uint64_t>& seeds = {});

// The data sets a selection covers, in its order (every data set, in job order, when it is empty).
DataSelection covered_datasets(const Job& job, const DataSelection& sel = {});
// Selected points in data order.
std::vector<const DataPoint*> selected_points(const Job& job, const DataSelection& sel = {});
// Indices of the data sets with the given ids (throws std::invalid_argument on an unknown id).
DataSelection select_datasets(const Job& job, const std::vector<std::string>& ids);

// Whitened residual r_i = (y_i − f_i)/sqrt(σ_i² + se_i²). A failed prediction gives
// kFailedResidual, so the optimiser is pushed away and the fit goes on.
inline constexpr double kFailedResidual = 1.0e3;
double whitened_residual(const DataPoint& point, const Prediction& p);
std::vector<double> whitened_residuals(const std::vector<const DataPoint*>& points, const Predictions& p);

}  // namespace tilth::calibration
