#include "tilth/calibration/diagnosis/stretched.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace tilth::calibration {

std::vector<StretchedParameter> stretched_parameters(const std::vector<CandidateParameter>& parameters,
                                                     const FitResult& refit) {
  std::vector<StretchedParameter> out;
  for (const auto& p : parameters) {
    const auto it = std::find_if(refit.parameters.begin(), refit.parameters.end(),
                                 [&](const FittedParameter& f) { return f.name == p.name; });
    if (it == refit.parameters.end() || !std::isfinite(it->value) || !(p.upper > p.lower)) continue;
    const double tol = kStretchedTolerance * (p.upper - p.lower);
    if (it->value <= p.lower + tol) out.push_back({p.name, "lower", it->value, p.lower});
    else if (it->value >= p.upper - tol) out.push_back({p.name, "upper", it->value, p.upper});
  }
  return out;
}

std::string stretched_sentence(const std::vector<StretchedParameter>& s) {
  std::string out;
  for (const auto& p : s)
    out += (out.empty() ? "" : "; ") + fmt::format("{} ended on its {} bound {:.4g}", p.name, p.bound, p.limit);
  return out + ": stretched to its limit";
}

const Candidate* significant_runner_up(const Diagnosis& d, const std::string& added) {
  for (const auto& c : d.candidates)
    if (c.status == "ranked" && c.significant && c.effect != added) return &c;
  return nullptr;
}

std::string alternative_sentence(const std::vector<StretchedParameter>& stretched, const Candidate& runner_up) {
  std::string estimate;
  bool inside = !runner_up.test.restricted;
  for (const auto& p : runner_up.parameters) {
    estimate += (estimate.empty() ? "" : ", ") + fmt::format("{} = {:.4g}", p.name, p.one_step);
    inside = inside && p.one_step >= p.lower && p.one_step <= p.upper;
  }
  const std::string p_text =
      runner_up.p_bonferroni < 1e-300 ? std::string("< 1e-300") : fmt::format("{:.3g}", runner_up.p_bonferroni);
  return fmt::format("{}; the runner-up {} (Bonferroni p = {}) {} (one-step estimate {}): try `tilth diagnose DIR "
                     "--add {}`",
                     stretched_sentence(stretched), runner_up.effect, p_text,
                     inside ? "does not need a bound" : "breaks a bound as well", estimate, runner_up.effect);
}

std::size_t prefer_unstretched(std::vector<std::size_t>& order, const std::vector<double>& delta_bic,
                               const std::vector<bool>& stretched, const std::vector<bool>& failed) {
  if (order.size() < 2 || !stretched[order.front()] || failed[order.front()]) return order.size();
  const double best = delta_bic[order.front()];
  for (std::size_t k = 1; k < order.size(); ++k) {
    const std::size_t i = order[k];
    if (stretched[i] || failed[i] || delta_bic[i] - best >= kNearTieBic) continue;
    order.erase(order.begin() + static_cast<std::ptrdiff_t>(k));
    order.insert(order.begin(), i);
    return i;
  }
  return order.size();
}

}  // namespace tilth::calibration
