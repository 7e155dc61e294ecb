#pragma once
// `tilth sensitivity`: local normalised elasticities e_ij = (θ_j / f_i) ∂f_i/∂θ_j at a point
// (central differences in the unit box, one batch), and Morris elementary-effects screening
// (μ*, μ, σ per parameter) over the bounds with r seeded trajectories on a p-level grid.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tilth/calibration/fit/job.hpp"
#include "tilth/calibration/simulation.hpp"

namespace tilth::calibration {

struct Elasticities {
  std::vector<std::string> parameters;  // free parameters (columns)
  std::vector<std::vector<double>> values;  // rows = data points, data order
  ParameterMap at;
};

struct MorrisResult {
  std::vector<std::string> parameters;
  // Elementary effects on each point's prediction in units of its σ, per unit-box step.
  std::vector<double> mu_star, mu, sigma;  // per parameter, averaged over points
  std::vector<std::vector<double>> point_mu_star;  // [point][parameter]
  int trajectories = 0, levels = 0;
  std::size_t simulations = 0;
};

Elasticities local_elasticities(const Job& job, const ParameterMap& at, Executor& executor, double step = 0.02);
MorrisResult morris_screening(const Job& job, Executor& executor, int trajectories, int levels, std::uint64_t seed);

nlohmann::json sensitivity_to_json(const Job& job, const Elasticities& e, const MorrisResult& m);

}  // namespace tilth::calibration
