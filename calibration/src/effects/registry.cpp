#include <algorithm>
#include <cmath>
#include <deque>
#include <mutex>
#include <set>
#include <stdexcept>

#include "tilth/calibration/effects/effect.hpp"

#include "tilth/calibration/data/names.hpp"
#include "tilth/solver/effect_parts.hpp"

namespace tilth::calibration {

namespace {
struct EffectRegistry {
  std::mutex mutex;
  std::deque<Effect> effects;  // deque: references stay valid as effects are added
};
EffectRegistry& effect_registry() {
  static EffectRegistry r;
  return r;
}

// The solver part exists, every mapped name is one of ours and one of the part's, and a fit's
// bounds lie inside the values the part's law is valid for.
void validate_solver_part(const Effect& e, const std::string& where) {
  if (e.solver_part.empty()) {
    if (!e.solver_parameters.empty()) throw std::invalid_argument(where + ": solver_parameters without a solver_part");
    return;
  }
  const solver::EffectPartType* part = solver::find_effect_part(e.solver_part);
  if (!part) throw std::invalid_argument(where + ": solver_part: no solver effect part '" + e.solver_part + "'");
  if (e.solver_parameters.empty()) throw std::invalid_argument(where + ": solver_parameters: expected at least one");
  for (const auto& [ours, theirs] : e.solver_parameters) {
    const auto p = std::find_if(e.parameters.begin(), e.parameters.end(), [&](const auto& q) { return q.name == ours; });
    if (p == e.parameters.end() && !e.constants.count(ours))
      throw std::invalid_argument(where + ": solver_parameters: '" + ours + "' is neither a parameter nor a constant");
    const auto t = std::find_if(part->parameters.begin(), part->parameters.end(), [&](const auto& q) { return q.name == theirs; });
    if (t == part->parameters.end())
      throw std::invalid_argument(where + ": solver_parameters: part '" + part->name + "' has no parameter '" + theirs + "'");
    if (p != e.parameters.end() && (p->lower < t->lower || p->upper > t->upper))
      throw std::invalid_argument(where + ": parameter '" + ours + "': bounds leave the solver part's [" + std::to_string(t->lower) +
                                  ", " + std::to_string(t->upper) + "]");
  }
  for (const auto& kind : e.dem_scenarios)
    if (!part->can_act_in(kind))
      throw std::invalid_argument(where + ": dem_scenarios: part '" + part->name + "' cannot act in '" + kind + "'");
}

void validate(const Effect& e) {
  const std::string where = "effect '" + e.name + "'";
  if (e.name.empty()) throw std::invalid_argument("effect registration: name is empty");
  // `tilth diagnose DIR --add best` means the diagnosis's choice, never an effect of that name.
  if (e.name == "best") throw std::invalid_argument("effect registration: 'best' is reserved (--add best)");
  if (e.parameters.empty()) throw std::invalid_argument(where + ": parameters: expected at least one");
  if (e.citation.empty()) throw std::invalid_argument(where + ": citation: expected the published model it follows");
  validate_solver_part(e, where);
  std::set<std::string> seen;
  for (const auto& p : e.parameters) {
    const std::string pw = where + ": parameter '" + p.name + "'";
    if (p.name.empty()) throw std::invalid_argument(where + ": a parameter has an empty name");
    if (!seen.insert(p.name).second) throw std::invalid_argument(pw + ": listed twice");
    if (!std::isfinite(p.lower) || !std::isfinite(p.upper) || !std::isfinite(p.neutral))
      throw std::invalid_argument(pw + ": bounds and neutral must be finite");
    if (!(p.lower < p.upper)) throw std::invalid_argument(pw + ": expected lower < upper");
    if (p.neutral < p.lower || p.neutral > p.upper)
      throw std::invalid_argument(pw + ": neutral value must lie within [lower, upper]");
    if (p.scale != "linear" && p.scale != "log")
      throw std::invalid_argument(pw + ": scale must be \"linear\" or \"log\", got \"" + p.scale + "\"");
    if (p.scale == "log" && !(p.lower > 0.0)) throw std::invalid_argument(pw + ": log scale needs lower > 0");
    if (!(p.step() > 0.0) || p.step() > p.upper - p.lower)
      throw std::invalid_argument(pw + ": fd_step must be > 0 and smaller than the bound range");
    const bool on_lower = p.neutral == p.lower, on_upper = p.neutral == p.upper;
    if (p.step_rule == StepRule::Central && (on_lower || on_upper))
      throw std::invalid_argument(pw + ": a central step needs the neutral value inside the bounds");
    if (p.step_rule == StepRule::Forward && p.neutral + p.step() > p.upper)
      throw std::invalid_argument(pw + ": forward step leaves the bounds");
    if (p.step_rule == StepRule::Backward && p.neutral - p.step() < p.lower)
      throw std::invalid_argument(pw + ": backward step leaves the bounds");
    if (p.step_rule == StepRule::BackwardFirst && (p.neutral - p.step() < p.lower || p.neutral + p.step() > p.upper))
      throw std::invalid_argument(pw + ": a backward-first step needs neutral ± fd_step inside the bounds");
  }
}
}  // namespace

bool Effect::acts_in_dem(const std::string& scenario_kind) const {
  return dem_scenarios.empty() || std::find(dem_scenarios.begin(), dem_scenarios.end(), scenario_kind) != dem_scenarios.end();
}

StepRule EffectParameter::resolved_step_rule() const {
  if (step_rule != StepRule::Auto) return step_rule;
  if (neutral - step() < lower) return StepRule::Forward;   // neutral on (or near) the lower bound
  if (neutral + step() > upper) return StepRule::Backward;  // neutral on (or near) the upper bound
  return StepRule::Central;
}

const char* to_string(StepRule rule) {
  switch (rule) {
    case StepRule::Auto: return "auto";
    case StepRule::Forward: return "forward";
    case StepRule::Backward: return "backward";
    case StepRule::Central: return "central";
    case StepRule::BackwardFirst: return "backward-first";
  }
  return "auto";
}

const EffectParameter& Effect::parameter(const std::string& pname) const {
  for (const auto& p : parameters)
    if (p.name == pname) return p;
  throw std::invalid_argument("effect '" + name + "' has no parameter '" + pname + "'");
}

std::map<std::string, double> Effect::neutral_parameters() const {
  std::map<std::string, double> m;
  for (const auto& p : parameters) m[p.name] = p.neutral;
  return m;
}

nlohmann::json Effect::to_json() const {
  nlohmann::json j;
  j["name"] = name;
  j["description"] = description;
  j["citation"] = citation;
  j["covariates"] = covariates;
  j["parameters"] = nlohmann::json::array();
  for (const auto& p : parameters)
    j["parameters"].push_back({{"name", p.name},
                               {"unit", p.unit},
                               {"lower", p.lower},
                               {"upper", p.upper},
                               {"neutral", p.neutral},
                               {"scale", p.scale},
                               {"fd_step", p.step()},
                               {"step_rule", to_string(p.resolved_step_rule())},
                               {"meaning", p.meaning}});
  j["constants"] = constants;
  j["analytic_surrogate"] = static_cast<bool>(analytic_surrogate);
  if (!solver_part.empty()) {
    nlohmann::json part = {{"name", solver_part}, {"parameters", solver_parameters}};
    if (const auto* t = solver::find_effect_part(solver_part)) {
      nlohmann::json acts = nlohmann::json::array();
      for (const auto& k : t->acts_in)
        if (acts_in_dem(k)) acts.push_back(k);
      part["scenarios"] = acts;
    }
    j["solver_part"] = part;
  }
  return j;
}

void register_effect(Effect effect) {
  validate(effect);
  auto& reg = effect_registry();
  std::lock_guard lock(reg.mutex);
  for (const auto& e : reg.effects) {
    if (e.name == effect.name) throw std::invalid_argument("effect '" + effect.name + "' is already registered");
    for (const auto& p : e.parameters)
      for (const auto& q : effect.parameters)
        if (p.name == q.name)
          throw std::invalid_argument("effect '" + effect.name + "': parameter '" + q.name +
                                      "' already belongs to effect '" + e.name + "'");
  }
  // Jobs and data sets are checked against the project's names: declare the new parameters.
  for (const auto& p : effect.parameters)
    if (!is_known(NameKind::parameter, p.name)) register_parameter_name(p.name, p.unit);
  for (const auto& [name, value] : effect.constants)
    if (!is_known(NameKind::parameter, name)) register_parameter_name(name, "-");
  reg.effects.push_back(std::move(effect));
}

bool has_effect(const std::string& name) {
  auto& reg = effect_registry();
  std::lock_guard lock(reg.mutex);
  for (const auto& e : reg.effects)
    if (e.name == name) return true;
  return false;
}

const Effect& find_effect(const std::string& name) {
  auto& reg = effect_registry();
  std::lock_guard lock(reg.mutex);
  std::string names;
  for (const auto& e : reg.effects) {
    if (e.name == name) return e;
    names += (names.empty() ? "" : ", ") + e.name;
  }
  throw std::invalid_argument("unknown effect '" + name + "'; registered effects: " +
                              (names.empty() ? "(none)" : names));
}

std::vector<std::string> effect_names() {
  auto& reg = effect_registry();
  std::lock_guard lock(reg.mutex);
  std::vector<std::string> v;
  for (const auto& e : reg.effects) v.push_back(e.name);
  return v;
}

std::vector<Effect> registered_effects() {
  auto& reg = effect_registry();
  std::lock_guard lock(reg.mutex);
  return {reg.effects.begin(), reg.effects.end()};
}

const Effect* effect_owning(const std::string& parameter_name) {
  auto& reg = effect_registry();
  std::lock_guard lock(reg.mutex);
  for (const auto& e : reg.effects)
    for (const auto& p : e.parameters)
      if (p.name == parameter_name) return &e;
  return nullptr;
}

double effect_parameter(const std::map<std::string, double>& params, const std::string& name) {
  const Effect* e = effect_owning(name);
  if (!e) throw std::invalid_argument("effect_parameter: no registered effect has a parameter '" + name + "'");
  const auto it = params.find(name);
  return it != params.end() ? it->second : e->parameter(name).neutral;
}

double effect_constant(const std::map<std::string, double>& params, const std::string& effect,
                       const std::string& name) {
  const Effect& e = find_effect(effect);
  const auto c = e.constants.find(name);
  if (c == e.constants.end())
    throw std::invalid_argument("effect '" + effect + "' has no constant '" + name + "'");
  const auto it = params.find(name);
  return it != params.end() ? it->second : c->second;
}

bool effect_active(const std::map<std::string, double>& params, const std::string& effect) {
  const Effect& e = find_effect(effect);
  for (const auto& p : e.parameters) {
    const auto it = params.find(p.name);
    if (it != params.end() && it->second != p.neutral) return true;
  }
  return false;
}

}  // namespace tilth::calibration
