// PHYSICS §5 (Chung & Ooi 2011 tests, closed forms of a linear spring).
#include <gtest/gtest.h>

#include <cmath>

#include "helpers.hpp"

using namespace tilth::solver;
using namespace tilth::solver::testing;

namespace {

// Test 1: two equal spheres, R = 10 mm, +-10 m/s, head on.
struct BallBall {
  double R = 0.01, rho = 2500.0, v = 10.0, kn = 1e6;
  ImpactRecorder rec;
  System s;
  double m() const { return sphere_mass(R, rho); }
  double mstar() const { return 0.5 * m(); }
  void run(ContactModel c) {
    s.contact = c;
    s.options.gravity.setZero();
    const double tc = kPi * std::sqrt(mstar() / kn);
    s.options.dt = tc / 2000.0;
    s.balls.add(Vec3(-R - 1e-4, 0, 0), R, rho, Vec3(v, 0, 0));
    s.balls.add(Vec3(R + 1e-4, 0, 0), R, rho, Vec3(-v, 0, 0));
    s.prepare();
    const std::size_t a = s.index_of(0), b = s.index_of(1);
    while (s.time() < 3 * tc) {
      s.step();
      rec.sample(s.time(), (s.balls.x[b] - s.balls.x[a]).norm() - 2 * R);
    }
  }
};

}  // namespace

TEST(Impact, BallBallContactTimeAndOverlap) {
  BallBall t;
  t.run(linear(t.kn, 0.5 * t.kn, 0.0));
  const double tc = kPi * std::sqrt(t.mstar() / t.kn);
  const double dmax = 2 * t.v * std::sqrt(t.mstar() / t.kn);
  EXPECT_NEAR(t.rec.duration() / tc, 1.0, 0.01);
  EXPECT_NEAR(t.rec.max_overlap / dmax, 1.0, 0.01);
  // No damping: restitution 1, and momentum conserved.
  const std::size_t a = t.s.index_of(0), b = t.s.index_of(1);
  EXPECT_NEAR(t.s.balls.v[b].x() / t.v, 1.0, 1e-3);
  EXPECT_NEAR(t.s.balls.v[a].x() / -t.v, 1.0, 1e-3);
}

TEST(Impact, MomentumConservedInObliqueFrictionalDampedCollision) {
  System s;
  s.contact = with_ratio(linear(1e5, 5e4, 0.5), 0.3, 0.3);
  s.options.gravity.setZero();
  s.options.dt = 1e-6;
  s.balls.add(Vec3(0, 0, 0), 0.01, 2500, Vec3(1.0, 0.3, 0));
  s.balls.add(Vec3(0.0205, 0.008, 0.002), 0.013, 2000, Vec3(-1.5, 0, 0.2));
  s.balls.w[0] = Vec3(0, 0, 30);
  s.prepare();
  const Vec3 p0 = s.balls.m[0] * s.balls.v[0] + s.balls.m[1] * s.balls.v[1];
  bool touched = false;
  for (int k = 0; k < 20000; ++k) {
    s.step();
    touched = touched || s.touching_pairs() > 0;
  }
  ASSERT_TRUE(touched);
  const Vec3 p1 = s.balls.m[0] * s.balls.v[0] + s.balls.m[1] * s.balls.v[1];
  EXPECT_LT((p1 - p0).norm(), 1e-13 * p0.norm());
}

namespace {
// Test 2/3: sphere on a rigid plane, R = 0.1 m, 0.2 m/s.
struct BallPlane {
  double R = 0.1, rho = 2500.0, v = 0.2, kn = 1e5;
  ImpactRecorder rec;
  double vz_after = 0.0;
  double m() const { return sphere_mass(R, rho); }
  void run(ContactModel c, bool mesh) {
    System s;
    s.contact = c;
    s.options.gravity.setZero();
    const double tc = kPi * std::sqrt(m() / kn);
    s.options.dt = tc / 2000.0;
    if (mesh)
      s.add_wall(Wall::from_mesh("floor", TriangleMesh::quad(Vec3(-1, -1, 0), Vec3(1, -1, 0), Vec3(1, 1, 0), Vec3(-1, 1, 0)), c));
    else
      s.add_wall(Wall::plane("floor", Vec3::Zero(), Vec3::UnitZ(), c));
    s.balls.add(Vec3(0.3, 0.2, R + 1e-4), R, rho, Vec3(0, 0, -v));
    s.prepare();
    while (s.time() < 3 * tc) {
      s.step();
      rec.sample(s.time(), s.balls.x[0].z() - R);
    }
    vz_after = s.balls.v[0].z();
  }
};
}  // namespace

TEST(Impact, BallPlaneContactTimeAndOverlap) {
  for (bool mesh : {false, true}) {
    BallPlane t;
    t.run(linear(t.kn, 0.5 * t.kn, 0.3), mesh);
    const double tc = kPi * std::sqrt(t.m() / t.kn);
    EXPECT_NEAR(t.rec.duration() / tc, 1.0, 0.01) << "mesh=" << mesh;
    EXPECT_NEAR(t.rec.max_overlap / (t.v * std::sqrt(t.m() / t.kn)), 1.0, 0.01) << "mesh=" << mesh;
    EXPECT_NEAR(t.vz_after / t.v, 1.0, 1e-3);
  }
}

TEST(Impact, RestitutionFromDampingRatio) {
  for (double e : {0.2, 0.4, 0.6, 0.8, 1.0}) {
    const double beta = damping_ratio_for_restitution(e);
    BallPlane t;
    t.run(with_ratio(linear(t.kn, 0.5 * t.kn, 0.0), beta, 0.0), false);
    EXPECT_NEAR(t.vz_after / t.v, e, 0.01 * e) << "target e=" << e;
    // contact time of a damped spring: pi / (w0 sqrt(1 - beta^2))
    const double tc = kPi / (std::sqrt(t.kn / t.m()) * std::sqrt(1 - beta * beta));
    EXPECT_NEAR(t.rec.duration() / tc, 1.0, 0.01) << "target e=" << e;
  }
  for (double e : {0.2, 0.6}) {  // ball-ball with m* = m/2
    BallBall t;
    t.run(with_ratio(linear(t.kn, 0.5 * t.kn, 0.0), damping_ratio_for_restitution(e), 0.0));
    const std::size_t b = t.s.index_of(1);
    EXPECT_NEAR(t.s.balls.v[b].x() / t.v, e, 0.01 * e) << "ball-ball e=" << e;
  }
}

TEST(Impact, ObliqueGrossSliding) {
  // Test 4: |v| = 3.9 m/s, R = 2.5 mm, mu = 0.092, e = 0.98.
  const double R = 0.0025, rho = 2500, V = 3.9, mu = 0.092, kn = 1e5;
  for (double theta_deg : {40.0, 55.0, 70.0}) {
    const double th = theta_deg * kPi / 180.0;
    ASSERT_GE(std::tan(th), 3.5 * mu * (1 + 0.98));
    System s;
    const ContactModel c = with_ratio(linear(kn, 0.5 * kn, mu), damping_ratio_for_restitution(0.98), 0.0);
    s.contact = c;
    s.options.gravity.setZero();
    const double m = sphere_mass(R, rho);
    s.options.dt = kPi * std::sqrt(m / kn) / 2000.0;
    s.add_wall(Wall::plane("floor", Vec3::Zero(), Vec3::UnitZ(), c));
    const double vn = V * std::cos(th), vt = V * std::sin(th);
    s.balls.add(Vec3(0, 0, R + 1e-6), R, rho, Vec3(vt, 0, -vn));
    s.prepare();
    for (int k = 0; k < 8000; ++k) s.step();
    ASSERT_GT(s.balls.v[0].z(), 0.0);
    const double e = s.balls.v[0].z() / vn;
    EXPECT_NEAR(e, 0.98, 0.01);
    const double et = s.balls.v[0].x() / vt;
    EXPECT_NEAR(et / (1 - mu * (1 + e) / std::tan(th)), 1.0, 0.02) << theta_deg;
    // rebound spin about +y for motion in +x (the rolling sense), magnitude 2.5 mu (1+e) vn / R
    const double w = s.balls.w[0].y();
    EXPECT_NEAR(w / (2.5 * mu * (1 + e) * vn / R), 1.0, 0.02) << theta_deg;
  }
}
