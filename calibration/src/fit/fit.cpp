// Runs a job's stages, then the final Jacobian, covariance, identifiability and residuals.
#include "tilth/calibration/fit/fit.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <set>

#include "tilth/calibration/emulator/emulator_stage.hpp"
#include "tilth/calibration/fit/objective.hpp"
#include "tilth/calibration/fit/optimisers.hpp"
#include "tilth/calibration/uncertainty/chi2.hpp"
#include "tilth/calibration/uncertainty/covariance.hpp"

namespace tilth::calibration {

namespace {

constexpr double kZ95 = 1.959963984540054;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

// The job's space with exactly `free` free (at their bounds) and everything else fixed at `current`.
ParameterSpace stage_space(const ParameterSpace& base, const std::vector<std::string>& free, const ParameterMap& current) {
  ParameterSpace s = base;
  for (const auto& spec : base.specs()) {
    if (spec.tie) continue;
    s.set_value(spec.name, current.at(spec.name));
    s.set_fixed(spec.name, std::find(free.begin(), free.end(), spec.name) == free.end());
  }
  return s;
}

std::vector<const ParameterSpec*> free_specs(const ParameterSpace& s) {
  std::vector<const ParameterSpec*> out;
  for (const auto& spec : s.specs())
    if (spec.free()) out.push_back(&spec);
  return out;
}

struct Tally {
  std::size_t requests = 0, failed = 0, failures_omitted = 0;
  std::vector<HistoryEntry> history;
  std::vector<FailureRecord> failures;
  void absorb(const StageObjective& o) {
    requests += o.requests();
    failed += o.failed_requests();
    const int offset = static_cast<int>(history.size());  // the objective's evaluations follow these
    for (auto f : o.failures()) {
      f.evaluation += offset;
      keep_failure(failures, failures_omitted, std::move(f));
    }
    failures_omitted += o.failures_omitted();
    for (auto h : o.history()) {
      h.evaluation = static_cast<int>(history.size()) + 1;
      h.best = history.empty() || h.stage != history.back().stage ? h.objective : std::min(h.objective, history.back().best);
      history.push_back(h);
    }
  }
  // The fit's history, requests and failure records: everything absorbed so far.
  void copy_to(FitResult& res) const {
    res.history = history;
    res.requests = requests;
    res.failed_simulations = failed;
    res.failures = failures;
    res.failures_omitted = failures_omitted;
  }
};

void hook_progress(StageObjective& obj, const FitOptions& options, const std::string& stage, int budget) {
  if (!options.progress) return;
  obj.on_evaluation = [&options, stage, budget](const HistoryEntry& h) {
    options.progress({stage, h.evaluation, budget, h.objective, h.best});
  };
}

// Standard errors of a stage's free parameters from its own Jacobian, scaled by the job's
// uncertainty rule on the stage's own χ² (= 2 × its objective at u) and degrees of freedom.
std::map<std::string, double> stage_errors(StageObjective& obj, const std::vector<double>& u, double objective,
                                           const Job& job, const OptimiserOptions& opt) {
  const auto J = unit_jacobian(obj, u, opt.diff_step);
  const auto specs = free_specs(obj.space());
  std::vector<double> theta;
  const auto phys = obj.physical(u);
  for (const auto* s : specs) theta.push_back(phys.at(s->name));
  const int dof = static_cast<int>(J.size()) - static_cast<int>(specs.size());
  const double factor = job.uncertainty.covariance_factor(2.0 * objective, dof);
  const auto cov = covariance_from_jacobian(J, specs, theta, job.uncertainty.rank_tolerance, factor);
  std::map<std::string, double> se;
  for (std::size_t j = 0; j < specs.size(); ++j) se[specs[j]->name] = cov.se[j];
  return se;
}

// The paper's way for c(v): a 1-D fit of the level at each covariate value, then a weighted line.
StageResult run_per_point_then_line(const Job& job, const Stage& stage, const ParameterSpace& space, ParameterMap& current,
                                    Executor& executor, const FitOptions& options, Tally& tally) {
  StageResult sr;
  sr.name = stage.name;
  sr.type = "per_point_then_line";
  sr.datasets = stage.datasets;
  sr.free = {stage.intercept, stage.slope};
  const DataSelection sel = stage.datasets.empty() ? DataSelection{} : select_datasets(job, stage.datasets);
  std::set<double> xs;
  for (const auto* p : selected_points(job, sel)) {
    auto it = p->covariates.find(stage.covariate);
    if (it != p->covariates.end()) xs.insert(it->second);
  }
  if (xs.size() < 2)
    throw std::invalid_argument("job '" + job.path + "': stage '" + stage.name + "' needs points at two or more values of " +
                                stage.covariate);
  ParameterMap level = current;
  level[stage.slope] = 0.0;  // c(x) = max(0, c + 0·x) = c at every x
  const ParameterSpace ss = stage_space(space, {stage.intercept}, level);
  const auto& spec = ss.spec(stage.intercept);
  const double clamp_floor = std::max(0.0, spec.lower);
  std::vector<double> lx, ly, lw;
  for (double x : xs) {
    Job sub = job;  // the points at this x only
    sub.datasets.clear();
    for (std::size_t d = 0; d < job.datasets.size(); ++d) {
      if (!sel.empty() && std::find(sel.begin(), sel.end(), d) == sel.end()) continue;
      JobDataSet jd = job.datasets[d];
      std::erase_if(jd.data.points, [&](const DataPoint& p) {
        auto it = p.covariates.find(stage.covariate);
        return it == p.covariates.end() || it->second != x;
      });
      if (!jd.data.points.empty()) sub.datasets.push_back(std::move(jd));
    }
    const std::string name = stage.name + "@" + stage.covariate + "=" + nlohmann::json(x).dump();
    StageObjective obj(sub, ss, {}, executor, name);
    hook_progress(obj, options, name, default_max_evaluations(stage.optimiser, 1));
    const auto out = optimise_1d(obj, ss.to_unit(ss.start_values())[0], stage.optimiser);
    const double c = ss.expand(out.u).at(stage.intercept);
    const auto se = stage_errors(obj, out.u, out.objective, sub, stage.optimiser).at(stage.intercept);
    tally.absorb(obj);
    sr.evaluations += obj.evaluations();
    sr.objective += out.objective;
    // A level at (or within 2 se of) the clamp says only "c(x) ≤ 0 here": the clamped line is flat
    // there, so such a value carries no information on the line and would bias it.
    const bool used = std::isfinite(se) && se > 0 && c > clamp_floor + 2 * se;
    sr.per_point.push_back({stage.covariate, x, c, se, used});
    if (used) {
      lx.push_back(x);
      ly.push_back(c);
      lw.push_back(1.0 / (se * se));
    }
  }
  if (lx.size() < 2)
    throw std::runtime_error("job '" + job.path + "': stage '" + stage.name + "': fewer than two " + stage.covariate +
                             " values have a level above the clamp; the line cannot be fitted");
  // Weighted least squares c = a + b x, covariance (XᵀWX)⁻¹.
  double S = 0, Sx = 0, Sxx = 0, Sy = 0, Sxy = 0;
  for (std::size_t k = 0; k < lx.size(); ++k) {
    S += lw[k];
    Sx += lw[k] * lx[k];
    Sxx += lw[k] * lx[k] * lx[k];
    Sy += lw[k] * ly[k];
    Sxy += lw[k] * lx[k] * ly[k];
  }
  const double det = S * Sxx - Sx * Sx;
  // The line must lie in the parameters' boxes (the final Jacobian works in the unit box).
  const auto& sspec = space.spec(stage.slope);
  const double a = std::clamp((Sxx * Sy - Sx * Sxy) / det, spec.lower, spec.upper);
  const double b = std::clamp((S * Sxy - Sx * Sy) / det, sspec.lower, sspec.upper);
  current[stage.intercept] = a;
  current[stage.slope] = b;
  sr.values = {{stage.intercept, a}, {stage.slope, b}};
  sr.se = {{stage.intercept, std::sqrt(Sxx / det)}, {stage.slope, std::sqrt(S / det)}};
  return sr;
}

// Per point: the prediction's scatter between specimen sets at θ̂ (JobDataSet::scatter_probes), as
// the error of one prediction: the sample sd over the centre and the probes, over √replicates.
// NaN where a data set is not probed or fewer than two of its runs succeeded. A probe batch that
// fails as a whole only loses its values.
std::vector<double> probe_scatter(const Job& job, const ParameterMap& at, const Predictions& centre, Executor& executor) {
  const std::size_t n = centre.points.size();
  std::vector<double> out(n, kNaN);
  int probes = 0, block = 1;
  for (const auto& jd : job.datasets) {
    probes = std::max(probes, jd.scatter_probes);
    block = std::max(block, jd.replicates);
  }
  if (probes == 0) return out;
  std::vector<std::size_t> offset;  // first point of each data set in the job's point order
  std::size_t o = 0;
  for (const auto& jd : job.datasets) {
    offset.push_back(o);
    o += jd.data.points.size();
  }
  if (o != n) return out;  // a data selection the probes do not cover
  std::vector<std::vector<double>> values(n);
  for (std::size_t i = 0; i < n; ++i)
    if (centre.points[i].ok) values[i].push_back(centre.points[i].value);
  for (int j = 0; j < probes; ++j) {
    DataSelection sel;
    for (std::size_t d = 0; d < job.datasets.size(); ++d)
      if (job.datasets[d].scatter_probes > j) sel.push_back(d);
    Job probe = job;
    probe.seed = job.seed + static_cast<std::uint64_t>((2 + j) * block);
    Predictions p;
    try {
      p = evaluate_batch(probe, {at}, executor, sel).front();
    } catch (const std::exception&) {
      continue;
    }
    std::size_t k = 0;
    for (std::size_t d : sel)
      for (std::size_t q = 0; q < job.datasets[d].data.points.size() && k < p.points.size(); ++q, ++k)
        if (p.points[k].ok) values[offset[d] + q].push_back(p.points[k].value);
  }
  for (std::size_t d = 0; d < job.datasets.size(); ++d) {
    if (job.datasets[d].scatter_probes == 0) continue;
    for (std::size_t q = 0; q < job.datasets[d].data.points.size(); ++q) {
      const auto& v = values[offset[d] + q];
      if (v.size() < 2) continue;
      double mean = 0, ss = 0;
      for (double x : v) mean += x / static_cast<double>(v.size());
      for (double x : v) ss += (x - mean) * (x - mean);
      out[offset[d] + q] = std::sqrt(ss / static_cast<double>(v.size() - 1) / std::max(1, job.datasets[d].replicates));
    }
  }
  return out;
}

// A stochastic prediction (a mean of replicate DEM specimens) scatters by its se at every parameter
// set, so a difference over the step h carries a noise energy N = Σ_i 2 se_i²/(σ_i² + se_i²) in
// whitened units, and a column's energy S = h² Σ_i (∂r_i/∂u)² is about its signal's plus N. When
// S ≤ N the column is indistinguishable from the scatter: the information corrected for it
// (final_evaluation) is zero there and the parameter would be reported not identified, although a
// wider step may resolve it (a tool-friction ratio refitted on two-specimen soil-bin means had
// S/N 0.91 at the job's 0.05). Such a column is measured again at kWideStepFactor × its step, and
// again, until S > kResolvedSignalToNoise · N (the diagnosis's threshold for a difference that
// stands out) or the step reaches kMaxWideStep; the other columns' points are memo hits. A column
// with any information left keeps its step: a wider one is a secant, less local than the
// linearisation the intervals stand on. A deterministic model (se = 0) is never widened.
constexpr double kWideStepFactor = 4.0, kResolvedSignalToNoise = 4.0, kMaxWideStep = 0.25;

std::vector<WidenedStep> widen_noise_dominated_steps(StageObjective& fobj, const std::vector<double>& u, double step,
                                                     const Predictions& centre, const std::vector<std::string>& cols,
                                                     const std::vector<double>& sigma,
                                                     std::vector<std::vector<double>>& J, std::vector<double>& spacing) {
  double noise = 0.0;
  for (std::size_t i = 0; i < sigma.size(); ++i) {
    const auto& pred = centre.points[i];
    if (!pred.ok || !(pred.std_error > 0.0)) continue;
    noise += 2.0 * pred.std_error * pred.std_error / (sigma[i] * sigma[i] + pred.std_error * pred.std_error);
  }
  std::vector<WidenedStep> widened;
  if (!(noise > 0.0)) return widened;
  auto signal_to_noise = [&](const std::vector<std::vector<double>>& M, const std::vector<double>& h, std::size_t j) {
    double e = 0.0;
    for (const auto& row : M) e += row[j] * row[j];
    return e * h[j] * h[j] / noise;
  };
  if (step >= kMaxWideStep) return widened;
  const std::size_t p = cols.size();
  std::vector<double> steps(p, step);
  std::vector<bool> widening(p, false);
  std::vector<std::size_t> record(p, 0);  // column → its entry in `widened`
  for (std::size_t j = 0; j < p; ++j) {
    const double sn = signal_to_noise(J, spacing, j);
    if (!(sn <= 1.0)) continue;
    widening[j] = true;
    record[j] = widened.size();
    widened.push_back({cols[j], step, step, sn, sn});
  }
  while (std::find(widening.begin(), widening.end(), true) != widening.end()) {
    for (std::size_t j = 0; j < p; ++j)
      if (widening[j]) steps[j] = std::min(kMaxWideStep, kWideStepFactor * steps[j]);
    std::vector<double> wide_spacing;
    const auto Jw = unit_jacobian(fobj, u, steps, &wide_spacing);
    for (std::size_t j = 0; j < p; ++j) {
      if (!widening[j]) continue;
      for (std::size_t i = 0; i < J.size(); ++i) J[i][j] = Jw[i][j];
      spacing[j] = wide_spacing[j];
      auto& w = widened[record[j]];
      w.widened_step = steps[j];
      w.widened_signal_to_noise = signal_to_noise(J, spacing, j);
      if (w.widened_signal_to_noise > kResolvedSignalToNoise || steps[j] >= kMaxWideStep) widening[j] = false;
    }
  }
  return widened;
}

// The fit's parameter table: every parameter of the job at `current`, with the intervals of `cov`
// for those in `cols` (the covariance's columns; u_star their unit-box point).
void fill_parameters(const Job& job, const ParameterSpace& fs, const ParameterMap& current, const std::vector<double>& u_star,
                     const std::vector<std::string>& cols, const CovarianceResult& cov, FitResult& res) {
  const std::size_t p = cols.size();
  std::map<std::string, std::size_t> col_of;
  for (std::size_t j = 0; j < p; ++j) col_of[cols[j]] = j;
  for (const auto& spec : job.parameters.specs()) {
    FittedParameter fp;
    fp.name = spec.name;
    fp.unit = spec.unit;
    fp.value = current.at(spec.name);
    fp.start = spec.tie ? job.parameters.start_values().at(spec.name) : spec.start;
    fp.lower = spec.lower;
    fp.upper = spec.upper;
    fp.scale = spec.scale;
    if (spec.tie)
      fp.tie = tie_text(*spec.tie);
    // A tied parameter inherits its target's uncertainty, scaled by the factor.
    const std::string& src = spec.tie ? spec.tie->target : spec.name;
    const double factor = spec.tie ? std::abs(spec.tie->factor) : 1.0;
    auto it = col_of.find(src);
    fp.free = !spec.tie && it != col_of.end();
    fp.fixed = !spec.tie && it == col_of.end();
    fp.se = kNaN;
    fp.interval_lo = fp.interval_hi = fp.value;
    if (it != col_of.end()) {
      const std::size_t j = it->second;
      const auto& sspec = fs.spec(src);
      fp.identified = cov.identified[j];
      if (!fp.identified) {
        fp.interval_lo = factor * sspec.lower;
        fp.interval_hi = factor * sspec.upper;
      } else if (sspec.scale == Scale::log) {
        fp.se = factor * cov.se[j];
        fp.interval_lo = fp.value * std::exp(-kZ95 * cov.se_log[j]);
        fp.interval_hi = fp.value * std::exp(kZ95 * cov.se_log[j]);
      } else {
        fp.se = factor * cov.se[j];
        fp.interval_lo = fp.value - kZ95 * fp.se;
        fp.interval_hi = fp.value + kZ95 * fp.se;
      }
      const double u = u_star[j];
      fp.at_bound = u < 1e-6 || u > 1 - 1e-6;
    }
    res.parameters.push_back(fp);
  }
}

// The fit's per-point table: predictions, their errors and residuals, in data order.
void fill_points(const Job& job, const Predictions& predictions, const std::vector<double>& residuals,
                 const std::vector<double>& scatter, FitResult& res) {
  std::size_t i = 0;
  for (const auto& jd : job.datasets)
    for (const auto& pt : jd.data.points) {
      PointResult pr;
      pr.dataset = jd.id;
      pr.label = pt.label;
      pr.observable = pt.observable;
      pr.series_axis = pt.series_axis;
      pr.covariates = pt.covariates;
      pr.measured = pt.value;
      pr.sigma = pt.sigma;
      const auto& pred = predictions.points[i];
      pr.prediction = pred.ok ? pred.value : kNaN;
      pr.prediction_se = pred.ok ? pred.std_error : kNaN;
      pr.scatter_se = scatter[i];
      pr.ok = pred.ok;
      pr.error = pred.error;
      pr.dropped = pred.dropped;
      pr.residual = residuals[i];
      res.points.push_back(pr);
      ++i;
    }
}

// Per free parameter in `cols`, 1.96 × the standard error the information J_dataᵀJ_data gives
// (rows ∂f_i/∂u_j / σ_i): the data-only half-width. NaN where that information is null.
void set_data_only_half_widths(const ParameterSpace& fs, const ParameterMap& current, const std::vector<std::string>& cols,
                               const std::vector<std::vector<double>>& J_data, FitResult& res) {
  const auto specs = free_specs(fs);
  std::vector<double> theta;
  for (const auto* s : specs) theta.push_back(current.at(s->name));
  const auto bound = covariance_from_jacobian(J_data, specs, theta, 1e-9, 1.0);
  for (auto& fp : res.parameters) {
    const auto it = std::find(cols.begin(), cols.end(), fp.name);
    if (it == cols.end() || !fp.free) continue;
    const auto j = static_cast<std::size_t>(it - cols.begin());
    if (bound.identified[j]) fp.data_only_half_width = kZ95 * bound.se[j];
  }
}

// Per free parameter, the 95% half-width the data alone allow (the Cramér–Rao bound): the
// information of the model's mean sensitivities weighed by the data's σ only, and the priors'. J_whitened has rows
// ∂r_i/∂u_j with r_i whitened by √(σ_i² + se_i²) (se from `predictions`), then any prior rows.
void set_data_only_half_widths(const Job& job, const ParameterSpace& fs, const ParameterMap& current,
                               const std::vector<std::string>& cols, const std::vector<std::vector<double>>& J_whitened,
                               const Predictions& predictions, FitResult& res) {
  if (cols.empty()) return;
  const auto points = selected_points(job);
  std::vector<std::vector<double>> Jd;
  for (std::size_t i = 0; i < points.size() && i < J_whitened.size(); ++i) {
    const auto& pred = predictions.points[i];
    const double s2 = points[i]->sigma * points[i]->sigma;
    const double se2 = pred.ok ? pred.std_error * pred.std_error : 0.0;
    auto row = J_whitened[i];
    for (double& x : row) x *= std::sqrt((s2 + se2) / s2);
    Jd.push_back(std::move(row));
  }
  // The prior rows stay as they are: a prior is earlier data, not model scatter.
  for (std::size_t i = points.size(); i < J_whitened.size(); ++i) Jd.push_back(J_whitened[i]);
  set_data_only_half_widths(fs, current, cols, Jd, res);
}

// The final evaluation at `current` and the Jacobian over all data and the parameters in
// `ever_free` (kept in the job's order): χ², covariance, intervals, per-point results, and the
// tally's history, requests and failures.
void final_evaluation(const Job& job, const ParameterMap& current, const std::vector<std::string>& ever_free,
                      Executor& executor, Tally& tally, FitResult& res) {
  std::vector<std::string> cols;
  for (const auto& s : job.parameters.specs())
    if (std::find(ever_free.begin(), ever_free.end(), s.name) != ever_free.end()) cols.push_back(s.name);
  const ParameterSpace fs = stage_space(job.parameters, cols, current);
  StageObjective fobj(job, fs, {}, executor, "final");
  const auto u_star = fs.to_unit(current);
  const auto centre = fobj.evaluate_one(u_star);
  const auto points = selected_points(job);
  std::vector<double> spacing;
  auto Jr = cols.empty() ? std::vector<std::vector<double>>(fobj.n_residuals())
                               : unit_jacobian(fobj, u_star, job.optimiser.diff_step, &spacing);
  const std::size_t n = points.size(), p = cols.size();
  std::vector<double> sigma(n);
  for (std::size_t i = 0; i < n; ++i) sigma[i] = points[i]->sigma;
  const auto widened = cols.empty() ? std::vector<WidenedStep>{}
                                    : widen_noise_dominated_steps(fobj, u_star, job.optimiser.diff_step,
                                                                  centre.predictions, cols, sigma, Jr, spacing);
  // A stochastic prediction (a mean of replicate DEM specimens, se > 0) scatters by its se at
  // every parameter set, so each difference quotient carries noise of variance
  // (se₊² + se₋²)/((σ² + se²) h²) ≈ 2 se²/((σ² + se²) h²), which inflates JᵀJ and would make the
  // intervals far too narrow (a reduced soil-bin baseline gave E_c ± 0.01%). The covariance
  // subtracts it. A deterministic model (se = 0) is untouched.
  //
  // Where the probes measured a larger scatter than the run's own error, that scatter is the
  // prediction's error against a specimen the model did not make (the data's): its row of J is
  // re-weighted from 1/√(σ² + se²) to 1/√(σ² + s²). The difference quotients themselves stay as
  // they are: they are taken on the fit's own specimens (common random numbers), and the jump
  // between neighbouring θ on one packing is not what the probes measure (between packings). Counting
  // the probes' scatter there too left the reduced static stage with no information at all.
  const std::vector<double> scatter = probe_scatter(job, current, centre.predictions, executor);
  const auto J_residuals = Jr;  // fit.json's J stays the residuals' own (the diagnosis projects r with it)
  std::vector<double> weight_var(n, 0.0);  // σ² + the prediction's error², as the intervals weight it
  for (std::size_t i = 0; i < n; ++i) {
    const auto& pred = centre.predictions.points[i];
    const double s2 = points[i]->sigma * points[i]->sigma;
    weight_var[i] = s2 + (pred.ok ? pred.std_error * pred.std_error : 0.0);
    if (!pred.ok || !(std::isfinite(scatter[i]) && scatter[i] > pred.std_error)) continue;
    const double w = std::sqrt(weight_var[i] / (s2 + scatter[i] * scatter[i]));
    weight_var[i] = s2 + scatter[i] * scatter[i];
    for (double& x : Jr[i]) x *= w;
  }
  std::vector<double> jacobian_noise;
  for (std::size_t i = 0; i < n && !cols.empty(); ++i) {
    const auto& pred = centre.predictions.points[i];
    if (!pred.ok || !(pred.std_error > 0.0)) continue;
    const double se = pred.std_error;
    const double v = 2.0 * se * se / weight_var[i];
    if (jacobian_noise.empty()) jacobian_noise.assign(p, 0.0);
    for (std::size_t j = 0; j < p; ++j) jacobian_noise[j] += v / (spacing[j] * spacing[j]);
  }
  double chi2 = 0;
  for (std::size_t i = 0; i < n; ++i) chi2 += centre.residuals[i] * centre.residuals[i];
  res.chi2 = chi2;
  res.n_points = static_cast<int>(n);
  res.dof = static_cast<int>(n) - static_cast<int>(p);
  res.p_value = res.dof > 0 ? chi2_sf(chi2, res.dof) : kNaN;
  res.objective = centre.objective;
  const double var_scale = job.uncertainty.covariance_factor(chi2, res.dof);
  res.covariance_scale = var_scale;
  const auto specs = free_specs(fs);
  std::vector<double> theta;
  for (const auto* s : specs) theta.push_back(current.at(s->name));
  const auto cov = covariance_from_jacobian(Jr, specs, theta, job.uncertainty.rank_tolerance, var_scale, jacobian_noise);
  res.free_parameters = cols;
  res.covariance = cov.covariance;
  res.correlation = cov.correlation;
  res.identifiability = cov.identifiability;
  res.identifiability.widened_steps = widened;
  // fit.json's J = L⁻¹ ∂f/∂θ = −∂r/∂θ, in physical units of θ.
  res.jacobian.assign(n, std::vector<double>(p, 0.0));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < p; ++j) res.jacobian[i][j] = -J_residuals[i][j] / specs[j]->dtheta_du(theta[j]);

  fill_parameters(job, fs, current, u_star, cols, cov, res);
  fill_points(job, centre.predictions, centre.residuals, scatter, res);
  set_data_only_half_widths(job, fs, current, cols, J_residuals, centre.predictions, res);
  tally.absorb(fobj);
  tally.copy_to(res);
}

// The final evaluation of a job whose last stage was fitted on its emulator over every free
// parameter and all data: the points are the confirmation's DEM means at θ̂, the covariance the
// emulator's Laplace (Gauss–Newton information of its mean, weighed by σ² + its variance), the
// fit.json Jacobian the emulator's mean sensitivities: no finite difference of the simulator.
void emulator_final_evaluation(const Job& job, const ParameterMap& current, const std::vector<std::string>& cols,
                               const std::string& stage, const EmulatorStage& es, StageObjective& obj, Tally& tally,
                               FitResult& res) {
  const ParameterSpace& fs = obj.space();
  const auto points = selected_points(job);
  const std::size_t n = points.size(), p = cols.size();
  const auto like = stage_likelihood(es);
  const auto& u = es.outcome.u;
  const auto Jw = like.whitened_jacobian(u);
  Predictions confirmed;
  confirmed.points = es.confirmation.dem;
  const auto residuals = whitened_residuals(points, confirmed);
  double chi2 = 0;
  for (double r : residuals) chi2 += r * r;
  res.chi2 = chi2;
  res.n_points = static_cast<int>(n);
  res.dof = static_cast<int>(n) - static_cast<int>(p);
  res.p_value = res.dof > 0 ? chi2_sf(chi2, res.dof) : kNaN;
  res.objective = 0.5 * chi2;
  // The covariance rule (scale_by_chi2, birge_ratio) reads the misfit on the emulator, whose
  // variance is the one the intervals weigh the points by.
  const double var_scale = job.uncertainty.covariance_factor(like.chi2(u), res.dof);
  res.covariance_scale = var_scale;
  const auto specs = free_specs(fs);
  std::vector<double> theta;
  for (const auto* s : specs) theta.push_back(current.at(s->name));
  const auto cov = covariance_from_jacobian(Jw, specs, theta, job.uncertainty.rank_tolerance, var_scale);
  res.free_parameters = cols;
  res.covariance = cov.covariance;
  res.correlation = cov.correlation;
  res.identifiability = cov.identifiability;
  // fit.json's J = L⁻¹ ∂f/∂θ at the confirmation's weights, in physical units.
  res.jacobian.assign(n, std::vector<double>(p, 0.0));
  for (std::size_t i = 0; i < n; ++i) {
    const auto g = es.emulators.gradient(i, u);
    const auto& pred = es.confirmation.dem[i];
    const double w = std::sqrt(points[i]->sigma * points[i]->sigma + (pred.ok ? pred.std_error * pred.std_error : 0.0));
    for (std::size_t j = 0; j < p; ++j) res.jacobian[i][j] = g[j] / w / specs[j]->dtheta_du(theta[j]);
  }
  fill_parameters(job, fs, current, u, cols, cov, res);
  fill_points(job, confirmed, residuals, std::vector<double>(n, kNaN), res);
  set_data_only_half_widths(fs, current, cols, like.data_only_jacobian(u), res);
  res.emulator[stage] = es.report;
  tally.absorb(obj);
  tally.copy_to(res);
}

// A result's identity: which job, seed and loss it belongs to.
FitResult result_for(const Job& job) {
  FitResult res;
  res.job_file = job.path;
  res.job_name = job.name;
  res.seed = job.seed;
  res.loss = job.loss;
  return res;
}

}  // namespace

namespace {

// The job's stages; a job without any is one fit stage over all data and free parameters.
std::vector<Stage> fit_stages(const Job& job) {
  std::vector<Stage> stages = job.stages;
  if (stages.empty()) {
    Stage s;
    s.name = "fit";
    s.free = job.parameters.free_names();
    s.optimiser = job.optimiser;
    stages.push_back(s);
  }
  return stages;
}

std::string stage_field(const Job& job, std::size_t k) {
  return job.stages.empty() ? "optimiser" : "stages[" + std::to_string(k) + "].optimiser";
}

}  // namespace

void check_emulator_budgets(const Job& job) {
  const std::vector<Stage> stages = fit_stages(job);
  const ParameterMap start = job.parameters.start_values();
  for (std::size_t k = 0; k < stages.size(); ++k) {
    const Stage& stage = stages[k];
    if (stage.type == StageType::per_point_then_line || stage.optimiser.method != "emulator") continue;
    const ParameterSpace ss = stage_space(job.parameters, stage.free, start);
    const DataSelection sel = stage.datasets.empty() ? DataSelection{} : select_datasets(job, stage.datasets);
    const std::size_t p = ss.n_free();
    const std::size_t per_set = p == 0 ? 1 : plan_requests(job, ss.expand(std::vector<double>(p, 0.5)), sel).requests.size();
    emulator_budget(stage.optimiser, p, per_set, "job '" + job.path + "': " + stage_field(job, k));
  }
}

FitResult run_fit(const Job& job, Executor& executor, const FitOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t sims0 = executor.simulations_run();
  // Every emulator stage's design and budget, before the first stage runs.
  check_emulator_budgets(job);
  FitResult res = result_for(job);

  const std::vector<Stage> stages = fit_stages(job);
  ParameterMap current = job.parameters.start_values();
  std::vector<std::string> ever_free;
  auto note_free = [&](const std::string& n) {
    if (std::find(ever_free.begin(), ever_free.end(), n) == ever_free.end()) ever_free.push_back(n);
  };
  Tally tally;
  bool converged = true;
  std::vector<std::string> methods;
  // A fit stage's record at `current`: its values (noted as free), objective and evaluations; its
  // outcome joins the fit's message and convergence.
  auto record_stage = [&](const Stage& stage, const ParameterSpace& ss, const OptimiserOutcome& out, int evaluations) {
    StageResult sr;
    sr.name = stage.name;
    sr.type = "fit";
    sr.datasets = stage.datasets;
    sr.free = ss.free_names();
    for (const auto& n : sr.free) {
      sr.values[n] = current.at(n);
      note_free(n);
    }
    sr.objective = out.objective;
    sr.evaluations = evaluations;
    converged = converged && out.converged;
    if (!res.message.empty()) res.message += "; ";
    res.message += stage.name + ": " + out.message;
    return sr;
  };
  // The last stage, when the emulator fitted it over all data: the final evaluation is its own.
  std::unique_ptr<EmulatorStage> last_emulator;
  std::unique_ptr<StageObjective> last_emulator_objective;
  for (const auto& stage : stages) {
    if (std::find(methods.begin(), methods.end(), stage.optimiser.method) == methods.end()) methods.push_back(stage.optimiser.method);
    if (stage.type == StageType::per_point_then_line) {
      res.stages.push_back(run_per_point_then_line(job, stage, job.parameters, current, executor, options, tally));
      note_free(stage.intercept);
      note_free(stage.slope);
      if (!res.message.empty()) res.message += "; ";
      res.message += stage.name + ": 1-D fits then weighted line";
      continue;
    }
    const ParameterSpace ss = stage_space(job.parameters, stage.free, current);
    const DataSelection sel = stage.datasets.empty() ? DataSelection{} : select_datasets(job, stage.datasets);
    if (stage.optimiser.method == "emulator") {
      auto obj = std::make_unique<StageObjective>(job, ss, sel, executor, stage.name);
      hook_progress(*obj, options, stage.name, default_max_evaluations(stage.optimiser, ss.n_free()));
      const std::string field = stage_field(job, static_cast<std::size_t>(&stage - stages.data()));
      EmulatorStage es = run_emulator_stage(*obj, job, field, stage.optimiser);
      if (options.emulator_stage) options.emulator_stage(es, *obj);
      current = ss.expand(es.outcome.u);
      res.stages.push_back(record_stage(stage, ss, es.outcome, obj->evaluations()));
      for (const auto& f : es.findings) res.findings.push_back(stage.name + ": " + f);
      if (&stage == &stages.back() && sel.empty()) {
        last_emulator = std::make_unique<EmulatorStage>(std::move(es));
        last_emulator_objective = std::move(obj);
      } else {
        res.emulator[stage.name] = es.report;
        tally.absorb(*obj);
      }
      continue;
    }
    StageObjective obj(job, ss, sel, executor, stage.name);
    hook_progress(obj, options, stage.name, default_max_evaluations(stage.optimiser, ss.n_free()));
    const auto out = optimise(obj, ss.to_unit(current), stage.optimiser, job.seed, job.loss);
    current = ss.expand(out.u);
    StageResult sr = record_stage(stage, ss, out, obj.evaluations());
    if (stages.size() > 1) sr.se = stage_errors(obj, out.u, out.objective, job, stage.optimiser);
    tally.absorb(obj);
    res.stages.push_back(sr);
  }
  res.optimiser = methods.size() == 1 ? methods.front() : nlohmann::json(methods).dump();
  res.converged = converged;

  std::vector<std::string> cols;  // every parameter free in some stage, in the job's order
  for (const auto& spec : job.parameters.specs())
    if (std::find(ever_free.begin(), ever_free.end(), spec.name) != ever_free.end()) cols.push_back(spec.name);
  if (last_emulator && last_emulator_objective->free_names() == cols) {
    emulator_final_evaluation(job, current, cols, stages.back().name, *last_emulator, *last_emulator_objective, tally, res);
  } else {
    if (last_emulator) {
      // Parameters fitted in earlier stages have no emulator here: the joint intervals come from
      // the simulator's differences, as in the other paths.
      res.emulator[stages.back().name] = last_emulator->report;
      tally.absorb(*last_emulator_objective);
    }
    auto findings = std::move(res.findings);
    final_evaluation(job, current, ever_free, executor, tally, res);
    res.findings = std::move(findings);
  }
  res.simulations = executor.simulations_run() - sims0;
  // Single-stage jobs: the stage's errors are the final ones.
  if (stages.size() == 1 && res.stages.front().type == "fit")
    for (const auto& name : res.stages.front().free) res.stages.front().se[name] = res.parameter(name).se;
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

FitResult evaluate_fit(const Job& job, Executor& executor) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t sims0 = executor.simulations_run();
  FitResult res = result_for(job);
  res.optimiser = "none (evaluated at the start values)";
  res.message = "evaluated at the start values, no optimisation";
  res.converged = true;
  Tally tally;
  final_evaluation(job, job.parameters.start_values(), job.parameters.free_names(), executor, tally, res);
  res.simulations = executor.simulations_run() - sims0;
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace tilth::calibration
