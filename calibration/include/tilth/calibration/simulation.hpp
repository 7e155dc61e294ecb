#pragma once
// The one contract between the calibration layer and whatever computes a prediction.
//
// A model turns (parameters, experiment) into SimulationRequests; an Executor runs them (thread
// pool, MPI, answered from the run store when already known) and hands back SimulationResults.
// Requests are plain data (JSON-serialisable) so they can be hashed for the cache, stored for
// provenance and shipped to MPI workers.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace tilth::calibration {

struct SimulationRequest {
  std::string simulator;               // registered simulator name: "analytic", "dem.shear_box", ...
  nlohmann::json scenario;             // experiment conditions (covariates, sizes, fidelity, ...)
  std::map<std::string, double> parameters;  // physical parameter values, SI units
  std::uint64_t seed = 0;              // common random numbers: same seed → same packing
  // Stable content hash of everything above plus the solver version and the threads the run
  // gets: the run-store key. A DEM run's chaos depends on its thread count (the order of the
  // force sums), so the same request at another thread count is another run. At 1 thread the
  // key is the one stores had before thread counts were keyed, so their 1-thread entries still
  // match (run_store.hpp: what that means for an old entry made on more threads).
  std::string key(int threads_per_simulation = 1) const;
  nlohmann::json to_json() const;
  static SimulationRequest from_json(const nlohmann::json& j);
};

struct Observable {
  double value = 0.0;
  double std_error = 0.0;  // standard error of `value` (batch means, seeds); 0 if exact
};

struct SimulationResult {
  bool ok = false;
  std::string error;                                  // why it failed, when !ok
  std::map<std::string, Observable> observables;      // e.g. "draft_N", "peak_shear_Pa"
  std::map<std::string, std::vector<double>> series;  // optional time series
  double wall_s = 0.0;
  std::string solver_version;
  bool from_cache = false;
  nlohmann::json to_json() const;
  static SimulationResult from_json(const nlohmann::json& j);
};

// A simulator runs one request with a given number of threads. It reports failure in the result
// (ok=false, error) rather than throwing; an executor also catches exceptions and records them.
using Simulator = std::function<SimulationResult(const SimulationRequest&, int threads)>;

// Global registry of simulators by name, so MPI workers can run a request from its name alone.
void register_simulator(const std::string& name, Simulator sim);
const Simulator& simulator(const std::string& name);  // throws std::invalid_argument if unknown
std::vector<std::string> simulator_names();

// Runs batches of independent requests. Results come back in request order.
class Executor {
 public:
  virtual ~Executor() = default;
  virtual std::vector<SimulationResult> run(const std::vector<SimulationRequest>& batch) = 0;
  virtual std::size_t simulations_run() const = 0;     // actually executed (not cache hits)
  virtual std::size_t cache_hits() const { return 0; }  // answered from the run store
};

}  // namespace tilth::calibration
