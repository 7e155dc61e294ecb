// A stage fitted from designs of runs and per-point Gaussian-process emulators
// (emulator_stage.hpp says what each step does and why).
#include "tilth/calibration/emulator/emulator_stage.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include <Eigen/Dense>

#include "tilth/calibration/uncertainty/chi2.hpp"

namespace tilth::calibration {

namespace {

constexpr double kZ95 = 1.959963984540054;
// Candidates a refinement wave chooses its points among: quasi-random over the box, and drawn
// from the Laplace posterior at twice its width (a posterior narrower than the quasi-random
// spacing would otherwise hold none of them).
constexpr std::size_t kBoxCandidates = 2048, kPosteriorCandidates = 512;
// A candidate is plausible when its −ln posterior is within ½ χ²_p(kPlausible) of the mode's.
constexpr double kPlausible = 0.999;
// Latin hypercubes drawn to pick the maximin one from.
constexpr int kLhsDraws = 20;
// A confirmation that disagrees with the emulator at this p-value or below is a finding.
constexpr double kConfirmAlpha = 0.01;

double squared_distance(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0.0;
  for (std::size_t j = 0; j < a.size(); ++j) d += (a[j] - b[j]) * (a[j] - b[j]);
  return d;
}

double min_distance(const std::vector<double>& x, const std::vector<std::vector<double>>& set) {
  double m = std::numeric_limits<double>::infinity();
  for (const auto& s : set) m = std::min(m, squared_distance(x, s));
  return m;
}

std::vector<std::vector<double>> initial_design(std::size_t n, std::size_t p, const OptimiserOptions& o, std::uint64_t seed) {
  if (o.design == "sobol") return sobol_points(n, p);
  std::vector<std::vector<double>> best;
  double best_spread = -1.0;
  for (int t = 0; t < kLhsDraws; ++t) {
    auto d = latin_hypercube(n, p, seed + static_cast<std::uint64_t>(t));
    double spread = std::numeric_limits<double>::infinity();
    for (std::size_t a = 0; a < d.size(); ++a)
      for (std::size_t b = a + 1; b < d.size(); ++b) spread = std::min(spread, squared_distance(d[a], d[b]));
    if (spread > best_spread) {
      best_spread = spread;
      best = std::move(d);
    }
  }
  return best;
}

// χ²_p quantile by bisection on the survival function.
double chi2_quantile(double prob, double dof) {
  double lo = 0.0, hi = 10.0 * dof + 50.0;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (1.0 - chi2_sf(mid, dof) < prob) lo = mid;
    else hi = mid;
  }
  return 0.5 * (lo + hi);
}

// Laplace covariance in the unit box: the pseudo-inverse of JᵀJ (directions with no information
// get the box's width, so the next wave spreads along them).
Eigen::MatrixXd unit_covariance(const std::vector<std::vector<double>>& J, std::size_t p) {
  Eigen::MatrixXd info = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(p), static_cast<Eigen::Index>(p));
  for (const auto& row : J)
    for (std::size_t a = 0; a < p; ++a)
      for (std::size_t b = 0; b < p; ++b) info(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)) += row[a] * row[b];
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(info);
  Eigen::VectorXd inv = eig.eigenvalues();
  for (Eigen::Index k = 0; k < inv.size(); ++k) inv[k] = inv[k] > 1.0 ? 1.0 / inv[k] : 1.0;
  return eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
}

std::vector<double> half_widths(const Eigen::MatrixXd& cov) {
  std::vector<double> hw;
  for (Eigen::Index j = 0; j < cov.rows(); ++j) hw.push_back(std::min(0.5, kZ95 * std::sqrt(std::max(0.0, cov(j, j)))));
  return hw;
}

// Points of the next wave: the mode, then maximin among the plausible candidates.
std::vector<std::vector<double>> wave_points(const EmulatorLikelihood& like, const std::vector<double>& mode,
                                             const Eigen::MatrixXd& cov, const std::vector<std::vector<double>>& design,
                                             std::size_t count, std::uint64_t seed) {
  const std::size_t p = mode.size();
  std::vector<std::vector<double>> candidates = sobol_points(kBoxCandidates, p);
  Eigen::LLT<Eigen::MatrixXd> chol(4.0 * cov + 1e-12 * Eigen::MatrixXd::Identity(cov.rows(), cov.cols()));
  const Eigen::MatrixXd L = chol.matrixL();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  std::vector<std::vector<double>> local;
  for (std::size_t k = 0; k < kPosteriorCandidates; ++k) {
    Eigen::VectorXd z(static_cast<Eigen::Index>(p));
    for (auto& x : z) x = N(rng);
    const Eigen::VectorXd d = L * z;
    std::vector<double> c(p);
    for (std::size_t j = 0; j < p; ++j) c[j] = std::clamp(mode[j] + d[static_cast<Eigen::Index>(j)], 0.0, 1.0);
    local.push_back(c);
  }
  candidates.insert(candidates.end(), local.begin(), local.end());
  const double cut = like.negative_log_posterior(mode) + 0.5 * chi2_quantile(kPlausible, static_cast<double>(p));
  std::vector<std::vector<double>> plausible;
  for (const auto& c : candidates)
    if (like.negative_log_posterior(c) <= cut) plausible.push_back(c);
  if (plausible.size() < count) plausible = local;  // the posterior is narrower than any candidate spacing
  std::vector<std::vector<double>> chosen = {mode};
  std::vector<std::vector<double>> taken = design;
  taken.push_back(mode);
  while (chosen.size() < count && !plausible.empty()) {
    std::size_t best = 0;
    double best_d = -1.0;
    for (std::size_t k = 0; k < plausible.size(); ++k) {
      const double d = min_distance(plausible[k], taken);
      if (d > best_d) {
        best_d = d;
        best = k;
      }
    }
    chosen.push_back(plausible[best]);
    taken.push_back(plausible[best]);
    plausible.erase(plausible.begin() + static_cast<std::ptrdiff_t>(best));
  }
  return chosen;
}

std::vector<PriorTerm> prior_terms(const StageObjective& obj) {
  std::vector<PriorTerm> out;
  const auto& names = obj.free_names();
  for (std::size_t k = 0; k < names.size(); ++k) {
    const auto& spec = obj.space().spec(names[k]);
    if (spec.prior) out.push_back({k, &spec});
  }
  return out;
}

nlohmann::json physical_point(const StageObjective& obj, const std::vector<double>& u) {
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t k = 0; k < u.size(); ++k) j[obj.free_names()[k]] = obj.space().spec(obj.free_names()[k]).from_unit(u[k]);
  return j;
}

nlohmann::json physical_half_widths(const StageObjective& obj, const std::vector<double>& u, const std::vector<double>& hw) {
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t k = 0; k < u.size(); ++k) {
    const auto& spec = obj.space().spec(obj.free_names()[k]);
    j[obj.free_names()[k]] = hw[k] * spec.dtheta_du(spec.from_unit(u[k]));
  }
  return j;
}

EmulatorConfirmation confirm(StageObjective& obj, const EmulatorStage& st, const std::vector<std::uint64_t>& seeds) {
  EmulatorConfirmation c;
  const auto& u = st.outcome.u;
  std::vector<StageObjective::Evaluation> sets;
  if (seeds.empty()) sets = obj.evaluate({u});
  else sets = obj.evaluate_on(std::vector<std::vector<double>>(seeds.size(), u), seeds);
  const std::size_t n = st.y.size();
  const double count = static_cast<double>(sets.size());
  int dof = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<Prediction> per_set;
    double known = 0.0;
    for (const auto& e : sets) {
      per_set.push_back(e.predictions.points.at(i));
      known += e.predictions.points[i].std_error * e.predictions.points[i].std_error / count;
    }
    c.dem.push_back(combine_replicates(per_set, per_set.size() >= 2 ? 2 : 0));
    c.emulator.push_back(st.emulators.predict(i, u));
    auto& d = c.dem.back();
    if (!d.ok) {
      c.z.push_back(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    // The mean's error from the scatter the emulator learned over every design run (its nugget),
    // not from the spread of these few sets: with two sets that spread is a one-degree-of-freedom
    // guess, and the fit's weighted SS (its points are these means) would swing with it.
    d.std_error = std::sqrt((st.emulators.gp(i).nugget_variance() + known) / count);
    const double var = c.emulator.back().variance + (st.emulators.gp(i).nugget_variance() + known) / count;
    c.z.push_back((d.value - c.emulator.back().mean) / std::sqrt(var));
    c.chi2 += c.z.back() * c.z.back();
    ++dof;
  }
  c.p_value = dof > 0 ? chi2_sf(c.chi2, dof) : 0.0;
  c.agrees = dof == static_cast<int>(n) && c.p_value >= kConfirmAlpha;
  return c;
}

}  // namespace

std::size_t emulator_design_points(const OptimiserOptions& o, std::size_t p) {
  if (o.design_points > 0) return static_cast<std::size_t>(o.design_points);
  if (o.design_points_per_parameter > 0) return std::max<std::size_t>(static_cast<std::size_t>(o.design_points_per_parameter) * p, p + 3);
  return std::max<std::size_t>(10 * p, 12);
}
std::size_t emulator_wave_points(const OptimiserOptions& o, std::size_t p) {
  if (o.wave_points > 0) return static_cast<std::size_t>(o.wave_points);
  if (o.wave_points_per_parameter > 0) return std::max<std::size_t>(static_cast<std::size_t>(o.wave_points_per_parameter) * p, 3);
  return std::max<std::size_t>(4 * p, 6);
}
std::size_t emulator_max_sets(const OptimiserOptions& o, std::size_t p) {
  return o.max_evaluations > 0 ? static_cast<std::size_t>(o.max_evaluations)
                               : emulator_design_points(o, p) + 4 * emulator_wave_points(o, p);
}

EmulatorLikelihood stage_likelihood(const EmulatorStage& stage) {
  return EmulatorLikelihood(stage.emulators, stage.y, stage.sigma, stage.priors);
}

EmulatorBudget emulator_budget(const OptimiserOptions& o, std::size_t p, std::size_t per_set, const std::string& where) {
  if (p == 0) throw std::invalid_argument(where + ": the emulator needs at least one free parameter");
  EmulatorBudget b;
  const std::size_t min_sets = p + 3;
  b.design = emulator_design_points(o, p);
  b.wave = emulator_wave_points(o, p);
  if (b.design < min_sets)
    throw std::invalid_argument(where + ".design_points: " + std::to_string(b.design) + " runs cannot emulate " +
                                std::to_string(p) + " free parameters; expected at least " + std::to_string(min_sets));
  b.confirm_sets = o.specimens == "common" ? 1 : static_cast<std::size_t>(o.confirm_sets);
  b.max_sets = emulator_max_sets(o, p);
  per_set = std::max<std::size_t>(1, per_set);
  if (o.budget_runs > 0) {
    const std::size_t affordable = static_cast<std::size_t>(o.budget_runs) / per_set;
    if (affordable < b.design + b.confirm_sets)
      throw std::invalid_argument(where + ".budget_runs: " + std::to_string(o.budget_runs) + " DEM runs buy " +
                                  std::to_string(affordable) + " parameter sets of " + std::to_string(per_set) +
                                  " runs; the design and its confirmation need " + std::to_string(b.design + b.confirm_sets) +
                                  " (lower design_points or raise the budget)");
    b.max_sets = std::min(b.max_sets, affordable - b.confirm_sets);
  }
  if (b.max_sets < b.design)
    throw std::invalid_argument(where + ".max_evaluations: " + std::to_string(b.max_sets) +
                                " parameter sets are fewer than the design's " + std::to_string(b.design));
  return b;
}

EmulatorStage run_emulator_stage(StageObjective& obj, const Job& job, const std::string& field, const OptimiserOptions& o) {
  const std::size_t p = obj.n_free();
  const std::string where = "job '" + job.path + "': " + field;
  // DEM runs one parameter set costs: its requests (replicates x distinct covariates).
  const std::size_t per_set =
      p == 0 ? 1 : plan_requests(job, obj.physical(std::vector<double>(p, 0.5)), obj.selection()).requests.size();
  const EmulatorBudget budget = emulator_budget(o, p, per_set, where);
  const std::size_t n0 = budget.design, wave = budget.wave, confirm_sets = budget.confirm_sets;
  const std::size_t max_sets = budget.max_sets;

  std::uint64_t block = 1;
  for (const auto& jd : job.datasets) block = std::max<std::uint64_t>(block, static_cast<std::uint64_t>(jd.replicates));
  const bool fresh = o.specimens == "fresh";
  auto seed_of = [&](std::size_t k) { return job.seed + (kDesignSeedBlock + k) * block; };

  EmulatorStage st;
  for (const auto* pt : obj.points()) {
    st.y.push_back(pt->value);
    st.sigma.push_back(pt->sigma);
  }
  st.priors = prior_terms(obj);
  auto run = [&](const std::vector<std::vector<double>>& us) {
    std::vector<StageObjective::Evaluation> ev;
    if (fresh) {
      std::vector<std::uint64_t> seeds;
      for (std::size_t k = 0; k < us.size(); ++k) seeds.push_back(seed_of(st.runs.size() + k));
      ev = obj.evaluate_on(us, seeds);
    } else {
      ev = obj.evaluate(us);
    }
    for (std::size_t k = 0; k < us.size(); ++k) {
      st.runs_u.push_back(us[k]);
      st.runs.push_back(ev[k].predictions);
    }
  };

  run(initial_design(n0, p, o, job.seed));
  nlohmann::json waves = nlohmann::json::array();
  std::vector<double> prev_mode, prev_hw;
  std::string stopped = "budget spent";
  bool settled = false;
  for (int w = 0;; ++w) {
    try {
      // Each wave's emulators start from the last wave's; the leave-one-out check is made on the
      // final ones (below), the ones the fit stands on.
      const PointEmulators* warm = w > 0 ? &st.emulators : nullptr;
      st.emulators = PointEmulators::fit(st.runs_u, st.runs, obj.point_names(), warm, false);
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(where + ": " + e.what());
    }
    const auto like = stage_likelihood(st);
    // Starts: the five design runs the emulator likes best, and the previous mode.
    std::vector<std::pair<double, std::size_t>> ranked;
    for (std::size_t k = 0; k < st.runs_u.size(); ++k) ranked.push_back({like.negative_log_posterior(st.runs_u[k]), k});
    std::sort(ranked.begin(), ranked.end());
    std::vector<std::vector<double>> starts;
    for (std::size_t k = 0; k < std::min<std::size_t>(5, ranked.size()); ++k) starts.push_back(st.runs_u[ranked[k].second]);
    if (!prev_mode.empty()) starts.push_back(prev_mode);
    const auto mode = like.mode(starts);
    const Eigen::MatrixXd cov = unit_covariance(like.whitened_jacobian(mode), p);
    const auto hw = half_widths(cov);
    waves.push_back({{"wave", w},
                     {"parameter_sets", st.runs_u.size()},
                     {"mode", physical_point(obj, mode)},
                     {"half_width_95", physical_half_widths(obj, mode, hw)},
                     {"chi2_on_emulator", like.chi2(mode)}});
    st.outcome.u = mode;
    st.outcome.objective = 0.5 * like.chi2(mode);
    if (!prev_mode.empty()) {
      bool still = true;
      for (std::size_t j = 0; j < p; ++j)
        still = still && std::fabs(mode[j] - prev_mode[j]) <= o.interval_tolerance * hw[j] &&
                std::fabs(hw[j] - prev_hw[j]) <= o.interval_tolerance * hw[j];
      if (still) {
        settled = true;
        stopped = "intervals settled";
        break;
      }
    }
    if (st.runs_u.size() + wave > max_sets) break;
    prev_mode = mode;
    prev_hw = hw;
    run(wave_points(like, mode, cov, st.runs_u, wave, job.seed + 7919 * static_cast<std::uint64_t>(w + 1)));
  }

  st.emulators = PointEmulators::fit(st.runs_u, st.runs, obj.point_names(), &st.emulators, true);
  std::vector<std::uint64_t> confirm_seeds;
  if (fresh)
    for (std::size_t c = 0; c < confirm_sets; ++c) confirm_seeds.push_back(seed_of(st.runs_u.size() + c));
  st.confirmation = confirm(obj, st, confirm_seeds);

  const auto failed = st.emulators.failed_checks();
  if (!failed.empty()) {
    std::string names;
    for (const auto& n : failed) names += (names.empty() ? "" : ", ") + n;
    st.findings.push_back("the emulator's leave-one-out check failed for " + names +
                          ": its errors there are larger than it states (rms standardised error above " +
                          nlohmann::json(kLooMaxRms).dump() + " or over 10% beyond 3); widen design_points or check those runs");
  }
  // A confirmation point whose every set failed cannot agree; it is named apart from a χ² miss.
  std::string lost;
  for (std::size_t i = 0; i < st.confirmation.dem.size(); ++i)
    if (!st.confirmation.dem[i].ok) lost += (lost.empty() ? "" : ", ") + obj.point_names().at(i) + " (" + st.confirmation.dem[i].error + ")";
  if (!lost.empty())
    st.findings.push_back("the confirmation at the fitted point has no DEM value at " + lost +
                          "; the fit has no prediction there, and the other points' confirmation gives chi2 " +
                          nlohmann::json(st.confirmation.chi2).dump() + ", p " + nlohmann::json(st.confirmation.p_value).dump());
  else if (!st.confirmation.agrees)
    st.findings.push_back("the DEM at the fitted point disagrees with the emulator (chi2 " +
                          nlohmann::json(st.confirmation.chi2).dump() + ", p " + nlohmann::json(st.confirmation.p_value).dump() +
                          "): the emulator is off there; add runs (wave_points, max_evaluations) or treat the fit with care");
  st.outcome.converged = settled && failed.empty() && st.confirmation.agrees;
  st.dem_runs = obj.requests();
  st.outcome.message = "emulator: " + std::to_string(st.runs_u.size()) + " parameter sets in " + std::to_string(waves.size()) +
                       " waves, " + stopped + "; confirmation " + (st.confirmation.agrees ? "agrees" : "DISAGREES");

  nlohmann::json conf_points = nlohmann::json::array();
  for (std::size_t i = 0; i < st.y.size(); ++i) {
    const auto& d = st.confirmation.dem[i];
    conf_points.push_back({{"point", obj.point_names()[i]},
                           {"dem", d.ok ? nlohmann::json(d.value) : nlohmann::json()},
                           {"dem_se", d.ok ? nlohmann::json(d.std_error) : nlohmann::json()},
                           {"emulator", st.confirmation.emulator[i].mean},
                           {"emulator_sd", std::sqrt(st.confirmation.emulator[i].variance)},
                           {"z", std::isfinite(st.confirmation.z[i]) ? nlohmann::json(st.confirmation.z[i]) : nlohmann::json()}});
  }
  st.report = {{"method", "emulator"},
               {"model", "Gaussian process per data point: Matern 5/2 ARD kernel, linear trend, replicate noise plus a learned nugget, REML"},
               {"specimens", o.specimens},
               {"design", o.design},
               {"parameter_sets", st.runs_u.size()},
               {"runs_per_set", per_set},
               {"stopped", stopped},
               {"waves", waves},
               {"emulators", st.emulators.summary()},
               {"confirmation",
                {{"sets", confirm_sets}, {"chi2", st.confirmation.chi2}, {"p_value", st.confirmation.p_value},
                 {"agrees", st.confirmation.agrees}, {"points", conf_points}}},
               {"findings", st.findings}};
  return st;
}

}  // namespace tilth::calibration
