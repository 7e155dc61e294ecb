#include "tilth/calibration/fit/objective.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tilth::calibration {

double robust_rho(const LossOptions& loss, double s) {
  const double a = loss.scale, a2 = a * a;
  switch (loss.type) {
    case LossType::huber: return s <= a2 ? s : 2 * a * std::sqrt(s) - a2;
    case LossType::cauchy: return a2 * std::log1p(s / a2);
    case LossType::none: break;
  }
  return s;
}

StageObjective::StageObjective(const Job& job, const ParameterSpace& space, DataSelection selection, Executor& executor,
                               std::string stage_name)
    : job_(job), space_(space), selection_(std::move(selection)), executor_(executor), stage_(std::move(stage_name)) {
  free_ = space_.free_names();
  points_ = selected_points(job_, selection_);
  for (std::size_t d : covered_datasets(job_, selection_))
    for (const auto& p : job_.datasets.at(d).data.points) point_names_.push_back(job_.datasets[d].id + " " + p.label);
  best_ = std::numeric_limits<double>::infinity();
}

void StageObjective::record_failures(const Predictions& preds, const ParameterMap& at, int evaluation) {
  std::vector<FailureRecord> found;
  for (std::size_t i = 0; i < preds.points.size() && i < point_names_.size(); ++i) {
    if (preds.points[i].ok) continue;
    const std::string& why = preds.points[i].error;
    auto it = std::find_if(found.begin(), found.end(), [&](const FailureRecord& f) { return f.error == why; });
    if (it == found.end()) {
      FailureRecord f;
      f.evaluation = evaluation;
      f.stage = stage_;
      for (const auto& name : free_) f.parameters[name] = at.at(name);
      f.error = why;
      found.push_back(std::move(f));
      it = found.end() - 1;
    }
    it->points.push_back(point_names_[i]);
  }
  for (auto& f : found) keep_failure(failures_, failures_omitted_, std::move(f));
}

std::size_t StageObjective::n_residuals() const {
  std::size_t n = points_.size();
  for (const auto& name : free_)
    if (space_.spec(name).prior) ++n;
  return n;
}

std::vector<StageObjective::Evaluation> StageObjective::evaluate(const std::vector<std::vector<double>>& us) {
  return evaluate_on(us, {});
}

std::vector<StageObjective::Evaluation> StageObjective::evaluate_on(const std::vector<std::vector<double>>& us,
                                                                    const std::vector<std::uint64_t>& seeds) {
  // Clamp into the box first so that equal physical points share one memo entry. A point on its
  // own specimens is another evaluation than the same point on the job's: its memo key ends in
  // its seed (the unit box never holds a value above 1, so the two kinds of key cannot meet).
  std::vector<std::vector<double>> keys;
  for (std::size_t k = 0; k < us.size(); ++k) {
    auto u = us[k];
    for (auto& x : u) x = std::clamp(x, 0.0, 1.0);
    if (!seeds.empty()) u.push_back(2.0 + static_cast<double>(seeds.at(k)));
    keys.push_back(std::move(u));
  }
  const std::size_t p = free_.size();
  std::vector<std::vector<double>> todo;
  for (const auto& u : keys)
    if (!memo_.count(u) && std::find(todo.begin(), todo.end(), u) == todo.end()) todo.push_back(u);
  if (!todo.empty()) {
    std::vector<ParameterMap> maps;
    std::vector<std::uint64_t> todo_seeds;
    for (const auto& key : todo) {
      maps.push_back(space_.expand(std::vector<double>(key.begin(), key.begin() + static_cast<std::ptrdiff_t>(p))));
      if (!seeds.empty()) todo_seeds.push_back(static_cast<std::uint64_t>(key.back() - 2.0));
    }
    auto preds = evaluate_batch(job_, maps, executor_, selection_, todo_seeds);
    for (std::size_t k = 0; k < todo.size(); ++k) {
      Evaluation e;
      e.residuals = whitened_residuals(points_, preds[k]);
      double phi = 0;
      for (double r : e.residuals) phi += robust_rho(job_.loss, r * r);
      for (const auto& name : free_) {
        const auto& s = space_.spec(name);
        if (!s.prior) continue;
        const double r = (maps[k].at(name) - s.prior->mean) / s.prior->sd;
        e.residuals.push_back(r);
        phi += r * r;
      }
      e.objective = 0.5 * phi;
      failed_ += preds[k].failed_requests;
      requests_ += preds[k].requests;
      if (preds[k].failed_requests > 0) record_failures(preds[k], maps[k], static_cast<int>(history_.size()) + 1);
      e.predictions = std::move(preds[k]);
      if (e.objective < best_) {
        best_ = e.objective;
        best_u_.assign(todo[k].begin(), todo[k].begin() + static_cast<std::ptrdiff_t>(p));
      }
      HistoryEntry h{static_cast<int>(history_.size()) + 1, stage_, e.objective, best_};
      history_.push_back(h);
      if (on_evaluation) on_evaluation(h);
      memo_.emplace(todo[k], std::move(e));
    }
  }
  std::vector<Evaluation> out;
  for (const auto& u : keys) out.push_back(memo_.at(u));
  return out;
}

std::vector<std::vector<double>> unit_jacobian(StageObjective& objective, const std::vector<double>& u, double step,
                                               std::vector<double>* spacing) {
  return unit_jacobian(objective, u, std::vector<double>(u.size(), step), spacing);
}

std::vector<std::vector<double>> unit_jacobian(StageObjective& objective, const std::vector<double>& u,
                                               const std::vector<double>& steps, std::vector<double>* spacing) {
  const std::size_t p = u.size();
  std::vector<std::vector<double>> pts;
  std::vector<double> h(p), up_of(p), dn_of(p);  // h = up − dn, the quotient's spacing
  for (std::size_t j = 0; j < p; ++j) {
    const double step = steps.at(j);
    // Shift the stencil inside the box at an edge; the quotient uses the actual spacing.
    double up = std::min(1.0, u[j] + step), dn = std::max(0.0, u[j] - step);
    if (up - dn < step) {  // pinned at an edge: one-sided of full width
      if (u[j] + step > 1.0) dn = std::max(0.0, up - 2 * step);
      else up = std::min(1.0, dn + 2 * step);
    }
    auto a = u, b = u;
    a[j] = up;
    b[j] = dn;
    pts.push_back(a);
    pts.push_back(b);
    h[j] = up - dn;
    up_of[j] = up;
    dn_of[j] = dn;
  }
  if (spacing) *spacing = h;
  pts.push_back(u);  // the centre (usually a memo hit), for rows where one side failed
  auto ev = objective.evaluate(pts);
  const auto& centre = ev.back().residuals;
  const std::size_t n = centre.size();
  // A failed simulation's residual is the kFailedResidual marker, not a value: a difference
  // across it would be a huge fake slope (a DEM cut without a steady state at E_c − h made a
  // soil-bin interval 100× too narrow). Such a row uses the other side against the centre; with
  // no usable pair its slope is 0 (the point carries no information on that parameter here).
  auto failed = [](double r) { return r == kFailedResidual; };
  std::vector<std::vector<double>> J(n, std::vector<double>(p, 0.0));
  for (std::size_t j = 0; j < p; ++j) {
    const double du_up = up_of[j] - u[j], du_dn = u[j] - dn_of[j];
    for (std::size_t i = 0; i < n; ++i) {
      const double a = ev[2 * j].residuals[i], b = ev[2 * j + 1].residuals[i], c = centre[i];
      if (!failed(a) && !failed(b)) J[i][j] = (a - b) / h[j];
      else if (failed(c)) J[i][j] = 0.0;
      else if (!failed(a) && du_up > 0.0) J[i][j] = (a - c) / du_up;
      else if (!failed(b) && du_dn > 0.0) J[i][j] = (c - b) / du_dn;
    }
  }
  return J;
}

}  // namespace tilth::calibration
