#pragma once
// Held parameters as diagnosis candidates.
//
// A cause outside the effects registry (the soil's porosity, μ or a bond strength off the value the
// job holds) has no registered effect to land on, and would be attributed to a wrong one. So every
// parameter the job holds fixed AND gives a plausible range ({"value": v, "fixed": true,
// "bounds": [lo, hi]}) is a candidate too, named "held:<parameter>". It is described to the
// diagnosis as an in-memory Effect with one parameter: the held parameter, its neutral value the
// held one, its bounds the stated range. The score test, the restriction to the bounds, the step
// enlargement, the trial steps, the encompassing tests and `--add` then treat it exactly as a
// registered effect, and it joins the same Bonferroni family (every candidate tested).
//
// Not candidates: parameters held as bare numbers ("mu": 0.6: no range stated), tied ones,
// parameters free in any stage of the fit, and parameters of a registered effect (the effect's own
// candidate tests them, at its neutral value).
#include <string>
#include <vector>

#include "tilth/calibration/effects/effect.hpp"
#include "tilth/calibration/fit/fit_result.hpp"
#include "tilth/calibration/fit/job.hpp"

namespace tilth::calibration {

inline constexpr const char* kHeldPrefix = "held:";

// True for a candidate name of the form "held:<parameter>".
bool is_held_candidate(const std::string& name);
// "held:porosity" → "porosity" (the name unchanged when it is not a held candidate's).
std::string held_parameter_name(const std::string& candidate);
// "held parameter porosity, held at 0.3736, range [0.33, 0.42]": the marker the reports show.
std::string held_marker(const std::string& parameter, double value, double lower, double upper);

// The finite-difference step of a held parameter: 5% of its stated range, on the job's scale
// (linear: 0.05 (hi − lo); log: the value times (hi/lo)^0.05 − 1). A twentieth of the range is
// long enough to rise above the rounding of an analytic model and the scatter of a short DEM run,
// and short enough that the difference stays local: the range is what the job calls plausible,
// so the step moves the parameter by a twentieth of its plausible doubt. Central when the value
// is at least a step inside both bounds, one-sided into the range otherwise (StepRule::Auto).
double held_step(const ParameterSpec& spec);

// The held-parameter candidates of a job and its fit, in the job's parameter order.
std::vector<Effect> held_parameter_candidates(const Job& job, const FitResult& fit);

// The candidate a name stands for: a registered effect, or "held:<parameter>" of this job.
// Throws std::invalid_argument naming what is wrong (no such parameter, not held with a range)
// and listing the job's held-parameter candidates.
Effect resolve_candidate(const Job& job, const FitResult& fit, const std::string& name);

// Every candidate a diagnosis of this fit tests by default: the registered effects (registration
// order), then the held parameters.
std::vector<std::string> default_candidate_names(const Job& job, const FitResult& fit);

}  // namespace tilth::calibration
