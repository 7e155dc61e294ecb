#include "tilth/calibration/diagnosis/held_parameters.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace tilth::calibration {

namespace {
// The share of the stated range one finite-difference step spans (held_parameters.hpp: why).
constexpr double kHeldStepFraction = 0.05;

bool is_free_in(const FitResult& fit, const std::string& name) {
  return std::find(fit.free_parameters.begin(), fit.free_parameters.end(), name) != fit.free_parameters.end();
}

// Why `spec` is not a held-parameter candidate of this fit; empty when it is one.
std::string why_not_held(const ParameterSpec& spec, const FitResult& fit) {
  if (spec.tie) return "it is tied to " + spec.tie->target;
  if (!spec.fixed || is_free_in(fit, spec.name)) return "it is free in the fit";
  if (!(spec.lower < spec.upper)) return "it is held without a range (give it \"bounds\": [lower, upper])";
  if (const Effect* e = effect_owning(spec.name)) return "it is a parameter of the registered effect " + e->name;
  return {};
}

double held_value(const ParameterSpec& spec, const FitResult& fit) {
  for (const auto& p : fit.parameters)
    if (p.name == spec.name) return p.value;
  return spec.start;
}

Effect held_candidate(const ParameterSpec& spec, const FitResult& fit) {
  const double value = held_value(spec, fit);
  Effect e;
  e.name = kHeldPrefix + spec.name;
  e.description = held_marker(spec.name, value, spec.lower, spec.upper);
  e.citation = fmt::format("the job's stated range (parameters.{}.bounds)", spec.name);
  EffectParameter p;
  p.name = spec.name;
  p.unit = spec.unit;
  p.lower = spec.lower;
  p.upper = spec.upper;
  p.neutral = value;
  p.scale = spec.scale == Scale::log ? "log" : "linear";
  p.fd_step = held_step(spec);
  p.step_rule = StepRule::Auto;
  p.meaning = "held at " + fmt::format("{:.6g}", value);
  e.parameters = {p};
  return e;
}

std::string held_list(const Job& job, const FitResult& fit) {
  std::string s;
  for (const auto& e : held_parameter_candidates(job, fit)) s += (s.empty() ? "" : ", ") + e.name;
  return s.empty() ? std::string("none") : s;
}
}  // namespace

bool is_held_candidate(const std::string& name) { return name.rfind(kHeldPrefix, 0) == 0; }

std::string held_parameter_name(const std::string& candidate) {
  return is_held_candidate(candidate) ? candidate.substr(std::string(kHeldPrefix).size()) : candidate;
}

std::string held_marker(const std::string& parameter, double value, double lower, double upper) {
  return fmt::format("held parameter {}, held at {:.4g}, range [{:.4g}, {:.4g}]", parameter, value, lower, upper);
}

double held_step(const ParameterSpec& spec) {
  if (spec.scale == Scale::log && spec.lower > 0.0)
    return std::abs(spec.start) * (std::pow(spec.upper / spec.lower, kHeldStepFraction) - 1.0);
  return kHeldStepFraction * (spec.upper - spec.lower);
}

std::vector<Effect> held_parameter_candidates(const Job& job, const FitResult& fit) {
  register_builtin_effects();
  std::vector<Effect> out;
  for (const auto& spec : job.parameters.specs())
    if (why_not_held(spec, fit).empty()) out.push_back(held_candidate(spec, fit));
  return out;
}

Effect resolve_candidate(const Job& job, const FitResult& fit, const std::string& name) {
  register_builtin_effects();
  if (!is_held_candidate(name)) return find_effect(name);  // unknown → std::invalid_argument
  const std::string parameter = held_parameter_name(name);
  // The job file and field, as every input error names them.
  const std::string at = fmt::format("{}{}parameters.{}", job.path, job.path.empty() ? "" : ": ", parameter);
  if (!job.parameters.has(parameter))
    throw std::invalid_argument(fmt::format("{}: '{}' names no parameter of the job; its held-parameter candidates: {}",
                                            at, name, held_list(job, fit)));
  const ParameterSpec& spec = job.parameters.spec(parameter);
  const std::string why = why_not_held(spec, fit);
  if (!why.empty())
    throw std::invalid_argument(fmt::format("{}: '{}' is not a held-parameter candidate: {}; the job's held-parameter "
                                            "candidates: {}",
                                            at, name, why, held_list(job, fit)));
  return held_candidate(spec, fit);
}

std::vector<std::string> default_candidate_names(const Job& job, const FitResult& fit) {
  std::vector<std::string> names = effect_names();
  for (const auto& e : held_parameter_candidates(job, fit)) names.push_back(e.name);
  return names;
}

}  // namespace tilth::calibration
