#include "tilth/calibration/diagnosis/joint_job.hpp"

#include <algorithm>
#include <set>

#include "tilth/calibration/diagnosis/held_parameters.hpp"

namespace tilth::calibration {

Job joint_job(const Job& job, const FitResult& fit, const Effect& effect, const std::vector<double>& effect_starts) {
  const ParameterMap theta = fit.values();
  const std::set<std::string> was_free(fit.free_parameters.begin(), fit.free_parameters.end());
  std::set<std::string> effect_names;
  for (const auto& p : effect.parameters) effect_names.insert(p.name);
  std::vector<ParameterSpec> specs;
  for (ParameterSpec s : job.parameters.specs()) {
    if (effect_names.count(s.name)) continue;
    const auto it = theta.find(s.name);
    if (!s.tie) {
      if (it != theta.end()) s.start = std::clamp(it->second, s.lower, s.upper);
      s.fixed = !was_free.count(s.name);
    }
    specs.push_back(s);
  }
  for (std::size_t j = 0; j < effect.parameters.size(); ++j) {
    const EffectParameter& p = effect.parameters[j];
    ParameterSpec s;
    s.name = p.name;
    s.unit = p.unit;
    s.lower = p.lower;
    s.upper = p.upper;
    s.scale = p.scale == "log" ? Scale::log : Scale::linear;
    s.start = std::clamp(j < effect_starts.size() ? effect_starts[j] : p.neutral, p.lower, p.upper);
    s.fixed = false;
    if (is_held_candidate(effect.name) && job.parameters.has(p.name)) s.prior = job.parameters.spec(p.name).prior;
    specs.push_back(s);
  }
  Job out = job;
  out.parameters = ParameterSpace(specs);
  out.stages.clear();
  out.name = job.name + " + " + effect.name;
  out.raw["name"] = out.name;
  return out;
}

}  // namespace tilth::calibration
