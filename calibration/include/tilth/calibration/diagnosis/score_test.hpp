#pragma once
// The score (Lagrange-multiplier) test of CALIBRATION.md §4, as pure linear algebra.
//
// Given the whitened residual r and Jacobian J of a finished fit and the whitened sensitivities Z of
// a candidate extension at its neutral point, it says how much of r the extension could explain
// beyond what re-tuning the fitted parameters already can. Everything works through the projector
// M = I − J J⁺ built from an SVD, so a rank-deficient J (non-identifiable combination) is handled
// by its pseudo-inverse instead of failing.
#include <string>
#include <vector>

#include "tilth/calibration/diagnosis/eigen.hpp"
#include "tilth/calibration/diagnosis/restriction.hpp"

namespace tilth::calibration {

// Decision rules fixed a priori, never tuned to test data (see docs/diagnosis.md).
struct ScoreTestOptions {
  // σ² scale of the whitened residuals. Known Σ (the data state their σ): 1. When the stated σ are
  // only relative, the caller passes rᵀr/n (CALIBRATION.md §4).
  double sigma2 = 1.0;
  // Confounded when less than this fraction of the signature's energy survives re-tuning.
  double nu_threshold = 0.01;
  // Singular values of J (and eigenvalues of ZᵀMZ) below rel_tol × the largest count as zero.
  double rel_tol = 1e-10;
};

struct ScoreTest {
  int q = 0;               // parameters of the candidate (columns of Z)
  int q_effective = 0;     // rank of ZᵀMZ: the degrees of freedom actually tested
  double S = 0.0;          // rᵀ MZ (ZᵀMZ)⁺ ZᵀM r: predicted drop in the weighted sum of squares
  double LM = 0.0;         // bᵀ(σ²A + V)⁺b (= S/σ² for exact sensitivities; see SensitivityNoise)
  double LM_exact = 0.0;   // S / σ²: the statistic if Z had no noise
  double sensitivity_noise = 0.0;  // tr V / tr(σ²A): the share of the score variance from Z's noise
  double p_value = 1.0;    // P(χ²(q_eff) > LM)
  double F = 0.0;          // small-sample version (S/q)/((rᵀr − S)/(n − p − q))
  double p_value_F = 1.0;  // P(F(q_eff, n − p − q_eff) > F); 1 when no residual degrees of freedom
  // = S, in the weighted-SS units of rᵀr; with sensitivity noise the errors-in-variables drop
  // bᵀ(A − N)⁺b (regression dilution undone, see score_test.cpp), at most ‖Mr‖².
  double predicted_drop = 0.0;
  // (ZᵀMZ)⁺ ZᵀM r, in the units Z was differentiated in; with sensitivity noise (A − N)⁺b.
  Eigen::VectorXd gamma_one_step;
  double reliability = 1.0;  // smallest share of A's energy that is signature, not noise (≥ 0.25)
  double nu = 0.0;         // ‖MZ‖²_F / ‖Z‖²_F: share of the signature re-tuning cannot mimic
  double nu_min = 0.0;     // same along the most confounded direction of γ (= nu when q = 1)
  bool confounded = false;  // nu < threshold (or Z ≡ 0): not ranked
  double delta_aic = 0.0;  // −LM + 2 q_eff
  double delta_bic = 0.0;  // −LM + q_eff ln n
  // One-sided (restricted) test, Silvapulle & Silvapulle (1995): when the unrestricted one-step
  // estimate leaves the Restriction, LM, S, predicted_drop and gamma_one_step above are those of the
  // best admissible γ (the statistic is LM − min over admissible γ of the score's distance to Aγ in
  // its own metric), and the unrestricted values stay here. With a restriction the p-value is the
  // chi-bar-squared tail of the restricted statistic (exact for q ≤ 2; χ²(q) beyond, conservative).
  bool restricted = false;
  std::vector<std::string> binding;  // why of each constraint the estimate would have broken
  double LM_unrestricted = 0.0, predicted_drop_unrestricted = 0.0;
  Eigen::VectorXd gamma_unrestricted;
  // The null law of the one-sided statistic, Σ w_i χ²(i) (restriction.hpp): p_value is its tail.
  // Empty: no restriction, or one the weights are not computed for; p_value is then χ²(q_eff)'s.
  std::vector<double> chi_bar_weights;
};

// The residual-maker M = I − J J⁺, applied without forming the n×n matrix.
class ResidualProjector {
 public:
  ResidualProjector(const Eigen::MatrixXd& J, double rel_tol = 1e-10);
  Eigen::MatrixXd apply(const Eigen::MatrixXd& X) const;  // M X
  int rank() const { return static_cast<int>(U_.cols()); }
  Eigen::Index rows() const { return n_; }

 private:
  Eigen::Index n_ = 0;
  Eigen::MatrixXd U_;  // orthonormal basis of range(J)
};

// Sensitivities measured on a chaotic simulator (the DEM) are finite differences of noisy runs:
// Z = Z₀ + E, E independent of r (the diagnosis runs them on their own seeds), row k of E with
// covariance C_k. Under "the effect is absent" b = ZᵀMr then has variance σ²ZᵀMZ + V with
// V = Σ_k (Mr)_k² C_k: where the model misses for another reason (a large r), a noisy signature
// correlates with that miss by chance, and without V a pure-noise sensitivity would "explain" on
// average ‖r‖²/n of it (an effect that does nothing, ranked as if it did). With V the statistic is
// χ²(q) again for such a signature; a real signature, far above its noise, loses little.
// Empty = exact sensitivities (deterministic models): the classical test.
using SensitivityNoise = std::vector<Eigen::MatrixXd>;  // per row of Z: q×q covariance

// Throws std::invalid_argument on mismatched sizes or non-finite input.
ScoreTest score_test(const Eigen::VectorXd& r, const ResidualProjector& M, const Eigen::MatrixXd& Z,
                     const ScoreTestOptions& options = {}, const SensitivityNoise& z_noise = {},
                     const Restriction& restriction = {});
ScoreTest score_test(const Eigen::VectorXd& r, const Eigen::MatrixXd& J, const Eigen::MatrixXd& Z,
                     const ScoreTestOptions& options = {});

// Bonferroni adjustment: min(1, p × m).
double bonferroni(double p, int m);

}  // namespace tilth::calibration
