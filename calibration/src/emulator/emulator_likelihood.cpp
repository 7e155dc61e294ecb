// Per-point emulators and the parameters' likelihood on them.
#include "tilth/calibration/emulator/emulator_likelihood.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <nlopt.hpp>

namespace tilth::calibration {

PointEmulators PointEmulators::fit(const std::vector<std::vector<double>>& u, const std::vector<Predictions>& runs,
                                   const std::vector<std::string>& names, const PointEmulators* warm, bool check) {
  PointEmulators e;
  e.names_ = names;
  const std::size_t p = u.empty() ? 0 : u.front().size();
  for (std::size_t i = 0; i < names.size(); ++i) {
    std::vector<std::vector<double>> x;
    std::vector<double> y, noise;
    std::string why;
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const auto& pred = runs[k].points.at(i);
      if (!pred.ok) {
        if (why.empty()) why = pred.error;
        continue;
      }
      x.push_back(u[k]);
      y.push_back(pred.value);
      noise.push_back(pred.std_error * pred.std_error);
    }
    if (x.size() < p + 3)
      throw std::runtime_error(names[i] + ": " + std::to_string(x.size()) + " of " + std::to_string(runs.size()) +
                               " design runs predicted it (an emulator over " + std::to_string(p) +
                               " parameters needs at least " + std::to_string(p + 3) + ")" +
                               (why.empty() ? "" : "; the DEM said: " + why));
    const GaussianProcess* start = warm && i < warm->gps_.size() ? &warm->gps_[i] : nullptr;
    e.gps_.push_back(GaussianProcess::fit(x, y, noise, start));
    e.loo_.push_back(check ? e.gps_.back().leave_one_out() : LooCheck{});
  }
  return e;
}

std::vector<std::string> PointEmulators::failed_checks() const {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < loo_.size(); ++i)
    if (!loo_[i].passed) out.push_back(names_[i]);
  return out;
}

nlohmann::json PointEmulators::summary() const {
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t i = 0; i < gps_.size(); ++i) {
    auto s = gps_[i].summary();
    s["point"] = names_[i];
    s["loo"] = {{"rms", loo_[i].rms}, {"fraction_beyond_3", loo_[i].fraction_beyond_3}, {"passed", loo_[i].passed},
                {"standardised", loo_[i].standardised}};
    out.push_back(s);
  }
  return out;
}

EmulatorLikelihood::EmulatorLikelihood(const PointEmulators& emulators, std::vector<double> y, std::vector<double> sigma,
                                       std::vector<PriorTerm> priors)
    : em_(emulators), y_(std::move(y)), sigma_(std::move(sigma)), priors_(std::move(priors)) {}

namespace {
double prior_residual(const PriorTerm& t, const std::vector<double>& u) {
  return (t.spec->from_unit(u[t.index]) - t.spec->prior->mean) / t.spec->prior->sd;
}
}  // namespace

double EmulatorLikelihood::negative_log_posterior(const std::vector<double>& u) const {
  double f = 0.0;
  for (std::size_t i = 0; i < y_.size(); ++i) {
    const auto g = em_.predict(i, u);
    const double var = sigma_[i] * sigma_[i] + g.variance;
    f += 0.5 * (y_[i] - g.mean) * (y_[i] - g.mean) / var + 0.5 * std::log(var);
  }
  for (const auto& t : priors_) f += 0.5 * prior_residual(t, u) * prior_residual(t, u);
  return f;
}

double EmulatorLikelihood::chi2(const std::vector<double>& u) const {
  double c = 0.0;
  for (std::size_t i = 0; i < y_.size(); ++i) {
    const auto g = em_.predict(i, u);
    c += (y_[i] - g.mean) * (y_[i] - g.mean) / (sigma_[i] * sigma_[i] + g.variance);
  }
  return c;
}

double EmulatorLikelihood::prior_chi2(const std::vector<double>& u) const {
  double c = 0.0;
  for (const auto& t : priors_) c += prior_residual(t, u) * prior_residual(t, u);
  return c;
}

// Rows ∂(prior residual)/∂u_j of the normal priors, after the data's.
void EmulatorLikelihood::append_prior_rows(std::vector<std::vector<double>>& J, const std::vector<double>& u) const {
  for (const auto& t : priors_) {
    std::vector<double> row(u.size(), 0.0);
    row[t.index] = t.spec->dtheta_du(t.spec->from_unit(u[t.index])) / t.spec->prior->sd;
    J.push_back(std::move(row));
  }
}

std::vector<std::vector<double>> EmulatorLikelihood::whitened_jacobian(const std::vector<double>& u) const {
  std::vector<std::vector<double>> J;
  for (std::size_t i = 0; i < y_.size(); ++i) {
    const double scale = std::sqrt(sigma_[i] * sigma_[i] + em_.predict(i, u).variance);
    auto g = em_.gradient(i, u);
    for (double& x : g) x = -x / scale;
    J.push_back(std::move(g));
  }
  append_prior_rows(J, u);
  return J;
}

std::vector<std::vector<double>> EmulatorLikelihood::data_only_jacobian(const std::vector<double>& u) const {
  std::vector<std::vector<double>> J;
  for (std::size_t i = 0; i < y_.size(); ++i) {
    auto g = em_.gradient(i, u);
    for (double& x : g) x /= sigma_[i];
    J.push_back(std::move(g));
  }
  // A prior is earlier data (the static stage's E_c), not model scatter: it stays in the bound, so
  // a fit's half-width is never below what the data and its priors allow.
  append_prior_rows(J, u);
  return J;
}

std::vector<double> EmulatorLikelihood::mode(const std::vector<std::vector<double>>& starts) const {
  if (starts.empty()) throw std::invalid_argument("EmulatorLikelihood::mode: no start");
  return mode_with_fixed(starts, std::vector<double>(starts.front().size(), std::numeric_limits<double>::quiet_NaN()));
}

std::vector<double> EmulatorLikelihood::mode_with_fixed(const std::vector<std::vector<double>>& starts,
                                                        const std::vector<double>& fixed) const {
  if (starts.empty()) throw std::invalid_argument("EmulatorLikelihood::mode: no start");
  const std::size_t p = starts.front().size();
  if (fixed.size() != p) throw std::invalid_argument("EmulatorLikelihood::mode_with_fixed: fixed has the wrong size");
  std::vector<std::size_t> searched;
  for (std::size_t j = 0; j < p; ++j)
    if (!std::isfinite(fixed[j])) searched.push_back(j);
  // The full point of a searched sub-vector.
  struct Reduced {
    const EmulatorLikelihood* like;
    const std::vector<std::size_t>* searched;
    std::vector<double> full;
    double value(const std::vector<double>& v) {
      for (std::size_t k = 0; k < v.size(); ++k) full[(*searched)[k]] = v[k];
      return like->negative_log_posterior(full);
    }
  };
  auto objective = [](const std::vector<double>& v, std::vector<double>&, void* data) {
    return static_cast<Reduced*>(data)->value(v);
  };
  const std::size_t m = searched.size();
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> best_u;
  for (const auto& start : starts) {
    Reduced red{this, &searched, start};
    for (std::size_t j = 0; j < p; ++j) red.full[j] = std::isfinite(fixed[j]) ? fixed[j] : std::clamp(start[j], 0.0, 1.0);
    std::vector<double> v;
    for (std::size_t j : searched) v.push_back(red.full[j]);
    double f = red.value(v);
    if (m > 0) {
      nlopt::opt opt(m == 1 ? nlopt::LN_COBYLA : nlopt::LN_BOBYQA, static_cast<unsigned>(m));
      opt.set_lower_bounds(std::vector<double>(m, 0.0));
      opt.set_upper_bounds(std::vector<double>(m, 1.0));
      opt.set_min_objective(objective, &red);
      opt.set_xtol_abs(1e-7);
      opt.set_ftol_abs(1e-10);
      opt.set_maxeval(static_cast<int>(400 * (m + 1)));
      opt.set_initial_step(std::vector<double>(m, 0.05));
      try {
        opt.optimize(v, f);
      } catch (const std::exception&) {
        // a roundoff stop keeps the best point found
      }
      f = red.value(v);
    }
    if (f < best) {
      best = f;
      best_u = red.full;
    }
  }
  return best_u;
}

}  // namespace tilth::calibration
