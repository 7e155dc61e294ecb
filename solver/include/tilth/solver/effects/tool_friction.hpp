#pragma once
// Effect part `tool_friction` (block parameter `mu_ratio`): the ball–tool Coulomb friction is its
// own coefficient, μ_tool = mu_ratio · μ (μ = ball–ball friction). Neutral ratio 1 = the paper's
// set-up (μ 0.6 for ball–ball and ball–tool). It only sets the tool wall's material; the wall
// contact loop is unchanged, so the effect costs nothing.
#include <stdexcept>
#include <string>

#include "tilth/solver/contact_model.hpp"

namespace tilth::solver {

inline double tool_friction_mu(double mu, double ratio) {
  if (!(ratio >= 0.0)) throw std::invalid_argument("tool_friction mu_ratio: must be >= 0 (got " + std::to_string(ratio) + ")");
  return ratio * mu;
}

// The tool's contact material: its own stiffness (the paper's mesh: Kn 1e9, Ks 0.5e9 N/m, limited by
// SystemOptions::wall_stiffness_cap, see docs/solver.md) and μ_tool.
inline ContactModel tool_contact_material(double kn, double ks, double mu, double ratio) {
  ContactModel m;
  m.stiffness = StiffnessMode::Fixed;
  m.kn = kn;
  m.ks = ks;
  m.mu = tool_friction_mu(mu, ratio);
  return m;
}

}  // namespace tilth::solver
