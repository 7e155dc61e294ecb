#include "tilth/calibration/effects/analytic_surrogate.hpp"

#include <cmath>
#include <stdexcept>

#include "tilth/calibration/effects/effect.hpp"
#include "tilth/calibration/models/analytic.hpp"

namespace tilth::calibration {

namespace {
double number(const nlohmann::json& scenario, const char* key, double fallback) {
  if (!scenario.contains(key)) return fallback;
  const auto& v = scenario.at(key);
  if (!v.is_number()) throw std::invalid_argument(std::string("scenario field '") + key + "' must be a number");
  return v.get<double>();
}
}  // namespace

SimulationResult run_analytic_draft_effects(const SimulationRequest& req, int /*threads*/) {
  SimulationResult res;
  res.solver_version = "analytic.draft_effects-1";
  try {
    const DraftInputs defaults;
    std::map<std::string, double> base = {
        {"phi_deg", defaults.phi_deg},         {"delta_deg", defaults.delta_deg},
        {"cohesion_Pa", defaults.cohesion_Pa}, {"adhesion_Pa", defaults.adhesion_Pa},
        {"gamma_kg_m3", defaults.gamma_kg_m3}, {"surcharge_Pa", defaults.surcharge_Pa}};
    for (auto& [name, value] : base) {
      const auto it = req.parameters.find(name);
      if (it != req.parameters.end()) value = it->second;
    }
    SurrogateContext ctx{req.parameters,
                         req.scenario,
                         number(req.scenario, "speed_m_s", defaults.speed_m_s),
                         number(req.scenario, "depth_m", defaults.depth_m),
                         number(req.scenario, "tool_width_m", defaults.width_m),
                         base,
                         0.0};
    for (const auto& effect : registered_effects()) {
      if (!effect_active(req.parameters, effect.name)) continue;  // neutral: the model unchanged
      if (!effect.analytic_surrogate)
        throw std::invalid_argument("effect '" + effect.name + "' has no analytic surrogate in analytic.draft_effects");
      effect.analytic_surrogate(ctx);
    }
    DraftInputs in;
    in.phi_deg = base["phi_deg"];
    in.delta_deg = base["delta_deg"];
    in.cohesion_Pa = base["cohesion_Pa"];
    in.adhesion_Pa = base["adhesion_Pa"];
    in.gamma_kg_m3 = base["gamma_kg_m3"];
    in.surcharge_Pa = base["surcharge_Pa"];
    in.depth_m = ctx.depth_m;
    in.speed_m_s = ctx.speed_m_s;
    in.width_m = ctx.width_m;
    in.rake_deg = number(req.scenario, "rake_deg", defaults.rake_deg);
    const DraftOutputs out = universal_earthmoving_draft(in);
    const double draft = out.draft_N + ctx.extra_draft_N;
    if (!std::isfinite(draft) || !std::isfinite(out.vertical_N))
      throw std::runtime_error("analytic.draft_effects: non-finite draft");
    res.observables["draft_N"] = {draft, 0.0};
    res.observables["vertical_N"] = {out.vertical_N, 0.0};
    res.ok = true;
  } catch (const std::exception& e) {
    res.ok = false;
    res.error = e.what();
  }
  return res;
}

void register_effect_simulators() {
  register_builtin_effects();
  register_simulator("analytic.draft_effects", run_analytic_draft_effects);
}

}  // namespace tilth::calibration
