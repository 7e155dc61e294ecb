#include "tilth/calibration/diagnosis/signature.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <tuple>

#include <fmt/format.h>

namespace tilth::calibration {

int side_of(StepRule rule) {
  switch (rule) {
    case StepRule::Central: return 0;
    case StepRule::Forward: return +1;
    default: return -1;  // Backward, and BackwardFirst until its other side is measured
  }
}

namespace {
// Covariance of one row of the difference quotients D (score_test.hpp, SensitivityNoise) from the
// errors of its runs: se_plus/se_minus per parameter (sides: 0 central, ±1 one-sided), se_reference of the shared run at θ. A
// central column has (s₊² + s₋²)/4h²; the one-sided columns (s²/h² each) also share the
// reference run's error, which correlates them.
Eigen::MatrixXd difference_noise(const std::vector<int>& sides, const std::vector<double>& steps,
                                 const Eigen::RowVectorXd& se_plus, const Eigen::RowVectorXd& se_minus,
                                 double se_reference) {
  const Eigen::Index q = static_cast<Eigen::Index>(sides.size());
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(q, q);
  Eigen::VectorXd ref_coef = Eigen::VectorXd::Zero(q);  // ∂D(i, j)/∂(reference error)
  for (Eigen::Index j = 0; j < q; ++j) {
    const int side = sides[static_cast<std::size_t>(j)];
    const double h = steps[static_cast<std::size_t>(j)];
    const double sp = se_plus(j), sm = se_minus(j);
    if (side == 0) {
      C(j, j) = (sp * sp + sm * sm) / (4 * h * h);
    } else {
      const double s_run = side > 0 ? sp : sm;
      C(j, j) = s_run * s_run / (h * h);
      ref_coef(j) = side > 0 ? -1.0 / h : 1.0 / h;
    }
  }
  C += se_reference * se_reference * ref_coef * ref_coef.transpose();
  return C;
}
}  // namespace

Signature measure_signature(const Effect& e, std::size_t candidate, const std::vector<SensitivityRun>& runs,
                            const Predictions* reference, const FitResult& fit, const std::set<std::size_t>& tested) {
  const Eigen::Index np = static_cast<Eigen::Index>(fit.points.size());
  const Eigen::Index q = static_cast<Eigen::Index>(e.parameters.size());
  Signature s;
  s.steps.resize(static_cast<std::size_t>(q), 0.0);
  s.sides.resize(static_cast<std::size_t>(q), 0);
  for (std::size_t j = 0; j < e.parameters.size(); ++j) {
    s.steps[j] = e.parameters[j].step();
    s.sides[j] = side_of(e.parameters[j].resolved_step_rule());
  }

  // The run each (column, sign) of a central column uses, and each one-sided column: the last one
  // given (an enlarged step, or the other side of a backward-first column).
  std::map<std::pair<std::size_t, int>, const SensitivityRun*> used;
  for (const auto& rk : runs) {
    if (rk.candidate != candidate) continue;
    const bool central = s.sides[rk.parameter] == 0;
    if (!central) {
      used.erase({rk.parameter, -rk.sign});
      s.sides[rk.parameter] = rk.sign;
    }
    used[{rk.parameter, rk.sign}] = &rk;
  }

  Eigen::MatrixXd plus = Eigen::MatrixXd::Constant(np, q, NAN), minus = plus;
  Eigen::MatrixXd se_plus = Eigen::MatrixXd::Zero(np, q), se_minus = se_plus;
  for (const auto& [key, rk] : used) {
    const Eigen::Index j = static_cast<Eigen::Index>(rk->parameter);
    s.steps[rk->parameter] = rk->step;
    const auto& pts = rk->prediction->points;
    for (std::size_t i : tested) {
      if (pts[i].ok) continue;
      s.without.insert(i);
      if (s.first_failure.empty()) {
        const EffectParameter& p = e.parameters[rk->parameter];
        s.first_failure = fmt::format("sensitivity run {} = {:.6g} failed at {} ({}): {}", p.name,
                                      p.neutral + rk->sign * rk->step, fit.points[i].label, fit.points[i].dataset,
                                      pts[i].error);
      }
    }
    for (Eigen::Index i = 0; i < np; ++i) {
      (rk->sign > 0 ? plus : minus)(i, j) = pts[static_cast<std::size_t>(i)].value;
      (rk->sign > 0 ? se_plus : se_minus)(i, j) =
          run_error(pts[static_cast<std::size_t>(i)].std_error, fit.points[static_cast<std::size_t>(i)]);
    }
  }

  // The noise of each difference, from the runs' own standard errors (the mean over replicate
  // specimens on the DEM; 0 for a deterministic model) or the probed scatter (run_error).
  s.noise.assign(static_cast<std::size_t>(np), Eigen::MatrixXd::Zero(q, q));
  s.D = Eigen::MatrixXd::Zero(np, q);
  for (std::size_t i : tested) {
    if (s.without.count(i)) continue;
    const Eigen::Index ii = static_cast<Eigen::Index>(i);
    // A reference point that failed (a DEM cut with no steady state) falls back to the fit's own
    // prediction there, so one failed run does not leave every effect untested.
    const bool reference_ok = reference != nullptr && reference->points[i].ok;
    const double f0 = reference_ok ? reference->points[i].value : fit.points[i].prediction;
    const double se0 = run_error(reference_ok ? reference->points[i].std_error : fit.points[i].prediction_se, fit.points[i]);
    s.noise[i] = difference_noise(s.sides, s.steps, se_plus.row(ii), se_minus.row(ii), se0);
    s.any_noise = s.any_noise || s.noise[i].squaredNorm() > 0.0;
    for (Eigen::Index j = 0; j < q; ++j) {
      const double h = s.steps[static_cast<std::size_t>(j)];
      const int side = s.sides[static_cast<std::size_t>(j)];
      s.D(ii, j) = side == 0  ? (plus(ii, j) - minus(ii, j)) / (2 * h)
                   : side > 0 ? (plus(ii, j) - f0) / h
                              : (f0 - minus(ii, j)) / h;
    }
  }
  return s;
}

std::vector<WeakColumn> weak_columns(const Effect& e, const Signature& s, const TestedRows& rows) {
  std::vector<WeakColumn> weak;
  if (!s.any_noise) return weak;
  const Eigen::MatrixXd Z = rows.whiten(s.D);
  const std::vector<Eigen::MatrixXd> V = rows.whiten_noise(s.noise);
  if (!Z.allFinite()) return weak;  // the caller reports the candidate untested
  for (std::size_t j = 0; j < e.parameters.size(); ++j) {
    const EffectParameter& p = e.parameters[j];
    const int side = s.sides[j];
    if (side == 0) continue;
    const Eigen::Index jj = static_cast<Eigen::Index>(j);
    double noise = 0.0;
    for (const auto& Vk : V) noise += Vk(jj, jj);
    if (!(noise > 0.0)) continue;
    const double snr = Z.col(jj).squaredNorm() / noise;
    if (snr >= kMinSignalToNoise) continue;
    const double room = side > 0 ? p.upper - p.neutral : p.neutral - p.lower;
    const double h = s.steps[j];
    const double h2 = std::min(kStepGrowth * h, room);
    if (h2 > h) weak.push_back({j, snr, h, h2});
  }
  return weak;
}

std::vector<std::size_t> other_side_columns(const Effect& e, const Signature& s, const TestedRows& rows,
                                            const ResidualProjector& M, const ScoreTestOptions& so) {
  std::vector<std::size_t> out;
  bool any = false;
  for (std::size_t j = 0; j < e.parameters.size(); ++j)
    any = any || (e.parameters[j].resolved_step_rule() == StepRule::BackwardFirst && s.sides[j] < 0);
  if (!any) return out;
  const Eigen::MatrixXd Z = rows.whiten(s.D);
  if (!Z.allFinite() || Z.squaredNorm() == 0.0) return out;
  const ScoreTest t = score_test(rows.r, M, Z, so, s.any_noise ? rows.whiten_noise(s.noise) : SensitivityNoise{});
  for (std::size_t j = 0; j < e.parameters.size(); ++j)
    if (e.parameters[j].resolved_step_rule() == StepRule::BackwardFirst && s.sides[j] < 0 &&
        t.gamma_one_step(static_cast<Eigen::Index>(j)) > 0.0)
      out.push_back(j);
  return out;
}

Restriction admissible_region(const Effect& e, const Signature& s, const TestedRows& rows) {
  Restriction R;
  const Eigen::Index q = static_cast<Eigen::Index>(e.parameters.size());
  for (Eigen::Index j = 0; j < q; ++j) {
    const EffectParameter& p = e.parameters[static_cast<std::size_t>(j)];
    const Eigen::RowVectorXd unit = Eigen::RowVectorXd::Unit(q, j);
    R.add(unit, p.lower - p.neutral, fmt::format("{} >= {:.4g} (its lower bound)", p.name, p.lower));
    R.add(-unit, p.neutral - p.upper, fmt::format("{} <= {:.4g} (its upper bound)", p.name, p.upper));
    if (p.resolved_step_rule() != StepRule::BackwardFirst) continue;
    if (s.sides[static_cast<std::size_t>(j)] < 0)
      R.add(-unit, 0.0, fmt::format("{} <= {:.4g} (the side its difference measured)", p.name, p.neutral));
    else
      R.add(unit, 0.0, fmt::format("{} >= {:.4g} (the side its difference measured)", p.name, p.neutral));
  }
  if (!e.domain) return R;
  CovariateRanges ranges;
  for (const auto& row : rows.rows)
    for (const auto& [name, v] : row.covariates) {
      auto [it, fresh] = ranges.try_emplace(name, v, v);
      if (!fresh) it->second = {std::min(it->second.first, v), std::max(it->second.second, v)};
    }
  for (const DomainConstraint& c : e.domain(ranges)) {
    if (static_cast<Eigen::Index>(c.a.size()) != q)
      throw std::invalid_argument(fmt::format("effect {}: a domain constraint has {} coefficients, the effect {} parameters",
                                              e.name, c.a.size(), q));
    // Σ a_j (neutral_j + γ_j) ≥ bound  ⇔  aᵀγ ≥ bound − aᵀneutral.
    Eigen::RowVectorXd a(q);
    double at_neutral = 0.0;
    for (Eigen::Index j = 0; j < q; ++j) {
      a(j) = c.a[static_cast<std::size_t>(j)];
      at_neutral += a(j) * e.parameters[static_cast<std::size_t>(j)].neutral;
    }
    R.add(a, c.bound - at_neutral, c.why, c.evidence_only);
  }
  return R;
}

}  // namespace tilth::calibration
