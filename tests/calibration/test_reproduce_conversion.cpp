// The paper's E_c → Kn, Ks pairs (PHYSICS §1, §7) from the solver's own deformability conversion,
// and the SHA-256 the reproduction plans use to pin their data files (FIPS 180-2 test vectors).
#include <gtest/gtest.h>

#include "tilth/calibration/reproduce/sha256.hpp"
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

TEST(Sha256, KnownVectors) {
  using tilth::calibration::sha256_hex;
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256_hex(std::string(1000000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

}  // namespace
