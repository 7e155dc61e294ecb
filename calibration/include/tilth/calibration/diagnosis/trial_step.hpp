#pragma once
// Trial steps: each significant candidate's linearised step run once, so that the order of two or
// more significant candidates rests on what the model reaches there, not on the linearisation.
//
// Why: the score test measures each signature at a small step from the neutral value and ranks by
// the drop that a straight line through it predicts. A law that is far from straight over the range
// the data ask for is misjudged. Measured on the capillary-planted DEM data
// (docs/measurements.md, planted DEM diagnoses): the bridge force saturates once a bridge forms, so the
// signature at w = 0.005 is a poor guide to w = 0.01–0.06. The score test predicted a drop of 130 for
// capillary against 206 for rolling resistance and ranked rolling first, but refitted, capillary
// reached weighted SS 21.2 and rolling 47.8 (baseline 277). Run at their one-step starts, the two
// already came out in the refits' order (objective 26.0 against 49.9).
//
// The trial point is the joint linearised step of the augmented model: the effect at its one-step
// estimate γ̂ (clamped into its bounds), the re-tuned parameters at θ̂ + Δθ with Δθ = J⁺(r − Zγ̂), the
// least-squares re-tuning that goes with γ̂ in the score test's own linearisation. There the
// linearisation predicts weighted SS rss − predicted_drop; the run says what the model really
// gives. Its realised ΔBIC is (SS_trial − rss)/σ² + q ln n on the diagnosis's tested rows (σ
// unknown: n ln(SS_trial/rss) + q ln n). The trial also gives a second prediction: its change of the
// tested rows less the re-tuning's linearised share JΔθ is the law's chord from neutral to γ̂, and
// the score test with the signature put through it (secant_prediction_from_change) predicts what a
// refit along that chord reaches (Trial::secant_drop). The significant candidates are ordered among
// themselves by the better of that predicted and the realised ΔBIC (ranking_delta_bic, and why in
// trial_step.cpp); the rest of the ranking is left as it was.
//
// When: only with two or more significant candidates (with one, there is nothing to order), and
// only when each of them has room left in the budget of issue 6: at most 2 evaluations per
// parameter beyond the fit, its sensitivity runs included. The trials are one batch, on the fit's
// own seeds (the same random numbers as the baseline, so SS_trial − rss is a like-for-like change;
// with a run store, `--add` later finds its joint-step start there). A row on which a trial run
// failed (a DEM cut without a steady state) is left out of every trial's SS and the baseline's
// alike, so the trials are still compared like for like on the rows all of them could be weighed
// on; only when no row is left, or the batch fails, does the order stay the score test's. A
// finding names each failed run and, when rows were left out, on how many rows they compared.
#include <string>

#include "tilth/calibration/diagnosis/diagnosis.hpp"
#include "tilth/calibration/executors.hpp"
#include "tilth/calibration/fit/fit_result.hpp"
#include "tilth/calibration/fit/job.hpp"

namespace tilth::calibration {

// θ̂ + Δθ beside the effect's values in `one_step` (the fit's parameters with the effect at its
// start): Δθ = J⁺(r − Zγ̂), each re-tuned parameter clamped into its bounds in `space`. Empty when
// the shapes do not match (nothing to step). J is in the physical units of θ (fit.json's), Z in
// those of γ.
ParameterMap joint_linearised_step(const ParameterMap& one_step, const FitResult& baseline, const TestedRows& rows,
                                   const Candidate& c, const ParameterSpace& space);

// The key the significant candidates are ordered by: with a trial, min(realised ΔBIC, the secant's
// predicted ΔBIC), the straight line's where the secant is not available; without, the straight
// line's predicted ΔBIC.
double ranking_delta_bic(const Candidate& c);

// Runs the trials and reorders the significant candidates of `d` (already sorted and promoted) by
// their realised ΔBIC. Sets Candidate::trial on those run, d.trial_reranked when the first changed,
// and appends its finding to d.trial_findings. Returns the simulations it ran.
std::size_t rank_by_trial_steps(Diagnosis& d, const Job& job, const FitResult& fit, Executor& executor);

// How far a trial's straight line missed what its run reached, |weighted_ss − predicted_ss|, both
// on the rows the trials were compared on (Candidate::Trial). NaN without a trial.
double straight_line_miss(const Candidate& c);

// After the trials and compare_with_best: which significant runner-ups the data do not yet put
// behind the first. One trial is one point on each law's curve, not where a refit of it ends. A
// runner-up whose law is straight (its trial reached what its line predicted) cannot go much past
// its trial, so a first whose trial beat it is settled. One whose line missed its trial by more
// than the gap to the first's may still pass it when refitted: measured on rolling resistance
// planted at μ_r 0.06 over depth and speed (DEM rehearsal, docs/measurements.md), capillary's trial reached weighted SS
// 101.9 and rolling's 157.8 (gap 55.9, rolling's line missed by 106.6); refitted, rolling reached
// 28.6 and capillary 82.7. Sets Candidate::order_unsettled and Diagnosis::refit_to_settle. Trials
// weighed on the same rows supersede the linearisation; a runner-up without one is refitted beside
// the first when compare_with_best found the two indistinguishable, or the runner-up significant
// beyond the first (whether or not the first is beyond it too). A runner-up short of Bonferroni but
// at raw p < α is refitted beside a significant first too (why in trial_step.cpp).
void mark_unsettled_orders(Diagnosis& d);

}  // namespace tilth::calibration
