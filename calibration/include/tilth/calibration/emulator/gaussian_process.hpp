#pragma once
// A Gaussian-process emulator of one simulator output over the unit box of the free parameters
// (CALIBRATION.md §6), built to carry a chaotic simulator's scatter as noise instead of
// differencing it:
//   y_j = h(x_j)ᵀβ + g(x_j) + ε_j,   g ~ GP(0, s² k(x, x')),   ε_j ~ N(0, n_j + τ²)
// - h(x) = (1, x): a mean linear in the parameters; β integrated out (universal kriging), so the
//   prediction's variance carries the uncertainty of the trend too.
// - k: Matérn 5/2 with one length per input (ARD): smooth enough for a gradient, rough enough not
//   to over-smooth a response that bends.
// - n_j: the known noise of run j (its replicates' squared standard error; 0 if none stated).
// - τ²: the nugget, the scatter no run reports (a chaotic DEM run's jump between neighbouring
//   parameter sets and packings), learned with the other hyperparameters.
// Hyperparameters (lengths, s², τ²) by maximum restricted likelihood (REML), NLopt BOBYQA from
// several starts, on outputs standardised to mean 0 and sd 1.
// Written here because no Debian package offers a GP with known heteroscedastic noise plus a
// learned nugget and a universal-kriging trend; the linear algebra is Eigen's.
#include <cstddef>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

namespace tilth::calibration {

struct GpPrediction {
  double mean = 0.0;
  double variance = 0.0;  // of the latent mean at x (the emulator's own uncertainty; no nugget)
};

// Leave-one-out check (hyperparameters held): each run predicted from the others,
// e_j = (y_j − m_₋j(x_j)) / √(v_₋j(x_j) + n_j + τ²). A sound emulator gives e ~ N(0, 1).
struct LooCheck {
  std::vector<double> standardised;  // per run
  double rms = 0.0;                  // √(mean e²): about 1 when sound
  double fraction_beyond_3 = 0.0;    // share of |e| > 3
  bool passed = true;                // rms ≤ kLooMaxRms and fraction_beyond_3 ≤ kLooMaxBeyond3
};
inline constexpr double kLooMaxRms = 2.0;
inline constexpr double kLooMaxBeyond3 = 0.1;

class GaussianProcess {
 public:
  // x: runs × inputs (unit box), y and noise_var: per run. Needs at least inputs + 3 runs and
  // finite values; throws std::invalid_argument otherwise.
  // warm (optional): an emulator of the same output on fewer runs, whose hyperparameters start
  // the likelihood search beside one default start (a refinement wave's refit), instead of the
  // six default starts.
  static GaussianProcess fit(const std::vector<std::vector<double>>& x, const std::vector<double>& y,
                             const std::vector<double>& noise_var, const GaussianProcess* warm = nullptr);

  GpPrediction predict(const std::vector<double>& x) const;
  // ∂mean/∂x by central differences of the emulator (cheap and smooth, unlike the simulator's).
  std::vector<double> mean_gradient(const std::vector<double>& x, double h = 1e-4) const;
  LooCheck leave_one_out() const;

  double nugget_variance() const;              // τ², in the output's units squared
  std::vector<double> length_scales() const;   // per input, in unit-box widths
  double signal_variance() const;              // s², in the output's units squared
  std::size_t runs() const { return static_cast<std::size_t>(x_.rows()); }
  nlohmann::json summary() const;              // lengths, s, τ, runs (for fit.json)

 private:
  struct Hyper {
    Eigen::VectorXd log_length;
    double log_signal = 0.0, log_nugget = 0.0;
  };
  // Everything a prediction needs, for the standardised output z = (y − centre)/scale.
  struct Factor {
    Eigen::LLT<Eigen::MatrixXd> K;     // of s²R + diag(n + τ²)
    Eigen::LLT<Eigen::MatrixXd> A;     // of Hᵀ K⁻¹ H
    Eigen::VectorXd beta, alpha;       // trend; K⁻¹ (z − Hβ)
    double reml = 0.0;                 // negative restricted log-likelihood
    bool ok = false;
  };
  static Factor factor(const Hyper& h, const Eigen::MatrixXd& X, const Eigen::VectorXd& z, const Eigen::VectorXd& noise);
  GpPrediction predict_with(const Factor& f, const Eigen::MatrixXd& X, const Eigen::VectorXd& xs) const;
  static double kernel(const Hyper& h, const Eigen::VectorXd& a, const Eigen::VectorXd& b);
  static Eigen::MatrixXd trend(const Eigen::MatrixXd& X);

  Eigen::MatrixXd x_;
  Eigen::VectorXd z_, noise_;  // standardised
  double centre_ = 0.0, scale_ = 1.0;
  Hyper hyper_;
  Factor factor_;
};

}  // namespace tilth::calibration
