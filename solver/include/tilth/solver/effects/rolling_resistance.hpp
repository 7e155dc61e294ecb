#pragma once
// Effect part `rolling_resistance` (block parameters `mu_r`, `eta_r`): a rolling-friction torque between touching
// balls, model "type C" (elastic-plastic spring-dashpot) of
//   J. Ai, J.-F. Chen, J. M. Rotter, J. Y. Ooi, "Assessment of rolling resistance models in discrete
//   element simulations", Powder Technology 206 (2011) 269-282, section 2.3.
// Per contact, with relative rolling rotation increment Δθ_r = (ω_b − ω_a)_t Δt (tangential part):
//   spring   M_k ← M_k − k_r Δθ_r,  k_r = 2.25 k_n μ_r² R*²       (Ai et al. eq. 16, after Iwashita & Oda)
//   limit    |M_k| ≤ M_max = μ_r R* F_n  (full mobilisation: the spring slips plastically)
//   dashpot  M_d = −C_r ω_rel,t with C_r = η_r · 2 sqrt(I_r k_r), only while not fully mobilised
//            (Ai's f = 0), I_r = 1/(1/(I_a + m_a R_a²) + 1/(I_b + m_b R_b²)).
// R* = R_a R_b/(R_a + R_b); M is the moment on b (−M on a), rotated with the tangent plane like the
// shear force. Closed forms (tests): a ball rolling freely decelerates at (5/7) μ_r g R*/R; a ball
// on a slope stays put while tan θ ≤ μ_r R*/R.
// Time step: k_r ≤ 2.25 μ_r² k_n R*², for μ_r ≤ 1 and similar balls at most ~0.6 k_n R², which the
// step's rotational estimate (12 k_s R²) and its safety factor 0.5 absorb; it is not added.
#include "tilth/solver/contact_part.hpp"

namespace tilth::solver {

struct RollingResistanceParams {
  double mu_r = 0.0;   // rolling-friction coefficient [-]
  double eta_r = 0.3;  // viscous ratio of the rolling dashpot (Ai et al. use 0.3)
};

class RollingResistance final : public ContactPart {
 public:
  explicit RollingResistance(RollingResistanceParams p);
  std::string name() const override { return "rolling_resistance"; }
  void attach(System& system) override;
  void add_forces(System& system, ForceSink& sink) override;
  const RollingResistanceParams& params() const { return p_; }

 private:
  RollingResistanceParams p_;
  int off_ = 0;
};

}  // namespace tilth::solver
