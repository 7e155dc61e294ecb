#include "tilth/calibration/reproduce/refit_restart.hpp"

#include <string>

namespace tilth::calibration {

Job design_restart_job(const AddEffectResult& added) {
  Job job = added.job;
  const int budget = job.optimiser.max_evaluations;
  const int design = 4 * static_cast<int>(added.fit.free_parameters.size());
  auto restart = [&](OptimiserOptions& o) {
    o.method = "global";
    o.local = "bobyqa";
    if (budget > 0) {
      o.points = design;
      o.max_evaluations = design + budget;
    }
  };
  restart(job.optimiser);
  for (auto& stage : job.stages) restart(stage.optimiser);
  return job;
}

bool restart_short_refit(AddEffectResult& added, const FitResult& baseline, const DiagnosisOptions& options,
                         const std::function<FitResult(const Job&)>& refit,
                         const std::function<void(const std::string&)>& say) {
  if (!(added.predicted_drop > 0.0) || added.drop_ratio >= kRestartBelowDropRatio) return false;
  if (say)
    say("the refit reached " + std::to_string(added.drop_ratio) +
        " of the predicted drop: restarting it from a space-filling design");
  Job job = design_restart_job(added);
  FitResult second = refit(job);
  if (second.chi2 < added.fit.chi2) {
    // The kept refit did not start where refit_start chose; everything else is derived anew.
    added.start.chosen = "design_restart";
    added.start.finding = "the refit from the " +
                          std::string(added.start.finding.empty() ? "one-step start" : "chosen start") +
                          " reached less than half the predicted drop; the refit kept is the one restarted "
                          "from a space-filling design";
    const double chi2 = second.chi2;
    adopt_refit(added, std::move(job), std::move(second), baseline, options);
    if (say) say("the restarted refit is better (chi2 " + std::to_string(chi2) + "): kept");
  }
  return true;
}

}  // namespace tilth::calibration
