// Measurement spheres on packings with known answers: a simple cubic lattice (porosity 1 − π/6,
// coordination 6), the exact lens volume, and the sliding fraction of a sheared pair.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "tilth/solver/bond.hpp"
#include "tilth/solver/measure.hpp"
#include "tilth/solver/system.hpp"

using namespace tilth::solver;

namespace {

// n^3 balls of radius r on a simple cubic lattice of spacing a = 2r (1 − 1e-6): every neighbour
// pair touches by a hair, so the contact flags are set by the first force evaluation.
System cubic_lattice(int n, double r) {
  System s;
  s.options.gravity = Vec3::Zero();
  s.contact.kn = 1e4;
  s.contact.ks = 1e4;
  s.contact.mu = 0.5;
  const double a = 2.0 * r * (1.0 - 1e-6);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) s.balls.add(Vec3(a * i, a * j, a * k), r, 1000.0);
  s.prepare();
  return s;
}

}  // namespace

TEST(MeasureSphere, LensVolumeMatchesMonteCarloAndLimits) {
  const double R = 1.0, r = 0.4;
  EXPECT_DOUBLE_EQ(sphere_intersection_volume(R, r, 0.3), 4.0 / 3.0 * kPi * r * r * r);
  EXPECT_DOUBLE_EQ(sphere_intersection_volume(R, r, 1.5), 0.0);
  EXPECT_DOUBLE_EQ(sphere_intersection_volume(0.2, r, 0.1), 4.0 / 3.0 * kPi * 0.008);
  // Continuity at both ends of the lens branch.
  EXPECT_NEAR(sphere_intersection_volume(R, r, R - r + 1e-9), 4.0 / 3.0 * kPi * r * r * r, 1e-8);
  EXPECT_NEAR(sphere_intersection_volume(R, r, R + r - 1e-9), 0.0, 1e-12);
  // Monte Carlo inside the ball, d = 1.1 (ball half outside).
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-r, r);
  const Vec3 c(1.1, 0.0, 0.0);
  std::size_t in_ball = 0, in_both = 0;
  for (int k = 0; k < 400000; ++k) {
    const Vec3 p(u(rng), u(rng), u(rng));
    if (p.squaredNorm() > r * r) continue;
    ++in_ball;
    in_both += (c + p).squaredNorm() < R * R;
  }
  const double mc = 4.0 / 3.0 * kPi * r * r * r * static_cast<double>(in_both) / static_cast<double>(in_ball);
  EXPECT_NEAR(sphere_intersection_volume(R, r, 1.1), mc, 0.01 * mc);
}

TEST(MeasureSphere, SimpleCubicLatticePorosityAndCoordination) {
  const double r = 0.01, a = 2.0 * r;
  System s = cubic_lattice(16, r);
  const Vec3 mid = Vec3::Constant(7.5 * a);  // a cell centre, away from the lattice edge
  const double exact = 1.0 - kPi / 6.0;
  // Boundary effects: which balls the sphere cuts, and how deeply, depends on where its surface
  // falls in the lattice; the error oscillates with R inside an envelope that shrinks like
  // (a/R)^2 (measured: 5% at R = 2a, 0.35% at 7a). Check the envelope at a cell centre and at a
  // lattice point...
  const std::vector<Vec3> centres{mid, Vec3::Constant(7.0 * a)};
  for (const Vec3& c : centres) {
    for (double R : {2.0, 3.0, 4.0, 5.0, 6.0, 7.0}) {
      const MeasureResult m = measure(s, MeasureSphere{c, R * a});
      EXPECT_LT(std::abs(m.porosity - exact) / exact, 0.25 / (R * R)) << "R = " << R << " a, porosity " << m.porosity;
      // Every ball whose centre lies inside is an interior lattice ball: exactly 6 contacts.
      EXPECT_DOUBLE_EQ(m.coordination_number, 6.0);
      EXPECT_DOUBLE_EQ(m.sliding_fraction, 0.0);  // at rest: no shear force
    }
  }
  // ... and the average over sphere centres spread uniformly over a unit cell, which is exact for
  // partial volumes (each ball's volume is counted with the right weight), up to sampling noise.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, a);
  double sum = 0.0;
  const int samples = 400;
  for (int k = 0; k < samples; ++k)
    sum += measure(s, MeasureSphere{Vec3::Constant(7.0 * a) + Vec3(u(rng), u(rng), u(rng)), 3.0 * a}).porosity;
  EXPECT_NEAR(sum / samples, exact, 0.003 * exact);
  // A sphere over the whole lattice and beyond: the outer balls have fewer contacts.
  const MeasureResult all = measure(s, MeasureSphere{mid, 20.0 * a});
  const double n = 16.0;
  EXPECT_NEAR(all.coordination_number, 6.0 * (n - 1.0) / n, 1e-12);  // 3 n^2 (n−1) pairs × 2 / n^3
  EXPECT_NEAR(all.solid_volume, n * n * n * 4.0 / 3.0 * kPi * r * r * r, 1e-12);
}

TEST(MeasureSphere, SlidingFractionCountsUnbondedSlidingContactsOnly) {
  // Two overlapping pairs, both dragged sideways until sliding; one of them is bonded.
  System s;
  s.options.gravity = Vec3::Zero();
  s.options.dt = 1e-6;
  s.contact.kn = 1e4;
  s.contact.ks = 1e4;
  s.contact.mu = 0.3;
  const double r = 0.01;
  for (double y : {0.0, 0.1}) {
    s.balls.add(Vec3(0.0, y, 0.0), r, 1000.0);
    s.balls.add(Vec3(2.0 * r - 1e-4, y, 0.0), r, 1000.0);
  }
  for (std::size_t i = 0; i < 4; ++i) {
    s.balls.fix_translation(i);
    s.balls.lock_rotation(i);
  }
  BondModel bm;
  bm.kn = 1e9;
  bm.ks = 1e9;
  bm.sigma_c = bm.tau_c = 1e12;
  auto* bond = static_cast<BondPart*>(&s.add_part(std::make_unique<BondPart>(bm)));
  s.prepare();
  ASSERT_TRUE(bond->install_pair(s, s.index_of(2), s.index_of(3)));
  s.balls.v[s.index_of(1)] = Vec3(0.0, 0.0, 0.1);
  s.balls.v[s.index_of(3)] = Vec3(0.0, 0.0, 0.1);
  // Fn = kn δ = 1 N, so sliding starts at |Fs| = μ Fn = 0.3 N, i.e. 3e-5 m of slip; run 2.2e-4 m.
  s.run(2200);
  const MeasureResult m = measure(s, MeasureSphere{Vec3(r, 0.05, 0.0), 1.0});
  EXPECT_EQ(m.contacts_inside, 2u);
  EXPECT_EQ(m.sliding_contacts, 1u);
  EXPECT_DOUBLE_EQ(m.sliding_fraction, 0.5);
  EXPECT_THROW(measure(s, MeasureSphere{Vec3::Zero(), 0.0}), std::invalid_argument);
}
