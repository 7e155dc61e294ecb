#include "tilth/calibration/diagnosis/restriction.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "tilth/calibration/diagnosis/distributions.hpp"

namespace tilth::calibration {

Restriction Restriction::without_evidence_only() const {
  Restriction out;
  for (Eigen::Index i = 0; i < G.rows(); ++i)
    if (!evidence_only[static_cast<std::size_t>(i)]) out.add(G.row(i), h(i), why[static_cast<std::size_t>(i)]);
  return out;
}

void Restriction::add(const Eigen::RowVectorXd& g, double bound, std::string reason, bool evidence_only_row) {
  if (G.rows() > 0 && g.size() != G.cols())
    throw std::invalid_argument("restriction: a constraint on " + std::to_string(g.size()) + " parameters added to one on " +
                                std::to_string(G.cols()));
  if (!g.allFinite() || !std::isfinite(bound)) throw std::invalid_argument("restriction: non-finite constraint (" + reason + ")");
  G.conservativeResize(G.rows() + 1, g.size());
  G.row(G.rows() - 1) = g;
  h.conservativeResize(h.size() + 1);
  h(h.size() - 1) = bound;
  why.push_back(std::move(reason));
  evidence_only.push_back(evidence_only_row);
}

namespace {
Eigen::MatrixXd pseudo_inverse(const Eigen::MatrixXd& X) {
  if (X.size() == 0) return Eigen::MatrixXd::Zero(X.cols(), X.rows());
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(X, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& s = svd.singularValues();
  const double cut = 1e-12 * (s.size() ? s(0) : 0.0);
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(s.size());
  for (Eigen::Index i = 0; i < s.size(); ++i)
    if (s(i) > cut && s(i) > 0.0) inv(i) = 1.0 / s(i);
  return svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose();
}

double gain_at(const Eigen::MatrixXd& H, const Eigen::VectorXd& f, const Eigen::VectorXd& g) {
  return 2.0 * f.dot(g) - g.dot(H * g);
}

// The maximiser of the gain on the affine set {γ : G_S γ = h_S}: γ = γ_p + N z with γ_p the
// least-norm solution and N a basis of G_S's null space; false when the equalities are
// inconsistent (two parallel constraints active at once).
bool maximise_on_face(const Eigen::MatrixXd& H, const Eigen::VectorXd& f, const Eigen::MatrixXd& GS,
                      const Eigen::VectorXd& hS, Eigen::VectorXd& out) {
  const Eigen::Index q = H.rows();
  if (GS.rows() == 0) {
    out = pseudo_inverse(H) * f;
    return true;
  }
  const Eigen::VectorXd gp = pseudo_inverse(GS) * hS;
  if ((GS * gp - hS).norm() > 1e-9 * (1.0 + hS.norm())) return false;
  Eigen::FullPivLU<Eigen::MatrixXd> lu(GS);
  const Eigen::MatrixXd N = lu.rank() < q ? Eigen::MatrixXd(lu.kernel()) : Eigen::MatrixXd::Zero(q, 0);
  if (N.cols() == 0 || (N.cols() == 1 && N.norm() == 0.0)) {
    out = gp;
    return true;
  }
  const Eigen::VectorXd z = pseudo_inverse(N.transpose() * H * N) * (N.transpose() * (f - H * gp));
  out = gp + N * z;
  return true;
}
}  // namespace

Eigen::VectorXd maximise_restricted_gain(const Eigen::MatrixXd& H, const Eigen::VectorXd& f, const Restriction& R,
                                         double& gain) {
  const Eigen::Index q = H.rows();
  if (H.cols() != q || f.size() != q || (!R.empty() && R.G.cols() != q))
    throw std::invalid_argument("restricted gain: H, f and the restriction disagree on the number of parameters");
  Eigen::VectorXd best = Eigen::VectorXd::Zero(q);
  gain = 0.0;  // γ = 0 (the effect off) is admissible by contract
  const Eigen::Index m = R.G.rows();
  const double tol = 1e-9;
  const auto admissible = [&](const Eigen::VectorXd& g) {
    for (Eigen::Index i = 0; i < m; ++i)
      if (R.G.row(i).dot(g) < R.h(i) - tol * (1.0 + std::abs(R.h(i)) + R.G.row(i).norm() * g.norm())) return false;
    return true;
  };
  // Every subset of at most q active constraints, as a bit mask over the m rows (m is a handful:
  // bounds, a measured side, a law's domain).
  if (m > 20) throw std::invalid_argument("restricted gain: more than 20 constraints");
  for (std::uint32_t mask = 0; mask < (1u << m); ++mask) {
    std::vector<Eigen::Index> act;
    for (Eigen::Index i = 0; i < m; ++i)
      if (mask & (1u << i)) act.push_back(i);
    if (static_cast<Eigen::Index>(act.size()) > q) continue;
    Eigen::MatrixXd GS(static_cast<Eigen::Index>(act.size()), q);
    Eigen::VectorXd hS(static_cast<Eigen::Index>(act.size()));
    for (std::size_t k = 0; k < act.size(); ++k) {
      GS.row(static_cast<Eigen::Index>(k)) = R.G.row(act[k]);
      hS(static_cast<Eigen::Index>(k)) = R.h(act[k]);
    }
    Eigen::VectorXd g;
    if (!maximise_on_face(H, f, GS, hS, g) || !g.allFinite() || !admissible(g)) continue;
    const double v = gain_at(H, f, g);
    if (v > gain) {
      gain = v;
      best = g;
    }
  }
  return best;
}

std::vector<double> chi_bar_weights(const Eigen::MatrixXd& H, const Restriction& R) {
  const Eigen::Index q = H.rows();
  std::vector<double> w(static_cast<std::size_t>(q + 1), 0.0);
  w[static_cast<std::size_t>(q)] = 1.0;
  std::vector<Eigen::Index> active;
  for (Eigen::Index i = 0; i < R.G.rows(); ++i)
    if (std::abs(R.h(i)) <= 1e-12 * (1.0 + R.G.row(i).norm()) && R.G.row(i).norm() > 0.0) active.push_back(i);
  if (active.empty() || q > 2 || q == 0) return w;
  // u = H^{1/2} γ makes the statistic's metric Euclidean; a constraint gᵀγ ≥ 0 becomes nᵀu ≥ 0
  // with n = H^{-1/2} g.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(H);
  const Eigen::VectorXd& lam = eig.eigenvalues();
  if (!(lam.minCoeff() > 1e-12 * std::max(lam.maxCoeff(), 0.0)) || !(lam.maxCoeff() > 0.0)) return w;
  const Eigen::MatrixXd H_inv_half = eig.eigenvectors() * lam.cwiseSqrt().cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  std::vector<Eigen::VectorXd> normals;
  for (Eigen::Index i : active) normals.push_back(H_inv_half * R.G.row(i).transpose());
  w.assign(w.size(), 0.0);
  if (q == 1) {
    bool up = false, down = false;
    for (const auto& n : normals) (n(0) > 0 ? up : down) = true;
    if (up && down) w[0] = 1.0;  // only γ = 0 is admissible: T ≡ 0
    else w[0] = w[1] = 0.5;
    return w;
  }
  // q = 2: the cone is the intersection of the half-planes nᵀu ≥ 0, one arc of the unit circle.
  // Its angle is π minus the smallest arc that holds every normal's direction (2π minus the
  // widest gap between neighbouring normals); when no half-circle holds them all, only u = 0
  // is admissible.
  constexpr double kPi = 3.14159265358979323846;
  std::vector<double> angle;
  for (const auto& n : normals) angle.push_back(std::atan2(n(1), n(0)));
  std::sort(angle.begin(), angle.end());
  double widest_gap = 2.0 * kPi - (angle.back() - angle.front());
  for (std::size_t k = 1; k < angle.size(); ++k) widest_gap = std::max(widest_gap, angle[k] - angle[k - 1]);
  const double spread = 2.0 * kPi - widest_gap;
  if (spread > kPi + 1e-12) {  // T ≡ 0
    w[0] = 1.0;
    return w;
  }
  const double theta = std::max(0.0, kPi - spread);
  if (theta <= 1e-12) {
    // A line (opposite normals): T is the square of a one-dimensional projection, χ²(1).
    w[1] = 1.0;
    return w;
  }
  w[2] = theta / (2.0 * kPi);
  w[1] = 0.5;
  w[0] = std::max(0.0, 0.5 - w[2]);
  return w;
}

double chi_bar_upper_tail(double t, const std::vector<double>& weights) {
  if (!(t > 0.0)) return 1.0;
  double p = 0.0;
  for (std::size_t i = 1; i < weights.size(); ++i)
    if (weights[i] > 0.0) p += weights[i] * chi2_upper_tail(t, static_cast<double>(i));
  return std::min(1.0, p);
}

}  // namespace tilth::calibration
