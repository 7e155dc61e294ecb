// mark_unsettled_orders (trial_step.hpp): which significant runner-ups a refit must still compare
// with the first, on diagnoses built by hand so every number is known.
//
// A trial is one point on each law's curve. A runner-up whose straight line missed what its trial
// reached by more than the gap to the first's trial may still pass the first when refitted (its law
// curves); one whose trial landed on its line cannot go much past it, so the first's lead is settled.
#include <gtest/gtest.h>

#include <cmath>

#include "tilth/calibration/diagnosis/diagnosis.hpp"
#include "tilth/calibration/diagnosis/trial_step.hpp"

using namespace tilth::calibration;

namespace {

constexpr double kBaselineSS = 400.0;

// A significant candidate whose trial ran on every row: predicted drop `predicted`, trial SS `trial_ss`.
Candidate tried(const std::string& name, double predicted, double trial_ss) {
  Candidate c;
  c.effect = name;
  c.status = "ranked";
  c.significant = true;
  c.test.predicted_drop = predicted;
  c.trial.run = true;
  c.trial.weighted_ss = trial_ss;
  c.trial.baseline_ss = kBaselineSS;
  c.trial.predicted_ss = kBaselineSS - predicted;  // the straight line's SS at the trial point
  c.trial.rows_compared = 24;
  return c;
}

Diagnosis with(std::vector<Candidate> cs) {
  Diagnosis d;
  d.options.alpha = 0.01;
  d.candidates = std::move(cs);
  return d;
}

}  // namespace

TEST(UnsettledOrders, ARunnerUpWhoseLineMissedByMoreThanTheGapIsRefittedBesideTheFirst) {
  // First: trial 100. Runner-up: trial 150 (gap 50), realised drop 250 against 150 predicted (miss 100).
  Diagnosis d = with({tried("first", 160.0, 100.0), tried("curving", 150.0, 150.0)});
  EXPECT_DOUBLE_EQ(straight_line_miss(d.candidates[1]), 100.0);
  mark_unsettled_orders(d);
  EXPECT_TRUE(d.candidates[1].order_unsettled);
  EXPECT_EQ(d.refit_to_settle, (std::vector<std::string>{"first", "curving"}));
}

TEST(UnsettledOrders, AStraightRunnerUpLeavesTheFirstSettled) {
  // Runner-up: trial 150 (gap 50), realised drop 250 against 245 predicted (miss 5).
  Diagnosis d = with({tried("first", 160.0, 100.0), tried("straight", 245.0, 150.0)});
  mark_unsettled_orders(d);
  EXPECT_FALSE(d.candidates[1].order_unsettled);
  EXPECT_EQ(d.refit_to_settle, std::vector<std::string>{"first"});
}

TEST(UnsettledOrders, TrialsThatSettleTheOrderSupersedeTheLinearDoubt) {
  // Indistinguishable on the straight line, but the runner-up is straight and its trial far short.
  Candidate runner = tried("straight", 245.0, 150.0);
  runner.tested_against_best = true;
  runner.indistinguishable_from_best = true;
  Diagnosis d = with({tried("first", 160.0, 100.0), runner});
  mark_unsettled_orders(d);
  EXPECT_FALSE(d.candidates[1].order_unsettled);
  EXPECT_EQ(d.refit_to_settle, std::vector<std::string>{"first"});
}

TEST(UnsettledOrders, ARunnerUpWhoseTrialBeatTheFirstsIsAlwaysUnsettled) {
  // The first kept its place on its predicted ΔBIC; the runner-up's run reached lower (gap < 0).
  Diagnosis d = with({tried("first", 300.0, 120.0), tried("lower", 200.0, 110.0)});
  mark_unsettled_orders(d);
  EXPECT_TRUE(d.candidates[1].order_unsettled);
  EXPECT_EQ(d.refit_to_settle.size(), 2u);
}

TEST(UnsettledOrders, WithoutComparableTrialsOnlyTheLinearComparisonsCount) {
  Candidate first = tried("first", 160.0, 100.0);
  Candidate no_trial;  // no budget left for a trial
  no_trial.effect = "no_trial";
  no_trial.status = "ranked";
  no_trial.significant = true;
  no_trial.test.predicted_drop = 150.0;
  Candidate other_rows = tried("other_rows", 150.0, 150.0);  // would be unsettled on equal rows
  other_rows.trial.rows_compared = 20;
  Candidate indistinguishable = no_trial;
  indistinguishable.effect = "indistinguishable";
  indistinguishable.tested_against_best = true;
  indistinguishable.indistinguishable_from_best = true;
  Candidate both_beyond = no_trial;
  both_beyond.effect = "both_beyond";
  both_beyond.tested_against_best = true;
  both_beyond.p_beyond_best = 0.001;  // significant beyond the first (and the first beyond it)
  both_beyond.p_best_beyond = 0.002;
  Candidate weak = tried("not_significant", 150.0, 150.0);
  weak.significant = false;
  Diagnosis d = with({first, no_trial, other_rows, indistinguishable, both_beyond, weak});
  mark_unsettled_orders(d);
  EXPECT_TRUE(std::isnan(straight_line_miss(d.candidates[1]))) << "no trial, no miss";
  EXPECT_FALSE(d.candidates[1].order_unsettled);
  EXPECT_FALSE(d.candidates[2].order_unsettled) << "trials weighed on other rows are not compared";
  EXPECT_FALSE(d.candidates[5].order_unsettled) << "only significant runner-ups are weighed";
  EXPECT_EQ(d.refit_to_settle, (std::vector<std::string>{"first", "indistinguishable", "both_beyond"}));
}

// Beside a significant first, a runner-up short of Bonferroni but at raw p < α is a plausible
// alternative (which effect is missing is a choice, the first's significance the discovery); one at
// raw p ≥ α is not.
TEST(UnsettledOrders, ARunnerUpAtRawPBelowAlphaBesideASignificantFirstIsRefittedToo) {
  Candidate first = tried("first", 160.0, 100.0);
  Candidate plausible = tried("plausible", 40.0, 380.0);
  plausible.significant = false;
  plausible.trial.run = false;
  plausible.test.p_value = 0.004;
  Candidate far = plausible;
  far.effect = "far";
  far.test.p_value = 0.05;
  Diagnosis d = with({first, plausible, far});
  mark_unsettled_orders(d);
  EXPECT_EQ(d.refit_to_settle, (std::vector<std::string>{"first", "plausible"}));
  // Without a significant first there is nothing to choose among.
  Candidate alone = plausible;
  Diagnosis none = with({alone, far});
  mark_unsettled_orders(none);
  EXPECT_TRUE(none.refit_to_settle.empty());
}

TEST(UnsettledOrders, NothingSignificantLeavesNothingToRefit) {
  Candidate c = tried("weak", 10.0, 390.0);
  c.significant = false;
  Diagnosis d = with({c});
  mark_unsettled_orders(d);
  EXPECT_TRUE(d.refit_to_settle.empty());
  Diagnosis empty = with({});
  mark_unsettled_orders(empty);
  EXPECT_TRUE(empty.refit_to_settle.empty());
}
