// From a parameter map to predictions per data point: group points into simulation requests, run
// them as one batch, read each point's observable back.
#include "tilth/calibration/models/evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

namespace tilth::calibration {

namespace {

// Points that differ only along their series axis are answered by the same run.
std::map<std::string, double> request_covariates(const DataPoint& p) {
  auto c = p.covariates;
  if (!p.series_axis.empty()) c.erase(p.series_axis);
  return c;
}

bool interpolate(const std::vector<double>& xs, const std::vector<double>& ys, double x, double& y, std::size_t& lo_out,
                 double& w_out) {
  if (xs.size() != ys.size() || xs.empty()) return false;
  // Monotone increasing x assumed (displacement, strain); a single sample answers only itself.
  if (xs.size() == 1) {
    if (std::abs(xs[0] - x) > 1e-12 * std::max(1.0, std::abs(x))) return false;
    y = ys[0];
    lo_out = 0;
    w_out = 0;
    return true;
  }
  const double tol = 1e-9 * std::max(std::abs(xs.front()), std::abs(xs.back()));
  if (x < xs.front() - tol || x > xs.back() + tol) return false;
  auto it = std::upper_bound(xs.begin(), xs.end(), x);
  std::size_t hi = static_cast<std::size_t>(std::min<std::ptrdiff_t>(it - xs.begin(), static_cast<std::ptrdiff_t>(xs.size()) - 1));
  if (hi == 0) hi = 1;
  const std::size_t lo = hi - 1;
  const double dx = xs[hi] - xs[lo];
  const double w = dx > 0 ? std::clamp((x - xs[lo]) / dx, 0.0, 1.0) : 0.0;
  y = ys[lo] + w * (ys[hi] - ys[lo]);
  lo_out = lo;
  w_out = w;
  return true;
}

}  // namespace

DataSelection covered_datasets(const Job& job, const DataSelection& sel) {
  if (!sel.empty()) return sel;
  DataSelection all(job.datasets.size());
  for (std::size_t d = 0; d < all.size(); ++d) all[d] = d;
  return all;
}

std::vector<const DataPoint*> selected_points(const Job& job, const DataSelection& sel) {
  std::vector<const DataPoint*> out;
  for (std::size_t d : covered_datasets(job, sel))
    for (const auto& p : job.datasets.at(d).data.points) out.push_back(&p);
  return out;
}

DataSelection select_datasets(const Job& job, const std::vector<std::string>& ids) {
  DataSelection sel;
  for (const auto& id : ids) {
    bool found = false;
    for (std::size_t d = 0; d < job.datasets.size(); ++d)
      if (job.datasets[d].id == id) {
        sel.push_back(d);
        found = true;
      }
    if (!found) throw std::invalid_argument("job '" + job.path + "': unknown data-set id '" + id + "'");
  }
  return sel;
}

RequestPlan plan_requests(const Job& job, const ParameterMap& full_params, const DataSelection& sel,
                          std::optional<std::uint64_t> seed) {
  const std::uint64_t first_seed = seed.value_or(job.seed);
  RequestPlan plan;
  std::map<std::string, std::size_t> by_key;  // request JSON dump → index (dedupe identical runs)
  for (std::size_t d : covered_datasets(job, sel)) {
    const auto& jd = job.datasets.at(d);
    // Group this data set's points by their request covariates; collect the observables asked for.
    std::map<std::map<std::string, double>, std::set<std::string>> groups;
    for (const auto& p : jd.data.points) groups[request_covariates(p)].insert(p.observable);
    std::map<std::map<std::string, double>, std::vector<std::size_t>> group_request;
    for (const auto& [cov, observables] : groups) {
      SimulationRequest r;
      r.simulator = jd.simulator;
      r.scenario = jd.scenario.is_object() ? jd.scenario : nlohmann::json::object();
      r.scenario["kind"] = jd.data.kind;
      r.scenario["covariates"] = cov;
      for (const auto& [k, v] : cov) r.scenario[k] = v;
      r.scenario["observables"] = std::vector<std::string>(observables.begin(), observables.end());
      r.parameters = apply_laws(job.laws, full_params, cov);
      // The replicates differ only in their seed.
      for (int rep = 0; rep < std::max(1, jd.replicates); ++rep) {
        r.seed = first_seed + static_cast<std::uint64_t>(rep);
        const std::string key = r.to_json().dump();
        auto it = by_key.find(key);
        if (it == by_key.end()) {
          it = by_key.emplace(key, plan.requests.size()).first;
          plan.requests.push_back(r);
        }
        group_request[cov].push_back(it->second);
      }
    }
    for (const auto& p : jd.data.points) {
      plan.points.push_back(&p);
      plan.point_request.push_back(group_request.at(request_covariates(p)));
      plan.point_min_ok.push_back(static_cast<std::size_t>(std::max(0, jd.min_replicates)));
    }
  }
  return plan;
}

namespace {

// One run's answer for one point.
Prediction read_point(const DataPoint& p, const SimulationResult& res, const std::string& simulator) {
  Prediction pr;
  if (!res.ok) {
    pr.error = "simulation failed: " + res.error;
    return pr;
  }
  if (p.series_axis.empty()) {
    auto it = res.observables.find(p.observable);
    if (it == res.observables.end()) {
      pr.error = "simulator '" + simulator + "' returned no observable '" + p.observable + "'";
    } else {
      pr.value = it->second.value;
      pr.std_error = it->second.std_error;
      pr.ok = std::isfinite(pr.value) && std::isfinite(pr.std_error);
      if (!pr.ok) pr.error = "non-finite prediction of '" + p.observable + "'";
    }
    return pr;
  }
  auto xs = res.series.find(p.series_axis);
  auto ys = res.series.find(p.observable);
  if (xs == res.series.end() || ys == res.series.end()) {
    pr.error = "simulator returned no series '" + p.observable + "' against '" + p.series_axis + "'";
    return pr;
  }
  std::size_t lo = 0;
  double w = 0;
  const double x = p.covariates.at(p.series_axis);
  if (!interpolate(xs->second, ys->second, x, pr.value, lo, w)) {
    pr.error = "series '" + p.observable + "' does not cover " + p.series_axis + " = " + std::to_string(x);
    return pr;
  }
  auto se = res.series.find(p.observable + "_se");
  if (se != res.series.end() && se->second.size() == xs->second.size())
    pr.std_error = se->second[lo] + (lo + 1 < se->second.size() ? w * (se->second[lo + 1] - se->second[lo]) : 0.0);
  pr.ok = std::isfinite(pr.value) && std::isfinite(pr.std_error);
  if (!pr.ok) pr.error = "non-finite series value of '" + p.observable + "'";
  return pr;
}

}  // namespace

Prediction combine_replicates(const std::vector<Prediction>& all, std::size_t min_ok,
                              const std::vector<std::uint64_t>& seeds) {
  std::vector<Prediction> reps;
  std::vector<std::string> dropped;
  const Prediction* first_failed = nullptr;
  for (std::size_t i = 0; i < all.size(); ++i) {
    const auto& r = all[i];
    if (r.ok) {
      reps.push_back(r);
      continue;
    }
    if (!first_failed) first_failed = &r;
    dropped.push_back((i < seeds.size() ? "seed " + std::to_string(seeds[i]) : "replicate " + std::to_string(i + 1)) +
                      ": " + r.error);
  }
  // Every replicate must succeed unless the data set allows fewer (and never fewer than two: the
  // standard error is measured from the replicates' spread).
  const std::size_t need = min_ok == 0 ? all.size() : std::max<std::size_t>(2, std::min(min_ok, all.size()));
  if (first_failed && reps.size() < need) return *first_failed;
  if (reps.size() == 1) return reps.front();  // only when one replicate was asked for
  const double k = static_cast<double>(reps.size());
  double sum = 0, within2 = 0;
  for (const auto& r : reps) {
    sum += r.value;
    within2 += r.std_error * r.std_error;
  }
  const double mean = sum / k;
  double ss = 0;
  for (const auto& r : reps) ss += (r.value - mean) * (r.value - mean);
  const double between2 = ss / (k - 1);
  Prediction out;
  out.value = mean;
  out.std_error = std::sqrt(std::max(between2, within2 / k) / k);
  out.ok = std::isfinite(out.value) && std::isfinite(out.std_error);
  if (!out.ok) out.error = "non-finite mean of replicates";
  out.dropped = std::move(dropped);
  return out;
}

Predictions read_predictions(const RequestPlan& plan, const std::vector<SimulationResult>& results) {
  if (results.size() != plan.requests.size())
    throw std::runtime_error("executor returned " + std::to_string(results.size()) + " results for " +
                             std::to_string(plan.requests.size()) + " requests");
  Predictions out;
  out.requests = plan.requests.size();
  for (const auto& r : results) out.failed_requests += r.ok ? 0 : 1;
  for (std::size_t i = 0; i < plan.points.size(); ++i) {
    std::vector<Prediction> reps;
    std::vector<std::uint64_t> seeds;
    for (std::size_t q : plan.point_request[i]) {
      reps.push_back(read_point(*plan.points[i], results[q], plan.requests[q].simulator));
      seeds.push_back(plan.requests[q].seed);
    }
    out.points.push_back(combine_replicates(reps, i < plan.point_min_ok.size() ? plan.point_min_ok[i] : 0, seeds));
  }
  return out;
}

std::vector<Predictions> evaluate_batch(const Job& job, const std::vector<ParameterMap>& params, Executor& executor,
                                        const DataSelection& sel, const std::vector<std::uint64_t>& seeds) {
  if (!seeds.empty() && seeds.size() != params.size())
    throw std::invalid_argument("evaluate_batch: " + std::to_string(seeds.size()) + " seeds for " +
                                std::to_string(params.size()) + " parameter sets");
  std::vector<RequestPlan> plans;
  std::vector<SimulationRequest> batch;
  std::vector<std::size_t> offset;
  for (std::size_t k = 0; k < params.size(); ++k) {
    const auto& p = params[k];
    plans.push_back(plan_requests(job, p, sel, seeds.empty() ? std::optional<std::uint64_t>{} : seeds[k]));
    offset.push_back(batch.size());
    batch.insert(batch.end(), plans.back().requests.begin(), plans.back().requests.end());
  }
  const auto results = batch.empty() ? std::vector<SimulationResult>{} : executor.run(batch);
  if (results.size() != batch.size())
    throw std::runtime_error("executor returned " + std::to_string(results.size()) + " results for " +
                             std::to_string(batch.size()) + " requests");
  std::vector<Predictions> out;
  for (std::size_t k = 0; k < plans.size(); ++k) {
    const auto first = results.begin() + static_cast<std::ptrdiff_t>(offset[k]);
    std::vector<SimulationResult> mine(first, first + static_cast<std::ptrdiff_t>(plans[k].requests.size()));
    out.push_back(read_predictions(plans[k], mine));
  }
  return out;
}

Predictions evaluate(const Job& job, const ParameterMap& full_params, Executor& executor, const DataSelection& sel) {
  return evaluate_batch(job, {full_params}, executor, sel).front();
}

double whitened_residual(const DataPoint& point, const Prediction& p) {
  if (!p.ok) return kFailedResidual;
  return (point.value - p.value) / std::sqrt(point.sigma * point.sigma + p.std_error * p.std_error);
}

std::vector<double> whitened_residuals(const std::vector<const DataPoint*>& points, const Predictions& p) {
  std::vector<double> r(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) r[i] = whitened_residual(*points[i], p.points.at(i));
  return r;
}

}  // namespace tilth::calibration
