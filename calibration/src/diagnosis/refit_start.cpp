#include "tilth/calibration/diagnosis/refit_start.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "tilth/calibration/diagnosis/trial_step.hpp"
#include "tilth/calibration/fit/objective.hpp"

namespace tilth::calibration {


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
  out.one_step_predictions = first.predictions;
  if (!(out.objective_one_step > out.objective_baseline)) return out;

  // With nothing re-tuned the joint step is the one-step start itself: nothing else to try.
  const ParameterMap joint = baseline.free_parameters.empty()
                                 ? ParameterMap{}
                                 : joint_linearised_step(out.values, baseline, diagnosis.rows, candidate, space);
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
  std::string why = fmt::format("re-tuning had already absorbed part of what {} explains", candidate.effect);
  if (out.one_step_failed_runs > 0) {
    why = fmt::format("{} of its runs failed", out.one_step_failed_runs);
    const auto reasons = failure_reasons(objective.failures());
    if (!reasons.empty()) why += " (" + reasons.front().first + ")";
  }
  out.finding = fmt::format(
      "the one-step start (the effect at its one-step estimate, the re-tuned parameters at the baseline's) has "
      "objective {:.4g}, worse than the baseline's {:.4g}: {}; the joint linearised step (the effect and the "
      "re-tuning together) has objective {}, and the refit starts from {}",
      out.objective_one_step, out.objective_baseline, why, joint_text,
      out.chosen == "joint_step" ? "the joint step" : "the one-step start all the same");
  return out;
}

}  // namespace tilth::calibration
