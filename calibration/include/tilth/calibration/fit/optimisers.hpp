#pragma once
// Local and global optimisers over the unit box. Each returns the best point it evaluated.
#include <string>
#include <vector>

#include "tilth/calibration/fit/job.hpp"
#include "tilth/calibration/fit/objective.hpp"

namespace tilth::calibration {

struct OptimiserOutcome {
  std::vector<double> u;     // best unit-box point
  double objective = 0;
  bool converged = false;
  std::string message;
};

// Dispatches on options.method: bobyqa, sbplx (NLopt), lm (Ceres), global (design + polish).
OptimiserOutcome optimise(StageObjective& objective, const std::vector<double>& u0, const OptimiserOptions& options,
                          std::uint64_t seed, const LossOptions& loss);

OptimiserOutcome optimise_nlopt(StageObjective& objective, const std::vector<double>& u0,
                                const OptimiserOptions& options, bool subplex, std::uint64_t seed);
OptimiserOutcome optimise_lm(StageObjective& objective, const std::vector<double>& u0,
                             const OptimiserOptions& options, const LossOptions& loss);
OptimiserOutcome optimise_global(StageObjective& objective, const std::vector<double>& u0,
                                 const OptimiserOptions& options, std::uint64_t seed, const LossOptions& loss);
// BOBYQA's initial step per unit-box coordinate: at most the start's distance to the nearer bound,
// floored at a tenth of `initial_step` (a start closer than that is still moved, to bound + the
// floor), so that BOBYQA does not move the start (optimisers.cpp says why). The stopping
// tolerance follows the steps, so no coordinate is resolved more coarsely than `xtol`.
std::vector<double> bobyqa_steps(const std::vector<double>& x, double initial_step);
// Bounded 1-D minimisation on [0,1] (golden section after a coarse scan), for 1-parameter stages.
OptimiserOutcome optimise_1d(StageObjective& objective, double u0, const OptimiserOptions& options);

// Space-filling designs in [0,1]^p: Latin hypercube (seeded) and Sobol (Joe–Kuo directions, p ≤ 16).
std::vector<std::vector<double>> latin_hypercube(std::size_t n, std::size_t p, std::uint64_t seed);
std::vector<std::vector<double>> sobol_points(std::size_t n, std::size_t p);

int default_max_evaluations(const OptimiserOptions& options, std::size_t n_free);

}  // namespace tilth::calibration
