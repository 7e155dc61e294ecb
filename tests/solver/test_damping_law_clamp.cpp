// damping_line: the clamped line c(v) = max(0, c0 + c1 v) and the dashpot force it puts in a
// ball–ball and a ball–wall contact, against -c v_rel.
#include <gtest/gtest.h>

#include "helpers.hpp"
#include "tilth/solver/effects/damping_line.hpp"

using namespace tilth::solver;

TEST(DampingLine, PaperLineIsClampedAtZeroAbove232) {
  const DampingLine p = DampingLine::paper();
  EXPECT_DOUBLE_EQ(p.at(0.0), 31.5);
  EXPECT_NEAR(p.at(0.8), 31.5 - 13.6 * 0.8, 1e-12);
  EXPECT_NEAR(p.at(2.1), 31.5 - 13.6 * 2.1, 1e-12);
  const double v0 = 31.5 / 13.6;  // 2.316 m/s
  EXPECT_GT(p.at(v0 - 1e-6), 0.0);
  EXPECT_EQ(p.at(v0 + 1e-6), 0.0);
  EXPECT_EQ(p.at(2.32), 0.0);
  EXPECT_EQ(p.at(4.1), 0.0);
  EXPECT_TRUE(p.off_at(2.8));
  EXPECT_FALSE(p.off_at(1.5));
}

TEST(DampingLine, OffMeansNoDashpotInTheLaw) {
  System s;
  apply_damping_line(s, DampingLine::paper(), 3.0, {});
  EXPECT_EQ(s.contact.damping, DampingMode::None);
  apply_damping_line(s, DampingLine::paper(), 1.1, {});
  EXPECT_EQ(s.contact.damping, DampingMode::Absolute);
  EXPECT_NEAR(s.contact.cn, 31.5 - 13.6 * 1.1, 1e-12);
  EXPECT_EQ(s.contact.cn, s.contact.cs);
}

// Two overlapping balls moving apart/along each other: the force of the first evaluation is
// kn delta - c vn (normal) and -ks vt dt - c vt (shear, not sliding).
TEST(DampingLine, ContactForceIsSpringMinusCTimesRelativeVelocity) {
  for (double speed : {0.8, 1.5, 2.5}) {
    System s;
    s.options.gravity = Vec3::Zero();
    s.contact = tilth::solver::testing::linear(1e4, 5e3, 10.0);  // μ large: no sliding
    const double r = 0.01, rho = 2650, delta = 1e-4;
    s.balls.add(Vec3(0, 0, 0), r, rho, Vec3(-0.01, -0.02, 0.0));
    s.balls.add(Vec3(2 * r - delta, 0, 0), r, rho, Vec3(0.01, 0.02, 0.0));
    apply_damping_line(s, DampingLine::paper(), speed, {});
    const double c = DampingLine::paper().at(speed);
    s.prepare();
    const std::size_t b = s.index_of(1);
    const Vec3 F = s.balls.f[b];
    const double vn = 0.02, vt = 0.04;  // relative velocity of b w.r.t. a
    EXPECT_NEAR(F.x(), 1e4 * delta - c * vn, 1e-9) << "speed " << speed;
    EXPECT_NEAR(F.y(), -5e3 * vt * s.dt() - c * vt, 1e-9) << "speed " << speed;
  }
}

TEST(DampingLine, WallContactsOfTheListedWallsAreDampedToo) {
  System s;
  s.options.gravity = Vec3::Zero();
  s.contact = tilth::solver::testing::linear(1e4, 5e3, 0.5);
  const double r = 0.01, delta = 2e-4, vz = -0.05;
  s.balls.add(Vec3(0, 0, r - delta), r, 2650, Vec3(0, 0, vz));
  s.add_wall(Wall::plane("floor", Vec3::Zero(), Vec3::UnitZ(), tilth::solver::testing::linear(1e4, 5e3, 0.5)));
  apply_damping_line(s, DampingLine{31.5, -13.6}, 0.8, {0});
  s.prepare();
  const double c = 31.5 - 13.6 * 0.8;
  EXPECT_NEAR(s.balls.f[0].z(), 1e4 * delta - c * vz, 1e-9);
}
