// Gaussian-process emulator: Matérn 5/2 ARD kernel, linear trend (universal kriging), known
// per-run noise plus a learned nugget, hyperparameters by REML with NLopt.
#include "tilth/calibration/emulator/gaussian_process.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <nlopt.hpp>

namespace tilth::calibration {

namespace {

// Bounds of the hyperparameters on the standardised output (sd 1) and the unit box: lengths from
// a twentieth of the box (a response rougher than that a design cannot resolve anyway) to far
// beyond it (a direction the output ignores); the signal from nearly none to ten times the
// output's spread; the nugget from none to all of it.
constexpr double kMinLength = 0.05, kMaxLength = 50.0;
constexpr double kMinSignal = 1e-6, kMaxSignal = 10.0;
constexpr double kMinNugget = 1e-8, kMaxNugget = 2.0;
// A diagonal jitter that keeps the factorisation of nearly duplicate runs positive definite.
constexpr double kJitter = 1e-10;

double matern52(double r) {
  const double s = std::sqrt(5.0) * r;
  return (1.0 + s + s * s / 3.0) * std::exp(-s);
}

}  // namespace

double GaussianProcess::kernel(const Hyper& h, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  double r2 = 0.0;
  for (Eigen::Index d = 0; d < a.size(); ++d) {
    const double t = (a[d] - b[d]) / std::exp(h.log_length[d]);
    r2 += t * t;
  }
  return std::exp(h.log_signal) * matern52(std::sqrt(r2));
}

Eigen::MatrixXd GaussianProcess::trend(const Eigen::MatrixXd& X) {
  Eigen::MatrixXd H(X.rows(), X.cols() + 1);
  H.col(0).setOnes();
  H.rightCols(X.cols()) = X;
  return H;
}

GaussianProcess::Factor GaussianProcess::factor(const Hyper& h, const Eigen::MatrixXd& X, const Eigen::VectorXd& z,
                                                const Eigen::VectorXd& noise) {
  const Eigen::Index n = X.rows();
  Eigen::MatrixXd K(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j <= i; ++j) K(i, j) = K(j, i) = kernel(h, X.row(i).transpose(), X.row(j).transpose());
  const double tau2 = std::exp(h.log_nugget);
  for (Eigen::Index i = 0; i < n; ++i) K(i, i) += noise[i] + tau2 + kJitter;

  Factor f;
  f.K.compute(K);
  if (f.K.info() != Eigen::Success) return f;
  const Eigen::MatrixXd H = trend(X);
  const Eigen::MatrixXd KiH = f.K.solve(H);
  f.A.compute(H.transpose() * KiH);
  if (f.A.info() != Eigen::Success) return f;
  f.beta = f.A.solve(KiH.transpose() * z);
  const Eigen::VectorXd resid = z - H * f.beta;
  f.alpha = f.K.solve(resid);
  const auto logdet = [](const Eigen::LLT<Eigen::MatrixXd>& llt) {
    return 2.0 * llt.matrixLLT().diagonal().array().log().sum();
  };
  f.reml = 0.5 * resid.dot(f.alpha) + 0.5 * logdet(f.K) + 0.5 * logdet(f.A);
  f.ok = std::isfinite(f.reml);
  return f;
}

GaussianProcess GaussianProcess::fit(const std::vector<std::vector<double>>& x, const std::vector<double>& y,
                                     const std::vector<double>& noise_var, const GaussianProcess* warm) {
  const std::size_t n = x.size();
  if (n == 0 || y.size() != n || noise_var.size() != n)
    throw std::invalid_argument("GaussianProcess::fit: runs, outputs and noise differ in number");
  const std::size_t p = x.front().size();
  if (n < p + 3)
    throw std::invalid_argument("GaussianProcess::fit: " + std::to_string(n) + " runs for " + std::to_string(p) +
                                " inputs; an emulator needs at least inputs + 3");
  GaussianProcess gp;
  gp.x_.resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(p));
  double mean = 0.0;
  for (std::size_t j = 0; j < n; ++j) {
    if (x[j].size() != p || !std::isfinite(y[j]) || !std::isfinite(noise_var[j]) || noise_var[j] < 0)
      throw std::invalid_argument("GaussianProcess::fit: run " + std::to_string(j) + " has a non-finite value or input");
    for (std::size_t d = 0; d < p; ++d) gp.x_(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(d)) = x[j][d];
    mean += y[j] / static_cast<double>(n);
  }
  double ss = 0.0;
  for (double v : y) ss += (v - mean) * (v - mean);
  const double sd = std::sqrt(ss / static_cast<double>(n - 1));
  gp.centre_ = mean;
  gp.scale_ = sd > 0.0 ? sd : std::max(1.0, std::fabs(mean));
  gp.z_.resize(static_cast<Eigen::Index>(n));
  gp.noise_.resize(static_cast<Eigen::Index>(n));
  for (std::size_t j = 0; j < n; ++j) {
    gp.z_[static_cast<Eigen::Index>(j)] = (y[j] - gp.centre_) / gp.scale_;
    gp.noise_[static_cast<Eigen::Index>(j)] = noise_var[j] / (gp.scale_ * gp.scale_);
  }

  // Parameters of the likelihood search: (ln lengths, ln s², ln τ²).
  const std::size_t q = p + 2;
  auto unpack = [p](const std::vector<double>& v) {
    Hyper h;
    h.log_length.resize(static_cast<Eigen::Index>(p));
    for (std::size_t d = 0; d < p; ++d) h.log_length[static_cast<Eigen::Index>(d)] = v[d];
    h.log_signal = v[p];
    h.log_nugget = v[p + 1];
    return h;
  };
  struct Ctx {
    const GaussianProcess* gp;
    decltype(unpack)* to_hyper;
  } ctx{&gp, &unpack};
  auto objective = [](const std::vector<double>& v, std::vector<double>&, void* data) {
    const auto* c = static_cast<Ctx*>(data);
    const Factor f = factor((*c->to_hyper)(v), c->gp->x_, c->gp->z_, c->gp->noise_);
    return f.ok ? f.reml : 1e30;
  };
  std::vector<double> lo(q), hi(q);
  for (std::size_t d = 0; d < p; ++d) {
    lo[d] = std::log(kMinLength);
    hi[d] = std::log(kMaxLength);
  }
  lo[p] = std::log(kMinSignal);
  hi[p] = std::log(kMaxSignal);
  lo[p + 1] = std::log(kMinNugget);
  hi[p + 1] = std::log(kMaxNugget);
  // Starts: short, middling and long lengths, each with a small and a large nugget; the best
  // optimum is kept (the likelihood of a few dozen runs has more than one).
  std::vector<std::vector<double>> starts;
  auto start = [&](double length, double nugget) {
    std::vector<double> v(q);
    for (std::size_t d = 0; d < p; ++d) v[d] = std::log(length);
    v[p] = std::log(1.0);
    v[p + 1] = std::log(nugget);
    starts.push_back(v);
  };
  if (warm && warm->hyper_.log_length.size() == static_cast<Eigen::Index>(p)) {
    // The warm emulator's hyperparameters, re-expressed for this output scale.
    std::vector<double> v(q);
    for (std::size_t d = 0; d < p; ++d) v[d] = warm->hyper_.log_length[static_cast<Eigen::Index>(d)];
    const double rescale = 2.0 * std::log(warm->scale_ / gp.scale_);
    v[p] = std::clamp(warm->hyper_.log_signal + rescale, lo[p], hi[p]);
    v[p + 1] = std::clamp(warm->hyper_.log_nugget + rescale, lo[p + 1], hi[p + 1]);
    starts.push_back(v);
    start(0.6, 1e-2);
  } else {
    for (double length : {0.2, 0.6, 2.0})
      for (double nugget : {1e-3, 0.1}) start(length, nugget);
  }
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> best_v;
  for (auto v : starts) {
    nlopt::opt opt(nlopt::LN_BOBYQA, static_cast<unsigned>(q));
    opt.set_lower_bounds(lo);
    opt.set_upper_bounds(hi);
    opt.set_min_objective(objective, &ctx);
    opt.set_xtol_abs(1e-4);
    opt.set_ftol_abs(1e-7);
    opt.set_maxeval(static_cast<int>(300 * q));
    opt.set_initial_step(0.5);
    double f = 0.0;
    try {
      opt.optimize(v, f);
    } catch (const std::exception&) {
      f = objective(v, v, &ctx);  // NLopt's roundoff stop keeps the best point it found
    }
    if (f < best) {
      best = f;
      best_v = v;
    }
  }
  gp.hyper_ = unpack(best_v);
  gp.factor_ = gp.factor(gp.hyper_, gp.x_, gp.z_, gp.noise_);
  if (!gp.factor_.ok) throw std::runtime_error("GaussianProcess::fit: the covariance of the runs is not positive definite");
  return gp;
}

GpPrediction GaussianProcess::predict_with(const Factor& f, const Eigen::MatrixXd& X, const Eigen::VectorXd& xs) const {
  const Eigen::Index n = X.rows();
  Eigen::VectorXd k(n);
  for (Eigen::Index j = 0; j < n; ++j) k[j] = kernel(hyper_, xs, X.row(j).transpose());
  Eigen::VectorXd h(xs.size() + 1);
  h[0] = 1.0;
  h.tail(xs.size()) = xs;
  const double mean = h.dot(f.beta) + k.dot(f.alpha);
  const Eigen::VectorXd Kik = f.K.solve(k);
  const Eigen::VectorXd r = h - trend(X).transpose() * Kik;
  const double var = std::exp(hyper_.log_signal) - k.dot(Kik) + r.dot(f.A.solve(r));
  return {mean, std::max(0.0, var)};
}

GpPrediction GaussianProcess::predict(const std::vector<double>& x) const {
  Eigen::VectorXd xs(static_cast<Eigen::Index>(x.size()));
  for (std::size_t d = 0; d < x.size(); ++d) xs[static_cast<Eigen::Index>(d)] = x[d];
  const GpPrediction z = predict_with(factor_, x_, xs);
  return {centre_ + scale_ * z.mean, scale_ * scale_ * z.variance};
}

std::vector<double> GaussianProcess::mean_gradient(const std::vector<double>& x, double h) const {
  std::vector<double> g(x.size());
  for (std::size_t d = 0; d < x.size(); ++d) {
    auto up = x, down = x;
    up[d] += h;
    down[d] -= h;
    g[d] = (predict(up).mean - predict(down).mean) / (2.0 * h);
  }
  return g;
}

LooCheck GaussianProcess::leave_one_out() const {
  LooCheck c;
  const Eigen::Index n = x_.rows();
  const double tau2 = std::exp(hyper_.log_nugget);
  int beyond = 0;
  double ss = 0.0;
  for (Eigen::Index j = 0; j < n; ++j) {
    Eigen::MatrixXd X(n - 1, x_.cols());
    Eigen::VectorXd z(n - 1), noise(n - 1);
    for (Eigen::Index i = 0, k = 0; i < n; ++i) {
      if (i == j) continue;
      X.row(k) = x_.row(i);
      z[k] = z_[i];
      noise[k] = noise_[i];
      ++k;
    }
    const Factor f = factor(hyper_, X, z, noise);
    if (!f.ok) continue;
    const GpPrediction p = predict_with(f, X, x_.row(j).transpose());
    const double e = (z_[j] - p.mean) / std::sqrt(p.variance + noise_[j] + tau2);
    c.standardised.push_back(e);
    ss += e * e;
    if (std::fabs(e) > 3.0) ++beyond;
  }
  if (!c.standardised.empty()) {
    c.rms = std::sqrt(ss / static_cast<double>(c.standardised.size()));
    c.fraction_beyond_3 = static_cast<double>(beyond) / static_cast<double>(c.standardised.size());
  }
  c.passed = c.rms <= kLooMaxRms && c.fraction_beyond_3 <= kLooMaxBeyond3;
  return c;
}

double GaussianProcess::nugget_variance() const { return std::exp(hyper_.log_nugget) * scale_ * scale_; }
double GaussianProcess::signal_variance() const { return std::exp(hyper_.log_signal) * scale_ * scale_; }

std::vector<double> GaussianProcess::length_scales() const {
  std::vector<double> out;
  for (Eigen::Index d = 0; d < hyper_.log_length.size(); ++d) out.push_back(std::exp(hyper_.log_length[d]));
  return out;
}

nlohmann::json GaussianProcess::summary() const {
  return {{"kernel", "matern52_ard"},
          {"trend", "linear"},
          {"runs", runs()},
          {"length_scales", length_scales()},
          {"signal_sd", std::sqrt(signal_variance())},
          {"nugget_sd", std::sqrt(nugget_variance())}};
}

}  // namespace tilth::calibration
