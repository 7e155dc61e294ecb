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
  bool empty() const { return G.rows() == 0; }
  void add(const Eigen::RowVectorXd& g, double bound, std::string reason);
};

// max over {γ : Gγ ≥ h} of 2fᵀγ − γᵀHγ (H symmetric positive semi-definite), by enumerating the
// active sets of at most q constraints: exact, and cheap for the few parameters an effect has.
// Returns the maximiser; `gain` receives the maximum (≥ 0 when γ = 0 is admissible).
Eigen::VectorXd maximise_restricted_gain(const Eigen::MatrixXd& H, const Eigen::VectorXd& f, const Restriction& R,
                                         double& gain);

}  // namespace tilth::calibration
