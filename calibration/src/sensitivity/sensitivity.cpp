// Local elasticities and Morris screening. Both go through evaluate_batch, so each design is one
// parallel batch of simulations.
#include "tilth/calibration/sensitivity/sensitivity.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "tilth/calibration/models/evaluate.hpp"

namespace tilth::calibration {

Elasticities local_elasticities(const Job& job, const ParameterMap& at, Executor& executor, double step) {
  Elasticities e;
  e.at = at;
  const auto& space = job.parameters;
  e.parameters = space.free_names();
  const auto u0 = space.to_unit(at);
  std::vector<ParameterMap> maps = {at};
  std::vector<double> h;
  ParameterMap base = at;
  for (std::size_t j = 0; j < u0.size(); ++j) {
    auto up = u0, dn = u0;
    up[j] = std::min(1.0, u0[j] + step);
    dn[j] = std::max(0.0, u0[j] - step);
    maps.push_back(space.expand(up, base));
    maps.push_back(space.expand(dn, base));
    h.push_back(maps[maps.size() - 2].at(e.parameters[j]) - maps.back().at(e.parameters[j]));
  }
  const auto preds = evaluate_batch(job, maps, executor);
  const auto& f0 = preds[0].points;
  e.values.assign(f0.size(), std::vector<double>(u0.size(), std::nan("")));
  for (std::size_t i = 0; i < f0.size(); ++i)
    for (std::size_t j = 0; j < u0.size(); ++j) {
      const auto& a = preds[1 + 2 * j].points[i];
      const auto& b = preds[2 + 2 * j].points[i];
      if (!f0[i].ok || !a.ok || !b.ok || f0[i].value == 0 || h[j] == 0) continue;
      e.values[i][j] = at.at(e.parameters[j]) / f0[i].value * (a.value - b.value) / h[j];
    }
  return e;
}

MorrisResult morris_screening(const Job& job, Executor& executor, int trajectories, int levels, std::uint64_t seed) {
  if (trajectories < 2) throw std::invalid_argument("morris: need at least 2 trajectories");
  if (levels < 2 || levels % 2) throw std::invalid_argument("morris: levels must be even and >= 2");
  MorrisResult m;
  m.trajectories = trajectories;
  m.levels = levels;
  const auto& space = job.parameters;
  m.parameters = space.free_names();
  const std::size_t p = m.parameters.size();
  const ParameterMap base = space.start_values();
  // Morris (1991): Δ = levels / (2 (levels − 1)); start points on the grid {0, 1/(L−1), ...} with
  // room for +Δ; each trajectory moves one factor at a time in a random order.
  const double delta = levels / (2.0 * (levels - 1));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const int start_levels = levels / 2;
  std::vector<ParameterMap> maps;
  std::vector<std::vector<std::size_t>> orders;
  std::vector<std::vector<double>> signs;
  for (int t = 0; t < trajectories; ++t) {
    std::vector<double> u(p);
    std::vector<double> sign(p);
    for (std::size_t j = 0; j < p; ++j) {
      const int k = std::min(start_levels - 1, static_cast<int>(uni(rng) * start_levels));
      const bool down = uni(rng) < 0.5;  // start high and step down half the time
      u[j] = down ? k / (levels - 1.0) + delta : k / (levels - 1.0);
      sign[j] = down ? -1.0 : 1.0;
    }
    std::vector<std::size_t> order(p);
    for (std::size_t j = 0; j < p; ++j) order[j] = j;
    for (std::size_t j = p; j > 1; --j) std::swap(order[j - 1], order[static_cast<std::size_t>(uni(rng) * j) % j]);
    maps.push_back(space.expand(u, base));
    for (std::size_t j : order) {
      u[j] += sign[j] * delta;
      maps.push_back(space.expand(u, base));
    }
    orders.push_back(order);
    signs.push_back(sign);
  }
  const auto preds = evaluate_batch(job, maps, executor);
  for (const auto& pr : preds) m.simulations += pr.requests;
  const auto points = selected_points(job);
  const std::size_t n = points.size();
  // ee[j][t][i]: effect on point i, in units of its σ, per unit-box step.
  std::vector<std::vector<std::vector<double>>> ee(p, std::vector<std::vector<double>>(static_cast<std::size_t>(trajectories)));
  for (int t = 0; t < trajectories; ++t) {
    const std::size_t b = static_cast<std::size_t>(t) * (p + 1);
    for (std::size_t s = 0; s < p; ++s) {
      const std::size_t j = orders[t][s];
      const auto& before = preds[b + s].points;
      const auto& after = preds[b + s + 1].points;
      for (std::size_t i = 0; i < n; ++i) {
        const double d = (before[i].ok && after[i].ok) ? (after[i].value - before[i].value) / points[i]->sigma : std::nan("");
        ee[j][static_cast<std::size_t>(t)].push_back(d / (signs[t][j] * delta));
      }
    }
  }
  m.point_mu_star.resize(n);
  for (auto& row : m.point_mu_star) row.assign(p, 0.0);
  for (std::size_t j = 0; j < p; ++j) {
    double ms = 0, mu = 0, cnt = 0;
    std::vector<double> per_traj;
    for (int t = 0; t < trajectories; ++t) {
      double mean_abs = 0, mean = 0, k = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const double d = ee[j][static_cast<std::size_t>(t)][i];
        if (!std::isfinite(d)) continue;
        mean_abs += std::abs(d);
        mean += d;
        m.point_mu_star[i][j] += std::abs(d) / trajectories;
        ++k;
      }
      if (k == 0) continue;
      ms += mean_abs / k;
      mu += mean / k;
      per_traj.push_back(mean / k);
      ++cnt;
    }
    ms /= std::max(1.0, cnt);
    mu /= std::max(1.0, cnt);
    double var = 0;
    for (double x : per_traj) var += (x - mu) * (x - mu);
    m.mu_star.push_back(ms);
    m.mu.push_back(mu);
    m.sigma.push_back(per_traj.size() > 1 ? std::sqrt(var / (per_traj.size() - 1)) : 0.0);
  }
  return m;
}

nlohmann::json sensitivity_to_json(const Job& job, const Elasticities& e, const MorrisResult& m) {
  nlohmann::json j;
  j["format"] = "tilth.sensitivity/1";
  j["job_file"] = job.path;
  const auto points = selected_points(job);
  nlohmann::json pts = nlohmann::json::array();
  for (const auto* p : points) pts.push_back({{"observable", p->observable}, {"covariates", p->covariates}, {"label", p->label}});
  j["points"] = pts;
  nlohmann::json ev = nlohmann::json::array();
  for (const auto& row : e.values) {
    nlohmann::json r = nlohmann::json::array();
    for (double x : row) r.push_back(std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr));
    ev.push_back(r);
  }
  j["elasticities"] = {{"parameters", e.parameters}, {"at", e.at}, {"values", ev},
                       {"definition", "(theta_j / f_i) df_i/dtheta_j, central differences in the unit box"}};
  j["morris"] = {{"parameters", m.parameters}, {"mu_star", m.mu_star}, {"mu", m.mu}, {"sigma", m.sigma},
                 {"point_mu_star", m.point_mu_star}, {"trajectories", m.trajectories}, {"levels", m.levels},
                 {"simulations", m.simulations},
                 {"definition", "elementary effects on each prediction in units of its sigma per unit-box step, averaged over points"}};
  return j;
}

}  // namespace tilth::calibration
