// rolling_resistance (Ai et al. 2011 type C): a ball rolling on a flat ground decelerates at
// (5/7) mu_r g R*/R; a ball on a slope stays put below tan(theta) = mu_r R*/R and rolls off above
// it with a = (5/7) g (sin(theta) - mu_r (R*/R) cos(theta)).
// The ground is a fixed ball of radius 50 m (so R* = R Rg/(R+Rg) is known exactly) and a slope is
// a tilted gravity.
#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include "helpers.hpp"
#include "tilth/solver/effects/rolling_resistance.hpp"

using namespace tilth::solver;

namespace {

constexpr double kR = 0.01, kRg = 50.0, kRho = 2650.0, kG = 9.81;

struct Rig {
  System s;
  std::size_t ball = 0;
  Rig(double mu_r, double theta, double v0) {
    s.options.gravity = kG * Vec3(std::sin(theta), 0.0, -std::cos(theta));
    s.options.resort_every = 0;
    s.contact = tilth::solver::testing::with_ratio(tilth::solver::testing::linear(2e5, 1e5, 0.9), 0.3, 0.3);
    const double m = tilth::solver::testing::sphere_mass(kR, kRho);
    const double delta = m * kG * std::cos(theta) / 2e5;  // equilibrium overlap
    s.balls.add(Vec3(0, 0, -kRg), kRg, kRho);
    s.balls.fix_translation(0);
    s.balls.lock_rotation(0);
    ball = s.balls.add(Vec3(0, 0, kR - delta), kR, kRho, Vec3(v0, 0, 0));
    s.balls.w[ball] = Vec3(0, v0 / kR, 0);  // rolling without slip
    s.add_part(std::make_unique<RollingResistance>(RollingResistanceParams{mu_r, 0.3}));
    s.prepare();
  }
  double vx() const { return s.balls.v[s.index_of(1)].x(); }
  double x() const { return s.balls.x[s.index_of(1)].x(); }
};

const double kRstar = kR * kRg / (kR + kRg);

}  // namespace

TEST(RollingResistance, RollingBallDeceleratesAtClosedForm) {
  const double mu_r = 0.1, v0 = 0.5;
  Rig rig(mu_r, 0.0, v0);
  const double a = 5.0 / 7.0 * mu_r * kG * kRstar / kR;
  // Let the contact settle into steady rolling, then measure the deceleration over 0.2 s.
  rig.s.run(static_cast<std::int64_t>(0.05 / rig.s.dt()));
  const double t0 = rig.s.time(), v_start = rig.vx();
  rig.s.run(static_cast<std::int64_t>(0.2 / rig.s.dt()));
  const double measured = (v_start - rig.vx()) / (rig.s.time() - t0);
  EXPECT_NEAR(measured, a, 0.02 * a);
  // Without the part the ball keeps rolling (up to the tiny curvature of the ground).
  Rig free(0.0, 0.0, v0);
  free.s.run(static_cast<std::int64_t>(0.25 / free.s.dt()));
  EXPECT_NEAR(free.vx(), v0, 0.01 * v0);
}

TEST(RollingResistance, BallOnSlopeStaysBelowThresholdAndRollsAbove) {
  const double mu_r = 0.15;
  const double tan_c = mu_r * kRstar / kR;
  {
    Rig rig(mu_r, std::atan(0.8 * tan_c), 0.0);
    rig.s.run(static_cast<std::int64_t>(0.5 / rig.s.dt()));
    EXPECT_LT(std::abs(rig.x()), 0.01 * kR) << "ball crept below the threshold";
    EXPECT_LT(std::abs(rig.vx()), 1e-3);
  }
  {
    const double th = std::atan(1.3 * tan_c);
    Rig rig(mu_r, th, 0.0);
    const double a = 5.0 / 7.0 * kG * (std::sin(th) - mu_r * kRstar / kR * std::cos(th));
    rig.s.run(static_cast<std::int64_t>(0.05 / rig.s.dt()));
    const double t0 = rig.s.time(), v0 = rig.vx();
    rig.s.run(static_cast<std::int64_t>(0.2 / rig.s.dt()));
    const double measured = (rig.vx() - v0) / (rig.s.time() - t0);
    EXPECT_NEAR(measured, a, 0.03 * a);
  }
}
