// tool_friction: a ball sliding on the tool mesh (rotation locked, so it keeps sliding) decelerates
// at mu_tool g with mu_tool = tool_mu_ratio * mu, independent of the ball–ball mu.
#include <cmath>

#include <gtest/gtest.h>

#include "helpers.hpp"
#include "tilth/solver/effects/tool_friction.hpp"

using namespace tilth::solver;

namespace {
double deceleration(double mu, double ratio) {
  System s;
  s.contact = tilth::solver::testing::linear(1e4, 5e3, mu);
  const double R = 0.01, g = 9.81;
  const ContactModel tool = tool_contact_material(1e9, 0.5e9, mu, ratio);
  // A flat square of tool mesh (two triangles) and a ball resting on it, sliding along +x.
  TriangleMesh plate = TriangleMesh::quad(Vec3(-1, -1, 0), Vec3(1, -1, 0), Vec3(1, 1, 0), Vec3(-1, 1, 0));
  plate.build_topology("plate");
  s.add_wall(Wall::from_mesh("tool", plate, tool));
  const double m = tilth::solver::testing::sphere_mass(R, 2650);
  s.balls.add(Vec3(-0.5, 0, R), R, 2650, Vec3(1.0, 0, 0));
  s.balls.lock_rotation(0);
  s.prepare();
  // Static overlap under the (capped) tool stiffness first, then measure.
  const double kn = s.effective_wall_material(0).kn;
  s.balls.x[0].z() = R - m * g / kn;
  s.prepare();
  s.run(static_cast<std::int64_t>(0.01 / s.dt()));
  const double t0 = s.time(), v0 = s.balls.v[0].x();
  s.run(static_cast<std::int64_t>(0.05 / s.dt()));
  return (v0 - s.balls.v[0].x()) / (s.time() - t0);
}
}  // namespace

TEST(ToolFriction, BallSlidingOnToolMeshDeceleratesAtMuToolG) {
  for (double ratio : {0.5, 1.0, 1.5}) {
    const double mu = 0.4;
    EXPECT_NEAR(deceleration(mu, ratio), ratio * mu * 9.81, 0.01 * ratio * mu * 9.81) << "ratio " << ratio;
  }
  EXPECT_DOUBLE_EQ(tool_friction_mu(0.6, 1.0), 0.6);
  EXPECT_THROW(tool_friction_mu(0.6, -1.0), std::invalid_argument);
}
