// capillary: Willett et al. (2000) bridge force with Lian et al. (1993) rupture distance.
#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include "helpers.hpp"
#include "tilth/solver/effects/capillary.hpp"

using namespace tilth::solver;

namespace {
CapillaryParams wet(double w) {
  CapillaryParams p;
  p.water = w;
  p.porosity = 0.4;
  p.coordination = 6.0;
  return p;
}
}  // namespace

TEST(Capillary, ForceAtContactIsTwoPiRGammaForEqualSpheres) {
  CapillaryBridge c(wet(0.05));
  const double R = 0.01;
  EXPECT_NEAR(c.force(R, R, 0.0), 2.0 * kPi * R * 0.072, 1e-12);
  EXPECT_NEAR(c.force(R, R, -1e-4), 2.0 * kPi * R * 0.072, 1e-12);  // overlapping: contact value
  // Unequal spheres: the Derjaguin radius 2 R1 R2/(R1+R2).
  EXPECT_NEAR(c.force(0.01, 0.02, 0.0), 2.0 * kPi * (2.0 * 0.01 * 0.02 / 0.03) * 0.072, 1e-12);
}

TEST(Capillary, RuptureDistanceAndVolumeFollowTheStatedLaws) {
  CapillaryBridge c(wet(0.05));
  const double R = 0.01, Vb = 4.0 / 3.0 * kPi * R * R * R;
  const double V = 0.05 * 2.0 * Vb / (0.6 * 6.0);
  EXPECT_NEAR(c.bridge_volume(R, R), V, 1e-18);
  const double s_rup = std::cbrt(V);  // theta = 0
  EXPECT_NEAR(c.rupture_distance(V), s_rup, 1e-15);
  EXPECT_GT(c.force(R, R, 0.999 * s_rup), 0.0);
  EXPECT_EQ(c.force(R, R, 1.001 * s_rup), 0.0);
  // Willett's closed form at half the rupture distance.
  const double s = 0.5 * s_rup, sh = 0.5 * s * std::sqrt(R / V);
  EXPECT_NEAR(c.force(R, R, s), 2.0 * kPi * R * 0.072 / (1.0 + 2.1 * sh + 10.0 * sh * sh), 1e-12);
}

// Two balls, one fixed, the other pulled away at constant slow speed after touching: the force
// it feels follows the law at every gap and vanishes for good beyond rupture; approaching from
// beyond rupture without touching gives no force (hysteresis).
TEST(Capillary, TwoBallPullOffFollowsTheLawAndRuptures) {
  const double R = 0.01;
  System s;
  s.options.gravity = Vec3::Zero();
  s.contact = tilth::solver::testing::linear(1e4, 5e3, 0.5);
  s.balls.add(Vec3(0, 0, 0), R, 2650);
  s.balls.fix_translation(0);
  const double u = 0.01;  // m/s
  s.balls.add(Vec3(2 * R - 1e-5, 0, 0), R, 2650, Vec3(u, 0, 0));
  s.balls.fix_translation(1);  // prescribed motion: its velocity is kept, the force is recorded
  auto& part = static_cast<CapillaryBridge&>(s.add_part(std::make_unique<CapillaryBridge>(wet(0.05))));
  s.prepare();
  const double s_rup = part.rupture_distance(part.bridge_volume(R, R));
  int checked = 0;
  bool ruptured = false;
  while (s.balls.x[s.index_of(1)].x() - 2 * R < 1.5 * s_rup) {
    s.step();
    const std::size_t b = s.index_of(1);
    const double gap = s.balls.x[b].x() - s.balls.x[s.index_of(0)].x() - 2 * R;
    const double fx = s.balls.f[b].x();
    if (gap > 0.0 && gap < 0.98 * s_rup) {
      EXPECT_NEAR(-fx, part.force(R, R, gap), 1e-9 * 2 * kPi * R * 0.072) << "gap " << gap;
      ++checked;
    }
    if (gap > 1.02 * s_rup) {
      EXPECT_EQ(fx, 0.0);
      ruptured = true;
    }
  }
  EXPECT_GT(checked, 100);
  EXPECT_TRUE(ruptured);
  EXPECT_EQ(part.bridges(s), 0u);
  // Approach back to half the rupture distance without touching: no bridge, no force.
  s.balls.v[s.index_of(1)] = Vec3(-u, 0, 0);
  while (s.balls.x[s.index_of(1)].x() - 2 * R > 0.5 * s_rup) s.step();
  EXPECT_EQ(s.balls.f[s.index_of(1)].x(), 0.0);
}

TEST(Capillary, CoarseGrainedBridgeKeepsTheTensileStrengthOfTheRealGrains) {
  // Balls standing for grains of r_g = 0.25 mm: the bridge at contact is α² times the real grains'
  // 2π r_g γ, α = R/r_g, i.e. α × the law at the balls' own R.
  CapillaryParams p = wet(0.05);
  p.grain_radius = 2.5e-4;
  const CapillaryBridge cg(p);
  const CapillaryBridge plain(wet(0.05));
  const double R = 0.02, alpha = R / 2.5e-4;
  EXPECT_NEAR(cg.coarse_grain_factor(R), alpha, 1e-12);
  EXPECT_NEAR(cg.force(R, R, 0.0), alpha * alpha * 2.0 * kPi * 2.5e-4 * 0.072, 1e-12);
  for (double gap : {0.0, 1e-3, 4e-3}) EXPECT_NEAR(cg.force(R, R, gap), alpha * plain.force(R, R, gap), 1e-12) << gap;
  EXPECT_EQ(cg.rupture_distance(cg.bridge_volume(R, R)), plain.rupture_distance(plain.bridge_volume(R, R)));
  // Size independence of the bulk: doubling every length (balls, gaps; the water per ball scales
  // with the ball volume) multiplies the force by 4, so F/(2R)², the tensile stress a bridge
  // carries across its share of a plane, is the same at any coarse-graining.
  for (double gap : {0.0, 2e-3, 5e-3}) EXPECT_NEAR(cg.force(2 * R, 2 * R, 2 * gap) / cg.force(R, R, gap), 4.0, 1e-9) << gap;
  // Balls no bigger than the grains are the grains themselves.
  EXPECT_EQ(cg.coarse_grain_factor(1e-4), 1.0);
  CapillaryParams bad = wet(0.05);
  bad.grain_radius = -1.0;
  EXPECT_THROW(CapillaryBridge{bad}, std::invalid_argument);
}
