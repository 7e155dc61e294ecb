#include "tilth/calibration/diagnosis/score_test.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "tilth/calibration/diagnosis/distributions.hpp"

namespace tilth::calibration {

namespace {
bool all_finite(const Eigen::MatrixXd& X) { return X.allFinite(); }

// The rows of R that γ breaks.
std::vector<std::string> broken(const Restriction& R, const Eigen::VectorXd& g) {
  std::vector<std::string> out;
  for (Eigen::Index i = 0; i < R.G.rows(); ++i)
    if (R.G.row(i).dot(g) < R.h(i) - 1e-9 * (1.0 + std::abs(R.h(i)) + R.G.row(i).norm() * g.norm()))
      out.push_back(R.why[static_cast<std::size_t>(i)]);
  return out;
}

// The one-sided test (score_test.hpp, ScoreTest::restricted). Each statistic is a maximum of a
// concave quadratic in γ over all γ; restricted, the same maximum over the admissible γ:
//  - S (exact metric): 2bᵀγ − γᵀAγ, the linearised drop of the weighted SS at γ;
//  - LM with sensitivity noise: its score metric, 2(AW⁺b)ᵀγ − γᵀAW⁺Aγ, as the share of its own
//    unrestricted maximum it keeps (so LM ≤ its unrestricted value in every case);
//  - predicted drop and one-step γ (with noise: the errors-in-variables A − N in place of A)
//    over the region without its evidence-only rows.
// gamma_exact = A⁺b, the unrestricted estimate in the exact metric (the one-step γ may be the
// errors-in-variables one): a constraint broken by either makes the test restricted.
void restrict_to(const Restriction& R, const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                 const Eigen::VectorXd& gamma_exact, const Eigen::MatrixXd& W_pinv, const Eigen::MatrixXd& Ac,
                 double drop_cap, double sigma2, ScoreTest& t) {
  std::vector<std::string> why = broken(R, t.gamma_one_step);
  for (const auto& w : broken(R, gamma_exact))
    if (std::find(why.begin(), why.end(), w) == why.end()) why.push_back(w);
  if (why.empty()) return;
  t.restricted = true;
  t.binding = why;
  t.LM_unrestricted = t.LM;
  t.predicted_drop_unrestricted = t.predicted_drop;
  t.gamma_unrestricted = t.gamma_one_step;
  double S_r = 0.0;
  maximise_restricted_gain(A, b, R, S_r);
  t.S = std::max(0.0, S_r);
  t.LM_exact = t.S / sigma2;
  const Restriction Rp = R.without_evidence_only();  // bounds the prediction and the start
  if (W_pinv.size() == 0) {
    t.LM = t.LM_exact;
    double drop = 0.0;
    t.gamma_one_step = maximise_restricted_gain(A, b, Rp, drop);
    t.predicted_drop = std::max(0.0, drop);
    return;
  }
  const Eigen::MatrixXd H = A * W_pinv * A;
  const Eigen::VectorXd f = A * W_pinv * b;
  double full = 0.0, kept = 0.0;
  // The unrestricted maximum fᵀH⁺f by the same routine as the restricted one, so both use one
  // pseudo-inverse tolerance and kept ≤ full holds to rounding.
  maximise_restricted_gain(H, f, Restriction{}, full);
  maximise_restricted_gain(H, f, R, kept);
  const double share = full > 0.0 ? std::clamp(kept / full, 0.0, 1.0) : 0.0;
  t.LM = std::min(t.LM_exact, t.LM_unrestricted * share);
  double drop = 0.0;
  const Eigen::VectorXd g_c = maximise_restricted_gain(Ac, b, Rp, drop);
  // Shrinking towards γ = 0 keeps γ admissible (the region is convex and holds 0).
  const double shrink = drop > drop_cap && drop > 0.0 ? drop_cap / drop : 1.0;
  t.gamma_one_step = shrink * g_c;
  t.predicted_drop = std::max(0.0, std::min(drop, drop_cap));
}
}  // namespace

ResidualProjector::ResidualProjector(const Eigen::MatrixXd& J, double rel_tol) : n_(J.rows()) {
  if (!all_finite(J)) throw std::invalid_argument("score test: the fit's Jacobian J has non-finite entries");
  if (J.cols() == 0 || J.rows() == 0) {
    U_.resize(n_, 0);
    return;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeThinU);
  const Eigen::VectorXd& s = svd.singularValues();
  const double cut = rel_tol * (s.size() ? s(0) : 0.0);
  Eigen::Index k = 0;
  while (k < s.size() && s(k) > cut && s(k) > 0.0) ++k;
  U_ = svd.matrixU().leftCols(k);
}

Eigen::MatrixXd ResidualProjector::apply(const Eigen::MatrixXd& X) const {
  if (X.rows() != n_) throw std::invalid_argument("score test: matrix has " + std::to_string(X.rows()) +
                                                  " rows, the fit has " + std::to_string(n_) + " residuals");
  if (U_.cols() == 0) return X;
  return X - U_ * (U_.transpose() * X);
}

ScoreTest score_test(const Eigen::VectorXd& r, const ResidualProjector& M, const Eigen::MatrixXd& Z,
                     const ScoreTestOptions& options, const SensitivityNoise& z_noise, const Restriction& restriction) {
  if (r.size() != M.rows())
    throw std::invalid_argument("score test: r has " + std::to_string(r.size()) + " entries, J has " +
                                std::to_string(M.rows()) + " rows");
  if (Z.rows() != r.size())
    throw std::invalid_argument("score test: Z has " + std::to_string(Z.rows()) + " rows, r has " +
                                std::to_string(r.size()));
  if (!r.allFinite()) throw std::invalid_argument("score test: residual vector r has non-finite entries");
  if (!Z.allFinite()) throw std::invalid_argument("score test: sensitivities Z have non-finite entries");
  if (!(options.sigma2 > 0.0) || !std::isfinite(options.sigma2))
    throw std::invalid_argument("score test: sigma2 must be finite and > 0");
  if (!z_noise.empty() && z_noise.size() != static_cast<std::size_t>(Z.rows()))
    throw std::invalid_argument("score test: sensitivity noise has " + std::to_string(z_noise.size()) + " rows, Z has " +
                                std::to_string(Z.rows()));
  for (const auto& C : z_noise)
    if (C.rows() != Z.cols() || C.cols() != Z.cols() || !C.allFinite())
      throw std::invalid_argument("score test: each row's sensitivity noise must be a finite " + std::to_string(Z.cols()) +
                                  "×" + std::to_string(Z.cols()) + " covariance");
  if (!restriction.empty() && restriction.G.cols() != Z.cols())
    throw std::invalid_argument("score test: the restriction constrains " + std::to_string(restriction.G.cols()) +
                                " parameters, Z has " + std::to_string(Z.cols()));

  ScoreTest t;
  const Eigen::Index n = r.size();
  t.q = static_cast<int>(Z.cols());
  t.gamma_one_step = Eigen::VectorXd::Zero(Z.cols());
  const Eigen::MatrixXd MZ = M.apply(Z);
  const double z2 = Z.squaredNorm();
  if (z2 <= 0.0 || Z.cols() == 0) {
    // The effect does not move the predictions at all: nothing to test, nothing to rank.
    t.confounded = true;
    return t;
  }
  t.nu = MZ.squaredNorm() / z2;

  // A = ZᵀMZ (M symmetric idempotent), b = ZᵀMr = (MZ)ᵀr.
  const Eigen::MatrixXd A = MZ.transpose() * MZ;
  const Eigen::VectorXd b = MZ.transpose() * r;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(A);
  const Eigen::VectorXd& lam = eig.eigenvalues();
  const double lmax = lam.maxCoeff();
  const double cut = options.rel_tol * std::max(lmax, 0.0) + 1e-300;
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(lam.size());
  for (Eigen::Index i = 0; i < lam.size(); ++i)
    if (lam(i) > cut) {
      inv(i) = 1.0 / lam(i);
      ++t.q_effective;
    }
  const Eigen::MatrixXd Apinv = eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
  const Eigen::VectorXd gamma_exact = Apinv * b;
  t.gamma_one_step = gamma_exact;
  t.S = std::max(0.0, b.dot(t.gamma_one_step));

  // Most confounded direction: min over γ of ‖MZγ‖²/‖Zγ‖², a generalised eigenproblem.
  if (Z.cols() == 1) {
    t.nu_min = t.nu;
  } else {
    const Eigen::MatrixXd B = Z.transpose() * Z;
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> g(A, B);
    t.nu_min = (g.info() == Eigen::Success) ? std::max(0.0, g.eigenvalues().minCoeff()) : 0.0;
  }
  t.confounded = t.q_effective == 0 || t.nu < options.nu_threshold;

  t.LM_exact = t.LM = t.S / options.sigma2;
  t.predicted_drop = t.S;
  Eigen::MatrixXd W_pinv, Ac;  // with sensitivity noise: the score's metric (σ²A + V)⁺ and A − N
  double drop_cap = 0.0;
  if (!z_noise.empty() && t.q_effective > 0) {
    const Eigen::VectorXd Mr = M.apply(r);
    Eigen::MatrixXd V = Eigen::MatrixXd::Zero(Z.cols(), Z.cols());
    for (Eigen::Index k = 0; k < Mr.size(); ++k) V += Mr(k) * Mr(k) * z_noise[static_cast<std::size_t>(k)];
    const Eigen::MatrixXd W = options.sigma2 * A + V;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ew(W);
    const Eigen::VectorXd& wl = ew.eigenvalues();
    const double wcut = options.rel_tol * std::max(wl.maxCoeff(), 0.0) + 1e-300;
    Eigen::VectorXd winv = Eigen::VectorXd::Zero(wl.size());
    for (Eigen::Index i = 0; i < wl.size(); ++i)
      if (wl(i) > wcut) winv(i) = 1.0 / wl(i);
    const Eigen::VectorXd y = ew.eigenvectors().transpose() * b;
    t.LM = std::min(t.LM_exact, std::max(0.0, y.dot(winv.asDiagonal() * y)));
    W_pinv = ew.eigenvectors() * winv.asDiagonal() * ew.eigenvectors().transpose();
    const double ta = options.sigma2 * A.trace();
    t.sensitivity_noise = ta > 0.0 ? V.trace() / ta : 0.0;

    // Regression dilution: A = ZᵀMZ holds the signature's energy AND its noise, E[EᵀME] =
    // N = Σ_k M_kk C_k, so the drop predicted from a noisy Z (and the one-step γ) is attenuated
    // towards 0. The errors-in-variables estimates use A − N instead. In the range of A, with
    // A = L Lᵀ: K = L⁻¹ N L⁻ᵀ = U κ Uᵀ, reliability ρ = 1 − κ per direction, floored at
    // kMinReliability (a direction that is mostly noise is not deattenuated past ×4: its drop
    // would be a guess), A_c = L U ρ Uᵀ Lᵀ. The predicted drop never exceeds ‖Mr‖².
    constexpr double kMinReliability = 0.25;
    Eigen::VectorXd m_diag(n);
    {
      const Eigen::MatrixXd Mi = M.apply(Eigen::MatrixXd::Identity(n, n));
      m_diag = Mi.diagonal();
    }
    Eigen::MatrixXd N = Eigen::MatrixXd::Zero(Z.cols(), Z.cols());
    for (Eigen::Index k = 0; k < n; ++k) N += std::max(0.0, m_diag(k)) * z_noise[static_cast<std::size_t>(k)];
    std::vector<Eigen::Index> keep;
    for (Eigen::Index i = 0; i < lam.size(); ++i)
      if (lam(i) > cut) keep.push_back(i);
    const Eigen::Index qr = static_cast<Eigen::Index>(keep.size());
    Eigen::MatrixXd Linv(qr, Z.cols());  // Λ^{-1/2} Vᵀ on the range of A
    for (Eigen::Index a = 0; a < qr; ++a)
      Linv.row(a) = eig.eigenvectors().col(keep[static_cast<std::size_t>(a)]).transpose() / std::sqrt(lam(keep[static_cast<std::size_t>(a)]));
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ek(Linv * N * Linv.transpose());
    Eigen::VectorXd inv_rho(qr);
    double rho_min = 1.0;
    for (Eigen::Index a = 0; a < qr; ++a) {
      const double rho = std::clamp(1.0 - ek.eigenvalues()(a), kMinReliability, 1.0);
      inv_rho(a) = 1.0 / rho;
      rho_min = std::min(rho_min, rho);
    }
    const Eigen::MatrixXd G = Linv.transpose() * ek.eigenvectors();  // A_c⁺ = G ρ⁻¹ Gᵀ
    const Eigen::VectorXd gamma_c = G * (inv_rho.asDiagonal() * (G.transpose() * b));
    const double drop_c = b.dot(gamma_c), cap = Mr.squaredNorm();
    const double shrink = drop_c > cap && drop_c > 0.0 ? cap / drop_c : 1.0;
    t.reliability = rho_min;
    t.gamma_one_step = shrink * gamma_c;
    t.predicted_drop = std::max(0.0, std::min(drop_c, cap));
    drop_cap = cap;
    {
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ec(G * inv_rho.asDiagonal() * G.transpose());
      Eigen::VectorXd cinv = Eigen::VectorXd::Zero(ec.eigenvalues().size());
      const double ccut = options.rel_tol * std::max(ec.eigenvalues().maxCoeff(), 0.0) + 1e-300;
      for (Eigen::Index i = 0; i < cinv.size(); ++i)
        if (ec.eigenvalues()(i) > ccut) cinv(i) = 1.0 / ec.eigenvalues()(i);
      Ac = ec.eigenvectors() * cinv.asDiagonal() * ec.eigenvectors().transpose();
    }
  }
  if (!restriction.empty() && t.q_effective > 0) restrict_to(restriction, A, b, gamma_exact, W_pinv, Ac, drop_cap, options.sigma2, t);
  // The score that counts as evidence, in weighted-SS units (S itself stays the predicted drop).
  const double S_evidence = t.LM * options.sigma2;
  if (t.q_effective > 0) {
    if (!restriction.empty() && t.q_effective == t.q) {
      // The weights in the statistic's own metric: A/σ² exact, A W⁺ A with sensitivity noise.
      const Eigen::MatrixXd H = W_pinv.size() ? Eigen::MatrixXd(A * W_pinv * A) : A;
      t.chi_bar_weights = chi_bar_weights(H, restriction);
      t.p_value = chi_bar_upper_tail(t.LM, t.chi_bar_weights);
    } else {
      t.p_value = chi2_upper_tail(t.LM, t.q_effective);
    }
    const double rr = r.squaredNorm();
    const double dof = static_cast<double>(n - M.rank() - t.q_effective);
    const double rest = rr - t.S;
    if (dof > 0.0 && rest > 0.0) {
      t.F = (S_evidence / t.q_effective) / (rest / dof);
      t.p_value_F = f_upper_tail(t.F, t.q_effective, dof);
    } else if (dof > 0.0) {
      t.F = std::numeric_limits<double>::infinity();  // the effect explains all of r
      t.p_value_F = 0.0;
    }
  }
  t.delta_aic = -t.LM + 2.0 * t.q_effective;
  t.delta_bic = -t.LM + t.q_effective * std::log(static_cast<double>(n));
  return t;
}

ScoreTest score_test(const Eigen::VectorXd& r, const Eigen::MatrixXd& J, const Eigen::MatrixXd& Z,
                     const ScoreTestOptions& options) {
  return score_test(r, ResidualProjector(J, options.rel_tol), Z, options);
}

double bonferroni(double p, int m) { return std::min(1.0, p * std::max(1, m)); }

}  // namespace tilth::calibration
