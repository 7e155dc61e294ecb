#pragma once
// The simulator learned from a design of runs, one Gaussian process per data point, and the
// likelihood of the parameters on it (Kennedy & O'Hagan 2001, CALIBRATION.md §6):
//   y_i = m_i(u) + e_i,   e_i ~ N(0, σ_i² + v_i(u))
// m_i, v_i the emulator's mean and variance at the unit-box point u (the simulator's mean over
// its scatter, and how well the runs pin that mean down), σ_i the data's stated error. The
// simulator's scatter between runs is the emulators' noise (their nuggets), not a term of the
// data's likelihood: it is what the design averages out.
#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tilth/calibration/emulator/gaussian_process.hpp"
#include "tilth/calibration/models/evaluate.hpp"
#include "tilth/calibration/params/parameters.hpp"

namespace tilth::calibration {

class PointEmulators {
 public:
  // One emulator per data point over the runs whose prediction of it succeeded. Throws
  // std::runtime_error naming the point (its `names` entry) when fewer than inputs + 3 did.
  // warm (optional): the same points' emulators on fewer runs, to start each likelihood search.
  // check: run each emulator's leave-one-out check (else loo() holds a check that passed vacuously).
  static PointEmulators fit(const std::vector<std::vector<double>>& u, const std::vector<Predictions>& runs,
                            const std::vector<std::string>& names, const PointEmulators* warm = nullptr,
                            bool check = true);
  std::size_t size() const { return gps_.size(); }
  GpPrediction predict(std::size_t point, const std::vector<double>& u) const { return gps_.at(point).predict(u); }
  std::vector<double> gradient(std::size_t point, const std::vector<double>& u) const {
    return gps_.at(point).mean_gradient(u);
  }
  const GaussianProcess& gp(std::size_t point) const { return gps_.at(point); }
  const LooCheck& loo(std::size_t point) const { return loo_.at(point); }
  // The points whose leave-one-out check failed (their names).
  std::vector<std::string> failed_checks() const;
  // Per point: the emulator's hyperparameters and its leave-one-out check.
  nlohmann::json summary() const;

 private:
  std::vector<GaussianProcess> gps_;
  std::vector<LooCheck> loo_;
  std::vector<std::string> names_;
};

// A prior residual (θ_k − mean)/sd on a free parameter, k its position in the unit vector.
struct PriorTerm {
  std::size_t index = 0;
  const ParameterSpec* spec = nullptr;
};

class EmulatorLikelihood {
 public:
  EmulatorLikelihood(const PointEmulators& emulators, std::vector<double> y, std::vector<double> sigma,
                     std::vector<PriorTerm> priors);
  // −ln posterior up to a constant: ½ Σ (y−m)²/(σ²+v) + ½ Σ ln(σ²+v) + ½ Σ prior².
  double negative_log_posterior(const std::vector<double>& u) const;
  // Σ (y−m)²/(σ²+v): the misfit on the emulator.
  double chi2(const std::vector<double>& u) const;
  // Σ of the priors' squared residuals at u.
  double prior_chi2(const std::vector<double>& u) const;
  // Rows ∂r_i/∂u_j of the whitened residuals r_i = (y_i − m_i)/√(σ_i² + v_i), then the priors':
  // the Gauss–Newton information JᵀJ is the Laplace approximation's (covariance.hpp takes it).
  std::vector<std::vector<double>> whitened_jacobian(const std::vector<double>& u) const;
  // Rows ∂m_i/∂u_j / σ_i, then the priors': the information the data (and the priors, earlier
  // data) would give with the simulator known exactly (the Cramér–Rao bound of the parameters).
  std::vector<std::vector<double>> data_only_jacobian(const std::vector<double>& u) const;
  // The posterior mode: BOBYQA on the emulator from each start, the best kept.
  std::vector<double> mode(const std::vector<std::vector<double>>& starts) const;
  // The mode with some coordinates held: fixed[j] finite holds u_j there (the other coordinates
  // are searched as mode() does). A nested model on the same emulator: the likelihood-ratio test of
  // the diagnosis through designs compares the two modes (design_test.hpp).
  std::vector<double> mode_with_fixed(const std::vector<std::vector<double>>& starts, const std::vector<double>& fixed) const;
  std::size_t n_points() const { return y_.size(); }

 private:
  void append_prior_rows(std::vector<std::vector<double>>& J, const std::vector<double>& u) const;

  const PointEmulators& em_;
  std::vector<double> y_, sigma_;
  std::vector<PriorTerm> priors_;
};

}  // namespace tilth::calibration
