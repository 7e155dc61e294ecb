#pragma once
// The objective of one stage, in the unit box of its free parameters:
//   Φ(u) = ½ Σ ρ(r_i(u)²) + ½ Σ_k ((θ_k − prior mean)/prior sd)²
// Every evaluation goes through the Executor in batches, is remembered (identical u → no rerun)
// and is appended to the history.
#include <map>
#include <string>
#include <vector>

#include "tilth/calibration/fit/fit_result.hpp"
#include "tilth/calibration/fit/job.hpp"
#include "tilth/calibration/models/evaluate.hpp"

namespace tilth::calibration {

// ρ(s) of Ceres' conventions (s = r²): none s; huber s ≤ a² ? s : 2a√s − a²; cauchy a² ln(1 + s/a²).
double robust_rho(const LossOptions& loss, double s);

class StageObjective {
 public:
  StageObjective(const Job& job, const ParameterSpace& space, DataSelection selection, Executor& executor,
                 std::string stage_name);

  struct Evaluation {
    std::vector<double> residuals;  // whitened data residuals, then prior residuals
    double objective = 0;
    Predictions predictions;
  };
  // Evaluates many unit-box points in ONE executor batch.
  std::vector<Evaluation> evaluate(const std::vector<std::vector<double>>& us);
  Evaluation evaluate_one(const std::vector<double>& u) { return evaluate({u}).front(); }
  // The same with each point on its own specimens: seeds[k] is point k's first replicate seed in
  // place of the job's (a design of runs that learns the mean over packings). Seeds below 2^52
  // (they are kept exactly in the memo key).
  std::vector<Evaluation> evaluate_on(const std::vector<std::vector<double>>& us, const std::vector<std::uint64_t>& seeds);

  const ParameterSpace& space() const { return space_; }
  std::size_t n_free() const { return free_.size(); }
  const std::vector<std::string>& free_names() const { return free_; }
  const std::vector<const DataPoint*>& points() const { return points_; }   // the stage's data
  const std::vector<std::string>& point_names() const { return point_names_; }  // "dataset label"
  const DataSelection& selection() const { return selection_; }
  std::size_t n_residuals() const;  // data points + priors on free parameters
  ParameterMap physical(const std::vector<double>& u) const { return space_.expand(u); }

  const std::vector<HistoryEntry>& history() const { return history_; }
  int evaluations() const { return static_cast<int>(history_.size()); }
  const std::vector<double>& best_u() const { return best_u_; }
  double best_objective() const { return best_; }
  std::size_t failed_requests() const { return failed_; }
  // Why evaluations failed, numbered as history() is (at most kMaxFailureRecords kept).
  const std::vector<FailureRecord>& failures() const { return failures_; }
  std::size_t failures_omitted() const { return failures_omitted_; }
  std::size_t requests() const { return requests_; }
  std::function<void(const HistoryEntry&)> on_evaluation;

 private:
  const Job& job_;
  ParameterSpace space_;
  DataSelection selection_;
  Executor& executor_;
  std::string stage_;
  std::vector<std::string> free_;
  std::vector<const DataPoint*> points_;
  std::vector<std::string> point_names_;  // "dataset label", parallel to points_
  std::vector<FailureRecord> failures_;
  std::size_t failures_omitted_ = 0;
  void record_failures(const Predictions& preds, const ParameterMap& at, int evaluation);
  std::map<std::vector<double>, Evaluation> memo_;
  std::vector<HistoryEntry> history_;
  std::vector<double> best_u_;
  double best_ = 0;
  std::size_t failed_ = 0, requests_ = 0;
};

// Central differences of the residual vector in the unit box, all 2p (+1 centre) points in ONE
// batch. The step is clipped at the box edges (the difference quotient uses the actual step).
// Returns n_residuals × p, column j = ∂r/∂u_j.
// spacing (optional): receives u_up − u_down per column, the quotient's denominator.
std::vector<std::vector<double>> unit_jacobian(StageObjective& objective, const std::vector<double>& u,
                                               double step, std::vector<double>* spacing = nullptr);
// The same with a step per column (steps.size() == u.size()).
std::vector<std::vector<double>> unit_jacobian(StageObjective& objective, const std::vector<double>& u,
                                               const std::vector<double>& steps, std::vector<double>* spacing = nullptr);

}  // namespace tilth::calibration
