#pragma once
// The effects registry: candidate physical effects the model may be missing.
//
// An effect is a nested extension of the model: its parameters at their neutral values reproduce
// the model without it, so "effect off" = parameters absent from SimulationRequest::parameters
// (or present at neutral). The solver reads them by the names of data/names.hpp through
// effect_parameter(); the diagnosis perturbs them away from neutral to test whether the data ask
// for the effect.
//
// Adding an effect = one source file that defines `void register_<name>_effect()` calling
// register_effect(...), plus one line in register_builtin_effects() (effects/builtin.cpp).
// Registration is explicit because static initialisers in a static library are dropped by the
// linker. See docs/effects.md, "Adding a fifth effect".
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace tilth::calibration {

// How the diagnosis differentiates the model with respect to one effect parameter at neutral.
enum class StepRule {
  Auto,      // central when neutral is interior to the bounds, one-sided into the box on a bound
  Forward,   // neutral + h only (e.g. a kink at neutral: the clamped damping line)
  Backward,  // neutral − h only
  Central,   // neutral ± h (neutral must be interior)
  // A law that may act on one side of neutral only (tool friction: a smoother tool lets the balls
  // slide along it, a rougher one makes them stick and roll, and the DEM draft does not move):
  // neutral − h first; when the one-step estimate points above neutral, neutral + h as the
  // parameter's second run, and the test then uses that side's difference. Either way the test is
  // one-sided, towards the side measured last (a straight line says nothing about the other).
  BackwardFirst,
};

struct EffectParameter {
  std::string name;         // exactly as NAMES.md: the effect's prefix and the parameter
  std::string unit;         // SI, e.g. "Ns/m"
  double lower = 0.0;       // bounds a refit may explore
  double upper = 1.0;
  double neutral = 0.0;     // the value at which the effect is off
  std::string scale = "linear";  // "linear" or "log" (how an optimiser should move it)
  double fd_step = 0.0;     // finite-difference step in `unit`; 0 → 5% of (upper − lower)
  StepRule step_rule = StepRule::Auto;
  std::string meaning;      // one line for `tilth effects`

  double step() const { return fd_step > 0.0 ? fd_step : 0.05 * (upper - lower); }
  // The rule actually used (Auto resolved against the bounds).
  StepRule resolved_step_rule() const;
};

// Inputs and outputs of an effect's analytic surrogate (see effects/analytic_surrogate.hpp).
struct SurrogateContext {
  const std::map<std::string, double>& request;  // all request parameters, effect ones included
  const nlohmann::json& scenario;                // the experiment's conditions
  double speed_m_s = 0.0;                        // covariates read from the scenario
  double depth_m = 0.0;
  double width_m = 0.0;
  std::map<std::string, double>& base;  // analytic-model parameters; the surrogate may modify them
  double extra_draft_N = 0.0;           // force added to the analytic draft after it is computed
};
// A physically motivated stand-in for the effect on the analytic draft model, for fast tests of
// the statistics only; it is not the DEM implementation.
using AnalyticSurrogate = std::function<void(SurrogateContext&)>;

// The range of each covariate over the points a diagnosis tests: name → {min, max}.
using CovariateRanges = std::map<std::string, std::pair<double, double>>;
// A linear condition on an effect's parameter VALUES, Σ_j a_j·value_j ≥ bound (a in the order of
// Effect::parameters), outside which the effect's law does not act as its straight line says.
struct DomainConstraint {
  std::vector<double> a;
  double bound = 0.0;
  std::string why;  // a phrase for the findings
  // Bounds the evidence only, not the predicted drop and the start (diagnosis/restriction.hpp).
  bool evidence_only = false;
};

struct Effect {
  std::string name;         // e.g. "damping_line"
  std::string description;  // what physics it adds
  std::string citation;     // the published model it follows
  std::vector<EffectParameter> parameters;   // the ones a fit can free
  std::map<std::string, double> constants;   // optional fixed inputs with defaults (never freed)
  std::vector<std::string> covariates;       // covariates it acts along, e.g. {"speed_m_s"}
  AnalyticSurrogate analytic_surrogate;      // optional
  // Optional: where the law acts, beyond the bounds, given the tested covariate ranges; the
  // diagnosis tests only the alternatives inside (diagnosis/restriction.hpp). The neutral values
  // must satisfy it.
  std::function<std::vector<DomainConstraint>(const CovariateRanges&)> domain;
  // The solver's effect part that realises the effect in the DEM (solver/include/tilth/solver/
  // effect_parts.hpp), and which of its parameters each of ours or of our constants sets (ours →
  // the part's). The DEM simulators pass them through by these two fields alone. Empty: the
  // effect has no DEM implementation (analytic surrogate only).
  std::string solver_part;
  std::map<std::string, std::string> solver_parameters;
  // Solver scenario kinds ("soil_bin", "shear_box", "triaxial") the effect acts in, where its part
  // could act in more; empty: wherever the part can act.
  std::vector<std::string> dem_scenarios;

  // True when the effect acts in a DEM scenario of that kind (given its part can).
  bool acts_in_dem(const std::string& scenario_kind) const;

  const EffectParameter& parameter(const std::string& name) const;  // throws if absent
  // The parameters at neutral: merged into a request, they switch the effect off explicitly.
  std::map<std::string, double> neutral_parameters() const;
  nlohmann::json to_json() const;
};

// Validates (names unique across effects, lower < neutral-bounds consistency, finite numbers) and
// adds. Throws std::invalid_argument naming the effect and field on any fault.
void register_effect(Effect effect);
// Registers damping_line, rolling_resistance, capillary, tool_friction (idempotent).
void register_builtin_effects();

const Effect& find_effect(const std::string& name);  // throws std::invalid_argument listing names
bool has_effect(const std::string& name);
std::vector<std::string> effect_names();  // registration order
std::vector<Effect> registered_effects();  // copies, registration order
// The effect that owns parameter `name`, or nullptr.
const Effect* effect_owning(const std::string& parameter_name);

// For simulators: the value of an effect parameter in a request, or its neutral value when absent
// (absent = effect off). Throws std::invalid_argument if no registered effect has that parameter.
double effect_parameter(const std::map<std::string, double>& params, const std::string& name);
// Constants (an effect's fixed values, never fitted): the request's value or the effect's default.
double effect_constant(const std::map<std::string, double>& params, const std::string& effect,
                       const std::string& name);
// True when any of the effect's parameters is present and differs from neutral.
bool effect_active(const std::map<std::string, double>& params, const std::string& effect);

const char* to_string(StepRule rule);

}  // namespace tilth::calibration
