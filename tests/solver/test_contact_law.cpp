// PHYSICS §1: deformability conversion and the parts of the linear law.
#include <gtest/gtest.h>

#include <cmath>

#include "tilth/solver/contact_model.hpp"
#include "tilth/solver/types.hpp"

using namespace tilth::solver;

TEST(Deformability, PaperStiffnessPairs) {
  // The paper's Kn/Ks pairs (section 3.4, abstract): E_c 0.55e6 Pa -> 1.73e4 / 8.64e3 N/m,
  // 1e6 Pa -> 3.14e4 / 1.57e4 N/m, for R = 0.02 m and kappa = 2.
  ContactModel c;
  c.stiffness = StiffnessMode::Deformability;
  c.kappa = 2.0;
  c.E = 0.55e6;
  EXPECT_NEAR(c.normal_stiffness(0.02, 0.02) / 1.73e4, 1.0, 0.005);
  EXPECT_NEAR(c.shear_stiffness(0.02, 0.02) / 8.64e3, 1.0, 0.005);
  c.E = 1.0e6;
  EXPECT_NEAR(c.normal_stiffness(0.02, 0.02) / 3.14e4, 1.0, 0.005);
  EXPECT_NEAR(c.shear_stiffness(0.02, 0.02) / 1.57e4, 1.0, 0.005);
}

TEST(Deformability, UnequalBallsUseSmallerRadiusAndSumLength) {
  // kn = pi min(R1,R2)^2 E / (R1 + R2)
  EXPECT_DOUBLE_EQ(deformability_kn(2e6, 0.01, 0.03), kPi * 0.01 * 0.01 * 2e6 / 0.04);
  // Ball against a rigid wall: L = R.
  EXPECT_DOUBLE_EQ(deformability_kn(2e6, 0.01, 0.0), kPi * 0.01 * 2e6);
}

TEST(Damping, RatioFromRestitutionInvertsTheClosedForm) {
  for (double e : {0.2, 0.4, 0.6, 0.8, 1.0}) {
    const double b = damping_ratio_for_restitution(e);
    EXPECT_NEAR(std::exp(-kPi * b / std::sqrt(1.0 - b * b)), e, 1e-12);
  }
}

TEST(ContactModel, ValidationNamesTheField) {
  ContactModel c;
  c.kn = 1e4;
  c.ks = -1.0;
  try {
    c.validate("contact");
    FAIL() << "negative ks accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("contact.ks"), std::string::npos) << e.what();
  }
  c.ks = 5e3;
  c.kn = 0.0;
  EXPECT_THROW(c.validate("contact"), std::invalid_argument);
}
