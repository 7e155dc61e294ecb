// Optimisers over the unit box of a stage's free parameters. All of them evaluate through
// StageObjective, so every run is batched, memoised and recorded in the history.
#include "tilth/calibration/fit/optimisers.hpp"

#include "tilth/calibration/emulator/emulator_stage.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <ceres/ceres.h>
#include <glog/logging.h>
#include <nlopt.hpp>

namespace tilth::calibration {

int default_max_evaluations(const OptimiserOptions& o, std::size_t n_free) {
  if (o.max_evaluations > 0) return o.max_evaluations;
  const int p = static_cast<int>(std::max<std::size_t>(1, n_free));
  if (o.method == "sbplx") return 150 * (p + 1);
  if (o.method == "lm") return 30 * (2 * p + 1);
  if (o.method == "global") return (o.points > 0 ? o.points : 8 * p) + 60 * (p + 1);
  if (o.method == "emulator") return static_cast<int>(emulator_max_sets(o, static_cast<std::size_t>(p)));
  return 60 * (p + 1);
}

OptimiserOutcome optimise_1d(StageObjective& objective, double u0, const OptimiserOptions& options) {
  const int budget = default_max_evaluations(options, 1);
  const int start = objective.evaluations();
  // Coarse scan in one batch (plus the start), then golden section around the best cell.
  std::vector<std::vector<double>> scan;
  for (int i = 0; i <= 10; ++i) scan.push_back({i / 10.0});
  scan.push_back({u0});
  auto ev = objective.evaluate(scan);
  std::size_t ib = 0;
  for (std::size_t i = 0; i < ev.size(); ++i)
    if (ev[i].objective < ev[ib].objective) ib = i;
  const double c = scan[ib][0];
  double a = std::max(0.0, c - 0.1), b = std::min(1.0, c + 0.1);
  const double g = (std::sqrt(5.0) - 1) / 2;
  auto f = [&](double x) { return objective.evaluate_one({x}).objective; };
  double x1 = b - g * (b - a), x2 = a + g * (b - a), f1 = f(x1), f2 = f(x2);
  while (b - a > options.xtol && objective.evaluations() - start < budget) {
    if (f1 < f2) {
      b = x2; x2 = x1; f2 = f1; x1 = b - g * (b - a); f1 = f(x1);
    } else {
      a = x1; x1 = x2; f1 = f2; x2 = a + g * (b - a); f2 = f(x2);
    }
  }
  OptimiserOutcome out;
  out.converged = b - a <= options.xtol;
  out.message = out.converged ? "golden section: bracket below xtol" : "golden section: evaluation budget spent";
  // The best point seen (the scan may hold it when the minimum sits on a bound).
  out.u = objective.best_u();
  out.objective = objective.best_objective();
  return out;
}

// BOBYQA (Powell 2009) moves a start that lies closer than its initial step to a bound: to the bound
// plus the step. A one-step start c0 = 16 in [0, 200] became c0 = 30 that way (unit 0.08 → 0.15),
// at eight times the baseline's objective, and the refit ended in a wrong minimum. So each
// coordinate's step is at most its distance to the nearer bound (NLopt rescales per coordinate),
// floored at a tenth of the step so that a start a hair from a bound does not freeze that
// coordinate; a start ON a bound keeps the full step (Powell leaves it there).
std::vector<double> bobyqa_steps(const std::vector<double>& x, double initial_step) {
  std::vector<double> steps(x.size(), initial_step);
  for (std::size_t j = 0; j < x.size(); ++j) {
    const double room = std::min(x[j], 1.0 - x[j]);
    if (room > 0.0) steps[j] = std::clamp(room, 0.1 * initial_step, initial_step);
  }
  return steps;
}

OptimiserOutcome optimise_nlopt(StageObjective& objective, const std::vector<double>& u0, const OptimiserOptions& options,
                                bool subplex, std::uint64_t seed) {
  const std::size_t p = u0.size();
  if (p == 1) return optimise_1d(objective, u0[0], options);
  nlopt::srand(static_cast<unsigned long>(seed));
  nlopt::opt opt(subplex ? nlopt::LN_SBPLX : nlopt::LN_BOBYQA, static_cast<unsigned>(p));
  opt.set_lower_bounds(std::vector<double>(p, 0.0));
  opt.set_upper_bounds(std::vector<double>(p, 1.0));
  std::vector<double> x = u0;
  for (auto& v : x) v = std::clamp(v, 0.0, 1.0);
  const std::vector<double> steps =
      subplex ? std::vector<double>(p, options.initial_step) : bobyqa_steps(x, options.initial_step);
  // With unequal steps NLopt rescales the coordinates and stops at max_j xtol_j / s_j: a uniform
  // xtol would then resolve the full-step coordinates only to xtol times their step ratio (up to
  // 10× coarser). xtol_j proportional to the step keeps every coordinate resolved to xtol or finer.
  std::vector<double> xtols(p, options.xtol);
  for (std::size_t j = 0; j < p; ++j) xtols[j] = options.xtol * steps[j] / options.initial_step;
  opt.set_xtol_abs(xtols);
  opt.set_ftol_rel(options.ftol);
  opt.set_maxeval(default_max_evaluations(options, p));
  opt.set_initial_step(steps);
  auto fn = [](const std::vector<double>& x, std::vector<double>&, void* data) {
    return static_cast<StageObjective*>(data)->evaluate_one(x).objective;
  };
  opt.set_min_objective(fn, &objective);
  double fmin = 0;
  OptimiserOutcome out;
  try {
    const nlopt::result r = opt.optimize(x, fmin);
    out.converged = r == nlopt::XTOL_REACHED || r == nlopt::FTOL_REACHED || r == nlopt::SUCCESS || r == nlopt::STOPVAL_REACHED;
    out.message = std::string(subplex ? "sbplx" : "bobyqa") + ": " + nlopt_result_to_string(static_cast<nlopt_result>(r));
  } catch (const nlopt::roundoff_limited&) {
    out.converged = true;
    out.message = std::string(subplex ? "sbplx" : "bobyqa") + ": stopped by round-off (at the noise floor)";
  } catch (const std::exception& e) {
    out.message = std::string(subplex ? "sbplx" : "bobyqa") + ": " + e.what();
  }
  out.u = objective.best_u();
  out.objective = objective.best_objective();
  return out;
}

namespace {
// Residuals for Ceres; the Jacobian comes from noise-sized central differences, all 2p runs in
// one batch with the job's seed (common random numbers). Never Ceres' 1e-6 numeric step.
class CentralDifferenceCost : public ceres::CostFunction {
 public:
  // budget: model evaluations this optimiser may still add (<= 0: unlimited).
  CentralDifferenceCost(StageObjective& obj, double step, int budget)
      : obj_(obj), step_(step), start_(obj.evaluations()), budget_(budget) {
    set_num_residuals(static_cast<int>(obj.n_residuals()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(obj.n_free()));
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    // A spent budget makes every further evaluation "fail": Ceres rejects the step, and after a
    // few rejections it stops, with no simulation run. Ceres' own iteration limit and callbacks
    // do not bound evaluations on a rough objective (a reduced DEM refit ran 49 for a budget of 16).
    if (exhausted()) return false;
    const std::size_t p = obj_.n_free();
    std::vector<double> u(parameters[0], parameters[0] + p);
    const auto e = obj_.evaluate_one(u);
    std::copy(e.residuals.begin(), e.residuals.end(), residuals);
    if (jacobians && jacobians[0]) {
      if (exhausted()) return false;
      const auto J = unit_jacobian(obj_, u, step_);
      for (std::size_t i = 0; i < J.size(); ++i)
        for (std::size_t j = 0; j < p; ++j) jacobians[0][i * p + j] = J[i][j];
    }
    return true;
  }
  bool exhausted() const { return budget_ > 0 && obj_.evaluations() - start_ >= budget_; }

 private:
  StageObjective& obj_;
  double step_;
  int start_, budget_;
};
}  // namespace

// Ceres limits iterations, not model evaluations, and one LM iteration costs 2p + 1 or more (the
// trial point, then residuals and central differences at an accepted one). The cost function
// refuses to evaluate past the budget; this callback ends the solve at the next iteration.
class EvaluationBudget : public ceres::IterationCallback {
 public:
  explicit EvaluationBudget(const CentralDifferenceCost& cost) : cost_(cost) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    return cost_.exhausted() ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  const CentralDifferenceCost& cost_;
};

OptimiserOutcome optimise_lm(StageObjective& objective, const std::vector<double>& u0, const OptimiserOptions& options,
                             const LossOptions& loss) {
  const std::size_t p = u0.size();
  std::vector<double> u = u0;
  for (auto& v : u) v = std::clamp(v, 0.0, 1.0);
  ceres::Problem problem;
  ceres::LossFunction* lf = nullptr;
  if (loss.type == LossType::huber) lf = new ceres::HuberLoss(loss.scale);
  if (loss.type == LossType::cauchy) lf = new ceres::CauchyLoss(loss.scale);
  const int budget_evals = default_max_evaluations(options, p);
  auto* cost = new CentralDifferenceCost(objective, options.diff_step, budget_evals);  // owned by the problem
  problem.AddResidualBlock(cost, lf, u.data());
  for (std::size_t j = 0; j < p; ++j) {
    problem.SetParameterLowerBound(u.data(), static_cast<int>(j), 0.0);
    problem.SetParameterUpperBound(u.data(), static_cast<int>(j), 1.0);
  }
  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::DENSE_QR;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.num_threads = 1;
  // Rejected steps are iterations too; the evaluation budget is the real limit.
  so.max_num_iterations = std::max(3, budget_evals);
  so.function_tolerance = options.ftol;
  so.parameter_tolerance = options.xtol;
  so.gradient_tolerance = 1e-12;
  EvaluationBudget budget(*cost);
  so.callbacks.push_back(&budget);
  ceres::Solver::Summary summary;
  // Ceres logs "Terminating: Residual and Jacobian evaluation failed" at ERROR level whatever
  // logging_type says, when the budget refuses a run: that is our stop, not a failure (the
  // message below says why it ended). Only FATAL gets through glog while Ceres runs.
  {
    const int saved = FLAGS_minloglevel;
    FLAGS_minloglevel = google::GLOG_FATAL;
    ceres::Solve(so, &problem, &summary);
    FLAGS_minloglevel = saved;
  }
  OptimiserOutcome out;
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.message = cost->exhausted() ? "lm: evaluation budget (" + std::to_string(budget_evals) + ") reached"
                                   : "lm: " + summary.message;
  out.u = objective.best_u();
  out.objective = objective.best_objective();
  return out;
}

OptimiserOutcome optimise_global(StageObjective& objective, const std::vector<double>& u0, const OptimiserOptions& options,
                                 std::uint64_t seed, const LossOptions& loss) {
  const std::size_t p = u0.size();
  const int n = options.points > 0 ? options.points : static_cast<int>(8 * p);
  auto design = options.design == "sobol" ? sobol_points(static_cast<std::size_t>(n), p)
                                          : latin_hypercube(static_cast<std::size_t>(n), p, seed);
  design.push_back(u0);
  const auto ev = objective.evaluate(design);  // ONE parallel batch
  std::size_t ib = 0;
  for (std::size_t i = 0; i < ev.size(); ++i)
    if (ev[i].objective < ev[ib].objective) ib = i;
  OptimiserOptions local = options;
  local.method = options.local;
  local.max_evaluations = std::max(10, default_max_evaluations(options, p) - n - 1);
  OptimiserOutcome out = optimise(objective, design[ib], local, seed, loss);
  out.message = "global: " + std::to_string(n) + "-point " + options.design + " design, then " + out.message;
  return out;
}

OptimiserOutcome optimise(StageObjective& objective, const std::vector<double>& u0, const OptimiserOptions& options,
                          std::uint64_t seed, const LossOptions& loss) {
  if (options.method == "bobyqa") return optimise_nlopt(objective, u0, options, false, seed);
  if (options.method == "sbplx") return optimise_nlopt(objective, u0, options, true, seed);
  if (options.method == "lm") return optimise_lm(objective, u0, options, loss);
  if (options.method == "global") return optimise_global(objective, u0, options, seed, loss);
  throw std::invalid_argument("unknown optimiser method '" + options.method + "'");
}

}  // namespace tilth::calibration
