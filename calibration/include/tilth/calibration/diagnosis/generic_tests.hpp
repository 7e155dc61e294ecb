#pragma once
// Generic covariate tests (CALIBRATION.md §4): when no registered effect explains a residual, the
// same score test with generic bases of ONE covariate says along what, and in what shape, the
// model fails ("draft_N residual rises with speed_m_s²"), which points to the kind of physics to add.
//
// Per observable, an additive discrepancy δ(x) = γ b(x) in the observable's units, restricted to the
// rows of that observable (whitened like the data, Z_k = b(x_k)/s_k). Bases, each one parameter,
// taken as they are (not centred: a planted v² term is the quadratic basis itself):
//   offset      b = 1                          (the observable is off by a constant)
//   linear      b = x                          (needs ≥ 3 distinct x)
//   quadratic   b = x²                         (needs ≥ 3 distinct x)
//   inverse     b = 1/x                        (needs ≥ 3 distinct x, all x > 0)
//   step        b = [x > median]               (needs ≥ 3 distinct x)
// Each is tested after projection orthogonal to the fitted model's Jacobian (M = I − J J⁺): only
// the part of a shape that re-tuning the fitted parameters cannot mimic counts. Every test has one
// degree of freedom, so the largest LM is the smallest p: the first test in the result is the best
// covariate and shape. All tests share the Bonferroni family of this call.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tilth/calibration/diagnosis/score_test.hpp"
#include "tilth/calibration/diagnosis/tested_rows.hpp"

namespace tilth::calibration {

struct GenericTest {
  std::string observable, covariate, shape;  // covariate "" for offset
  double step_at = 0.0;                      // step: the median split point
  int n_rows = 0;
  ScoreTest test;
  double p_bonferroni = 1.0;
  bool significant = false;  // p_bonferroni < alpha and not confounded
  bool best_for_covariate = false;  // the largest LM among the shapes of this (observable, covariate)
  std::string sentence;      // e.g. "draft_N residual (measured − model) rises with speed_m_s²"
};

// Sorted by p-value (most significant first; confounded shapes last). `M` is the projector of the model being tested
// (the baseline's J, or J augmented with an effect's Z for a conditional test).
std::vector<GenericTest> generic_covariate_tests(const TestedRows& rows, const ResidualProjector& M,
                                                 const ScoreTestOptions& options, double alpha);

// JSON array of the tests, and a markdown table of the best shape per (observable, covariate).
nlohmann::json generic_tests_json(const std::vector<GenericTest>& tests);
std::string generic_tests_table(const std::vector<GenericTest>& tests, std::size_t limit);

}  // namespace tilth::calibration
