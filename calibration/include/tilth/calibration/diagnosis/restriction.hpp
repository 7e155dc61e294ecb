#pragma once
// The admissible region of a candidate's parameters, and the restricted maximum the one-sided
// score test needs (score_test.hpp).
#include <string>
#include <vector>

#include "tilth/calibration/diagnosis/eigen.hpp"

namespace tilth::calibration {

// Where the alternative lives: linear inequalities G γ ≥ h on the candidate's parameters, γ measured
// from neutral. The bounds of the effect (a negative rolling coefficient does not exist), the side
// a one-sided difference measured (its straight line says nothing about the other side), and the
// domain where the effect's law is linear in its parameters (the damping line's clamp) all enter
// here. Empty: every γ is admissible (the classical two-sided test). γ = 0 must be admissible.
struct Restriction {
  Eigen::MatrixXd G;  // constraints × q
  Eigen::VectorXd h;
  std::vector<std::string> why;  // one phrase per row, for the findings
  // Rows that bound the evidence (LM, p) but not the predicted drop and the one-step start: where
  // the straight line is exact is narrower than where the effect acts, and a refit may go beyond
  // it (the damping line crossing zero inside the tested speeds; damping_line.cpp).
  std::vector<bool> evidence_only;
  bool empty() const { return G.rows() == 0; }
  void add(const Eigen::RowVectorXd& g, double bound, std::string reason, bool evidence_only_row = false);
  Restriction without_evidence_only() const;
};

// max over {γ : Gγ ≥ h} of 2fᵀγ − γᵀHγ (H symmetric positive semi-definite), by enumerating the
// active sets of at most q constraints: exact, and cheap for the few parameters an effect has.
// Returns the maximiser; `gain` receives the maximum (≥ 0 when γ = 0 is admissible).
Eigen::VectorXd maximise_restricted_gain(const Eigen::MatrixXd& H, const Eigen::VectorXd& f, const Restriction& R,
                                         double& gain);

// The chi-bar-squared law of the one-sided statistic under "the effect is absent" (Silvapulle &
// Silvapulle 1995; Shapiro 1985): T = Σ_i w_i χ²(i), i = 0..q, the weights set by the tangent cone
// at γ = 0 (the constraints with bound 0: those active at neutral) in the statistic's metric H.
// Exact for q ≤ 2 (q = 1: ½, ½ on one side; q = 2: w₂ = θ/2π, w₁ = ½, w₀ = ½ − θ/2π for a cone of
// angle θ); for q ≥ 3 with active constraints, or a singular H, it returns w_q = 1 (the χ²(q)
// tail, an upper bound: conservative). Without active constraints w_q = 1 exactly.
std::vector<double> chi_bar_weights(const Eigen::MatrixXd& H, const Restriction& R);
// P(T > t) for those weights; 1 at t ≤ 0.
double chi_bar_upper_tail(double t, const std::vector<double>& weights);

}  // namespace tilth::calibration
