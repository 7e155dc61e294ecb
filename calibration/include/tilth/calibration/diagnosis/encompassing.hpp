#pragma once
// Candidates measured against each other, after each was tested against the fit alone.
//
// The score test of one candidate says how much of the misfit it could explain beyond re-tuning;
// two candidates can explain the SAME part of it (on soil-bin draft alone, anything that raises
// the low-speed draft), and their ΔBIC order then says little. A conditional test frees one
// candidate's parameters beside the fit's (its Z joins J in the projector) and asks whether the
// other still explains a significant part: the J test for non-nested alternatives (Davidson &
// MacKinnon 1981, Econometrica 49:781), in its score form.
//
//  - promote_encompassing: a significant candidate that explains a significant part beyond the
//    first while the first explains nothing significant beyond it "encompasses" the first (Mizon
//    & Richard 1986) and moves to first. Why it can happen: ΔBIC charges each candidate for the
//    noise of its own sensitivities (score_test.hpp), so a noisier signature can rank below one it
//    explains away. When each explains a significant part beyond the other (the data may lack
//    both), the one whose part beyond the other is the more significant (the smaller conditional
//    p) "outweighs" it and goes first: with it added, the other has the less left to explain.
//    The two conditional tests weigh the same rows and charge each signature's noise alike, so
//    their p-values are comparable where the ΔBIC of noisier and cleaner signatures is not.
//  - compare_with_best: every other significant candidate against the (final) first, both ways,
//    for the findings: indistinguishable (neither beyond the other), a runner-up (nothing beyond
//    the first), or a second missing effect (significant beyond the first).
// The level is the diagnosis's alpha, fixed a priori; the conditional tests are not corrected for
// multiplicity (they only order candidates that already passed Bonferroni).
#include <vector>

#include "tilth/calibration/diagnosis/diagnosis.hpp"

namespace tilth::calibration {

// p-value of `tested`'s score test with `given`'s parameters freed beside the fit's. Z_given's own
// noise (Z_noise) enters as extra residual variance γᵀC_kγ per row (γ its one-step estimate): the
// rows are reweighted. A conditional test that is confounded (ν < threshold: the rest of its
// signature is rounding) counts as p = 1.
double conditional_p_value(const TestedRows& rows, const Candidate& given, const Candidate& tested,
                           const ScoreTestOptions& so);

// The same test with its evidence −ln p, finite where p underflows (LM beyond ~1400), so that
// two very strong candidates are still ordered. Confounded: p = 1, evidence 0.
struct ConditionalTest {
  double p = 1.0;
  double minus_log_p = 0.0;
};
ConditionalTest conditional_test(const TestedRows& rows, const Candidate& given, const Candidate& tested,
                                 const ScoreTestOptions& so);

// Reorders `ranked` (sorted by ΔBIC, significant flags set): while a significant candidate
// encompasses or outweighs the first, it moves to first and records `encompasses` (the effect it
// displaced) and `p_encompassing` {p beyond it, p of it beyond}; p_encompassing[1] < alpha marks
// outweighing. A candidate once displaced never returns, so this ends.
void promote_encompassing(std::vector<Candidate>& ranked, const TestedRows& rows, const ScoreTestOptions& so,
                          double alpha);

// Sets p_beyond_best, p_best_beyond, tested_against_best and indistinguishable_from_best on every
// significant candidate after the first, when the first is significant.
void compare_with_best(std::vector<Candidate>& ranked, const TestedRows& rows, const ScoreTestOptions& so,
                       double alpha);

}  // namespace tilth::calibration
