#include "tilth/calibration/diagnosis/refit_start.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "tilth/calibration/fit/objective.hpp"

namespace tilth::calibration {

namespace {
// θ̂ + Δθ with Δθ = J⁺(r − Zγ̂): the re-tuning that goes with γ̂ in the score test's linearisation
// (r ≈ JΔθ + Zγ). J is in the physical units of θ (fit.json's), Z in those of γ. Empty when the
// shapes do not match (nothing to step).
ParameterMap joint_step(const ParameterMap& one_step, const FitResult& baseline, const TestedRows& rows,
                        const Candidate& c, const ParameterSpace& space) {
  const Eigen::Index q = static_cast<Eigen::Index>(c.parameters.size());
  const Eigen::Index p = static_cast<Eigen::Index>(baseline.free_parameters.size());
  if (p == 0 || rows.J.cols() != p || c.Z.cols() != q || c.Z.rows() != rows.r.size()) return {};
  Eigen::VectorXd gamma(q);
  for (Eigen::Index j = 0; j < q; ++j) {
    const CandidateParameter& cp = c.parameters[static_cast<std::size_t>(j)];
    gamma(j) = cp.start - cp.neutral;
  }
  const Eigen::VectorXd dtheta = rows.J.completeOrthogonalDecomposition().solve(rows.r - c.Z * gamma);
  if (!dtheta.allFinite()) return {};
  ParameterMap out = one_step;
  for (Eigen::Index k = 0; k < p; ++k) {
    const std::string& name = baseline.free_parameters[static_cast<std::size_t>(k)];
    const ParameterSpec& s = space.spec(name);
    out[name] = std::clamp(baseline.parameter(name).value + dtheta(k), s.lower, s.upper);
  }
  return out;
}
}  // namespace

RefitStart choose_refit_start(const Job& refit, const FitResult& baseline, const Diagnosis& diagnosis,
                              const Candidate& candidate, Executor& executor) {
  RefitStart out;
  const ParameterSpace& space = refit.parameters;
  out.values = space.start_values();
  out.objective_baseline = baseline.objective;
  out.objective_joint_step = std::numeric_limits<double>::quiet_NaN();
  StageObjective objective(refit, space, {}, executor, "refit start");
  const auto first = objective.evaluate_one(space.to_unit(out.values));
  out.objective_one_step = first.objective;
  out.one_step_failed_runs = first.predictions.failed_requests;
  if (!(out.objective_one_step > out.objective_baseline)) return out;

  const ParameterMap joint = joint_step(out.values, baseline, diagnosis.rows, candidate, space);
  if (!joint.empty()) out.objective_joint_step = objective.evaluate_one(space.to_unit(joint)).objective;
  if (std::isfinite(out.objective_joint_step) && out.objective_joint_step < out.objective_one_step) {
    out.chosen = "joint_step";
    out.values = joint;
  }
  const std::string joint_text = std::isfinite(out.objective_joint_step)
                                     ? fmt::format("{:.4g}", out.objective_joint_step)
                                     : std::string("not available");
  // A failed run (no steady state, say) scores its point with the failure marker: then the start is
  // worse for that reason, not (only) because it counts the miss twice.
  const std::string why =
      out.one_step_failed_runs > 0
          ? fmt::format("{} of its runs failed", out.one_step_failed_runs)
          : fmt::format("re-tuning had already absorbed part of what {} explains", candidate.effect);
  out.finding = fmt::format(
      "the one-step start (the effect at its one-step estimate, the re-tuned parameters at the baseline's) has "
      "objective {:.4g}, worse than the baseline's {:.4g}: {}; the joint linearised step (the effect and the "
      "re-tuning together) has objective {}, and the refit starts from {}",
      out.objective_one_step, out.objective_baseline, why, joint_text,
      out.chosen == "joint_step" ? "the joint step" : "the one-step start all the same");
  return out;
}

}  // namespace tilth::calibration
