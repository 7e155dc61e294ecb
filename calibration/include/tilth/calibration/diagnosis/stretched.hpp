#pragma once
// "Stretched to its limit": a refit (`--add`) whose freed parameter ends on a bound of its range.
//
// A candidate that explains the misfit only by going to the edge of what its range allows is
// suspect: the data ask for more of it than is plausible, which is what a wrong candidate standing
// in for the right one does (a tool friction pushed to its floor to mimic a soil held at the
// wrong porosity). The before/after result says so, and names the diagnosis's significant
// runner-up as the alternative to try; `--add best`, comparing several refits, prefers among
// near-tied ones the refit that does not end on a bound.
#include <cstddef>
#include <string>
#include <vector>

#include "tilth/calibration/diagnosis/diagnosis.hpp"
#include "tilth/calibration/fit/fit_result.hpp"

namespace tilth::calibration {

// Within this share of its range of a bound, a refitted value counts as on it.
inline constexpr double kStretchedTolerance = 1e-6;
// Two refits whose ΔBIC differ by less than this are a near tie (a BIC difference below 2 is "not
// worth more than a bare mention", Kass & Raftery 1995); among near-tied refits, one that does not
// end on a bound is preferred.
inline constexpr double kNearTieBic = 2.0;

struct StretchedParameter {
  std::string name;
  std::string bound;  // "lower" or "upper"
  double value = 0.0, limit = 0.0;
};

// The candidate's parameters (by name) that ended on a bound of [lower, upper] in `refit`.
std::vector<StretchedParameter> stretched_parameters(const std::vector<CandidateParameter>& parameters,
                                                     const FitResult& refit);

// "NAME ended on its lower bound LIMIT: stretched to its limit".
std::string stretched_sentence(const std::vector<StretchedParameter>& s);

// The diagnosis's first significant ranked candidate other than `added`, or nullptr.
const Candidate* significant_runner_up(const Diagnosis& d, const std::string& added);

// The sentence naming `runner_up` as the alternative to a stretched refit of `added`: whether its
// own one-step estimate lies inside its range (it does not need a bound) or breaks one as well,
// and how to refit it.
std::string alternative_sentence(const std::vector<StretchedParameter>& stretched, const Candidate& runner_up);

// Reorders `order` (best first, by delta_bic) so that when the first refit is stretched and a
// later one that is not stretched (and not worse than the baseline) is within kNearTieBic of it,
// that one goes first. Returns the index moved first, or `order.size()` when nothing moved.
std::size_t prefer_unstretched(std::vector<std::size_t>& order, const std::vector<double>& delta_bic,
                               const std::vector<bool>& stretched, const std::vector<bool>& failed);

}  // namespace tilth::calibration
