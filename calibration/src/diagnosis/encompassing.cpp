#include "tilth/calibration/diagnosis/encompassing.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

namespace tilth::calibration {

namespace {

// −ln p of a χ²(k) statistic x, finite where p underflows to 0 (x beyond ~1400): from the leading
// term of the upper incomplete gamma's asymptotic series, Q(k/2, x/2) ≈ (x/2)^(k/2−1) e^(−x/2) / Γ(k/2).
// Two very strong candidates (p = 0 both ways in doubles) are still ordered by their evidence.
// Kept by hand: Boost.Math 1.74 (Debian 12) has no logarithm of Q, the one thing that would replace it.
double minus_log_p(double p, double x, double k) {
  if (p > 1e-280) return -std::log(p);
  return 0.5 * x - (0.5 * k - 1.0) * std::log(0.5 * x) + std::lgamma(0.5 * k);
}

}  // namespace

double conditional_p_value(const TestedRows& rows, const Candidate& given, const Candidate& tested,
                           const ScoreTestOptions& so) {
  return conditional_test(rows, given, tested, so).p;
}

ConditionalTest conditional_test(const TestedRows& rows, const Candidate& given, const Candidate& tested,
                                 const ScoreTestOptions& so) {
  // With `given` freed, the model is r = Jδ + Z_given γ + ε, but Z_given was measured with error
  // E (row covariance C_k): the residual then carries −E γ besides ε, row variance σ² + γᵀC_kγ.
  // Ignored, that noise is a residual the test takes for signal, and any candidate correlates with
  // it by chance. Each row is reweighted by σ/√(σ² + γᵀC_kγ), γ the given one's (deattenuated)
  // one-step estimate; the tested candidate's own noise is scaled alike.
  const Eigen::Index n = rows.r.size();
  Eigen::VectorXd w = Eigen::VectorXd::Ones(n);
  const Eigen::VectorXd& g = given.test.gamma_one_step;
  if (!given.Z_noise.empty() && g.size() == given.Z.cols())
    for (Eigen::Index k = 0; k < n; ++k) {
      const double extra = g.dot(given.Z_noise[static_cast<std::size_t>(k)] * g);
      w(k) = std::sqrt(so.sigma2 / (so.sigma2 + std::max(0.0, extra)));
    }
  Eigen::MatrixXd J(n, rows.J.cols() + given.Z.cols());
  J << rows.J, given.Z;
  J = w.asDiagonal() * J;
  const Eigen::VectorXd r = w.asDiagonal() * rows.r;
  const Eigen::MatrixXd Z = w.asDiagonal() * tested.Z;
  SensitivityNoise noise = tested.Z_noise;
  for (std::size_t k = 0; k < noise.size(); ++k) noise[k] *= w(static_cast<Eigen::Index>(k)) * w(static_cast<Eigen::Index>(k));
  const ScoreTest t = score_test(r, ResidualProjector(J), Z, so, noise, tested.restriction);
  if (t.confounded) return {};
  return {t.p_value, minus_log_p(t.p_value, t.LM, t.q_effective)};
}

void promote_encompassing(std::vector<Candidate>& ranked, const TestedRows& rows, const ScoreTestOptions& so,
                          double alpha) {
  std::set<std::string> displaced;
  while (!ranked.empty() && ranked.front().significant) {
    bool moved = false;
    for (std::size_t i = 1; i < ranked.size() && !moved; ++i) {
      Candidate& c = ranked[i];
      if (!c.significant || displaced.count(c.effect)) continue;
      const ConditionalTest beyond = conditional_test(rows, ranked.front(), c, so);
      const ConditionalTest back = conditional_test(rows, c, ranked.front(), so);
      // Encompassing: c explains a significant part beyond the first, the first nothing beyond c.
      // Outweighing: each explains a significant part beyond the other (the data may lack both),
      // and c's part is the more significant: added first, c leaves the other the less to explain.
      if (beyond.p < alpha && (back.p >= alpha || beyond.minus_log_p > back.minus_log_p)) {
        c.encompasses = ranked.front().effect;
        c.p_encompassing = {beyond.p, back.p};
        displaced.insert(c.encompasses);
        const auto at = ranked.begin() + static_cast<std::ptrdiff_t>(i);
        std::rotate(ranked.begin(), at, at + 1);  // c first, the others keep their order
        moved = true;
      }
    }
    if (!moved) break;
  }
}

void compare_with_best(std::vector<Candidate>& ranked, const TestedRows& rows, const ScoreTestOptions& so,
                       double alpha) {
  if (ranked.empty() || !ranked.front().significant) return;
  const Candidate& best = ranked.front();
  for (std::size_t i = 1; i < ranked.size(); ++i) {
    Candidate& c = ranked[i];
    if (!c.significant) continue;
    c.p_beyond_best = conditional_p_value(rows, best, c, so);
    c.p_best_beyond = conditional_p_value(rows, c, best, so);
    c.tested_against_best = true;
    c.indistinguishable_from_best = c.p_beyond_best >= alpha && c.p_best_beyond >= alpha;
  }
}

}  // namespace tilth::calibration
