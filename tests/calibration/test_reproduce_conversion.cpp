// The paper's E_c → Kn, Ks pairs (PHYSICS §1, §7) from the solver's own deformability conversion.
#include <gtest/gtest.h>

#include "tilth/solver/contact_model.hpp"

namespace {

tilth::solver::ContactModel deformability(double E) {
  tilth::solver::ContactModel m;
  m.stiffness = tilth::solver::StiffnessMode::Deformability;
  m.E = E;
  m.kappa = 2.0;
  return m;
}

// R = 0.02 m: the radius at which the paper's pairs follow from E_c (kn = pi R E_c / 2).
constexpr double kR = 0.02;

TEST(Conversion, FinalFittedModulusGivesThePapersKnKs) {
  const auto m = deformability(0.55e6);
  EXPECT_NEAR(m.normal_stiffness(kR, kR), 1.73e4, 0.005 * 1.73e4);
  EXPECT_NEAR(m.shear_stiffness(kR, kR), 8.64e3, 0.005 * 8.64e3);
}

TEST(Conversion, TriaxialModulusGivesThePapersKnKs) {
  const auto m = deformability(1.0e6);
  EXPECT_NEAR(m.normal_stiffness(kR, kR), 3.14e4, 0.005 * 3.14e4);
  EXPECT_NEAR(m.shear_stiffness(kR, kR), 1.57e4, 0.005 * 1.57e4);
  EXPECT_NEAR(tilth::solver::deformability_kn(1.0e6, kR, kR), 3.14e4, 0.005 * 3.14e4);
}

}  // namespace
