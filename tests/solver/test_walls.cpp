// Ball–wall contact: rest on planes and tilted meshes (force = m g, sliding at tan(theta) = mu), and
// no double counting at mesh edges and vertices (the force equals that of the equivalent surface).
#include <gtest/gtest.h>

#include <cmath>

#include "helpers.hpp"

using namespace tilth::solver;
using namespace tilth::solver::testing;

namespace {

const double kR = 0.01, kRho = 2500, kKn = 1e5;

// A square plate of side 2 in the plane z = 0, triangulated as a fan of 8 triangles around its
// centre (so the centre is a vertex shared by 8 triangles and the diagonals are shared edges).
TriangleMesh fan_plate() {
  std::vector<std::array<Vec3, 3>> tris;
  const Vec3 c(0, 0, 0);
  const Vec3 ring[8] = {Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0), Vec3(-1, 1, 0),
                        Vec3(-1, 0, 0), Vec3(-1, -1, 0), Vec3(0, -1, 0), Vec3(1, -1, 0)};
  for (int k = 0; k < 8; ++k) tris.push_back({c, ring[k], ring[(k + 1) % 8]});
  return TriangleMesh::from_soup(tris);
}

Mat3 rot_y(double th) { return Eigen::AngleAxisd(th, Vec3::UnitY()).toRotationMatrix(); }

struct Drop {
  ImpactRecorder rec;
  double peak_force = 0.0;
  Vec3 v_after;
};

// Drops a ball with velocity (0,0,-v) from `start` onto the wall; `gap` gives its distance to the
// surface it should hit. Records the contact duration, overlap and peak wall force.
template <class GapFn>
Drop drop(Wall w, const Vec3& start, double v, GapFn gap) {
  System s;
  s.contact = linear(kKn, 0.5 * kKn, 0.0);
  s.options.gravity.setZero();
  const double m = sphere_mass(kR, kRho);
  s.options.dt = kPi * std::sqrt(m / kKn) / 2000.0;
  s.add_wall(std::move(w));
  s.balls.add(start, kR, kRho, Vec3(0, 0, -v));
  s.prepare();
  Drop d;
  const double tc = kPi * std::sqrt(m / kKn);
  while (s.time() < 4 * tc) {
    s.step();
    d.rec.sample(s.time(), gap(s.balls.x[0]) - kR);
    d.peak_force = std::max(d.peak_force, s.walls[0].force.norm());
  }
  d.v_after = s.balls.v[0];
  return d;
}

void expect_single_contact(const Drop& d, double v) {
  const double m = sphere_mass(kR, kRho);
  EXPECT_NEAR(d.rec.duration() / (kPi * std::sqrt(m / kKn)), 1.0, 0.01);
  EXPECT_NEAR(d.rec.max_overlap / (v * std::sqrt(m / kKn)), 1.0, 0.01);
  EXPECT_NEAR(d.peak_force / (kKn * v * std::sqrt(m / kKn)), 1.0, 0.01);
  EXPECT_NEAR(d.v_after.z() / v, 1.0, 1e-3);
}

}  // namespace

TEST(MeshContact, SharedVertexOfFlatFanCountsOnce) {
  const ContactModel c = linear(kKn, 0.5 * kKn, 0.0);
  // Straight onto the centre vertex (shared by 8 triangles): same as a plane.
  expect_single_contact(drop(Wall::from_mesh("fan", fan_plate(), c), Vec3(0, 0, kR + 1e-4), 0.2,
                             [](const Vec3& x) { return x.z(); }), 0.2);
  // Onto a diagonal edge (shared by 2 triangles).
  expect_single_contact(drop(Wall::from_mesh("fan", fan_plate(), c), Vec3(0.4, 0.4, kR + 1e-4), 0.2,
                             [](const Vec3& x) { return x.z(); }), 0.2);
}

TEST(MeshContact, RidgeEdgeActsLikeACylinderOfZeroRadius) {
  // A roof: two slopes of 30 deg meeting at a ridge along y at z = 0, each slope split into four
  // triangles so the ridge is made of two edges meeting at a ridge vertex (y = 0).
  const double s = std::tan(kPi / 6);
  std::vector<std::array<Vec3, 3>> tris;
  for (double side : {1.0, -1.0})
    for (double y0 : {-1.0, 0.0}) {
      const Vec3 a(0, y0, 0), b(0, y0 + 1, 0), c(side, y0 + 1, -s), d(side, y0, -s);
      tris.push_back({a, b, c});
      tris.push_back({a, c, d});
    }
  const TriangleMesh roof = TriangleMesh::from_soup(tris);
  const ContactModel c = linear(kKn, 0.5 * kKn, 0.0);
  auto to_ridge = [](const Vec3& x) { return std::hypot(x.x(), x.z()); };
  // mid-edge (y = 0.5) and onto the ridge vertex (y = 0, shared by 4 triangles and 2 ridge edges)
  for (double y : {0.5, 0.0}) {
    const Drop d = drop(Wall::from_mesh("roof", roof, c), Vec3(0, y, kR + 1e-4), 0.2, to_ridge);
    expect_single_contact(d, 0.2);
    EXPECT_NEAR(d.v_after.x(), 0.0, 1e-9);
  }
}

TEST(MeshContact, ApexVertexActsLikeASphereOfZeroRadius) {
  // A four-sided pyramid; the ball falls onto its apex.
  const Vec3 apex(0, 0, 0);
  const Vec3 base[4] = {Vec3(1, 1, -1), Vec3(-1, 1, -1), Vec3(-1, -1, -1), Vec3(1, -1, -1)};
  std::vector<std::array<Vec3, 3>> tris;
  for (int k = 0; k < 4; ++k) tris.push_back({apex, base[(k + 1) % 4], base[k]});
  const ContactModel c = linear(kKn, 0.5 * kKn, 0.0);
  expect_single_contact(drop(Wall::from_mesh("pyramid", TriangleMesh::from_soup(tris), c), Vec3(0, 0, kR + 1e-4), 0.2,
                             [](const Vec3& x) { return x.norm(); }),
                        0.2);
}

namespace {
// Settles one ball on a wall tilted by theta about y, rotation locked so it cannot roll; returns
// the wall force after settling and the ball's displacement along the slope over `t_obs`.
struct Rest {
  Vec3 wall_force;
  double travel = 0.0, accel = 0.0;
};
Rest rest_on(bool mesh, double theta, double mu, bool settle) {
  System s;
  s.contact = with_ratio(linear(kKn, 0.5 * kKn, mu), 0.3, 0.3);
  const double m = sphere_mass(kR, kRho);
  s.options.dt = 2e-5;
  const Mat3 R = rot_y(theta);
  if (mesh) {
    Wall w = Wall::from_mesh("slope", fan_plate(), s.contact);
    w.rotation = R;
    s.add_wall(w);
  } else {
    s.add_wall(Wall::plane("slope", Vec3::Zero(), R * Vec3::UnitZ(), s.contact));
  }
  // on the shared centre vertex / a diagonal edge of the fan, just touching
  s.balls.add(R * Vec3(0, 0, kR - m * 9.81 / kKn), kR, kRho);
  s.balls.lock_rotation(0);
  s.prepare();
  if (settle) {
    s.options.local_damping = 0.7;
    s.run(20000);
    s.options.local_damping = 0.0;
  }
  Rest out;
  out.wall_force = s.walls[0].force;
  const Vec3 down_slope = R * Vec3::UnitX();
  const Vec3 x0 = s.balls.x[0];
  const double t_obs = 0.2;
  const double v0 = s.balls.v[0].dot(down_slope);
  s.run(static_cast<std::int64_t>(t_obs / s.dt()));
  out.travel = std::abs((s.balls.x[0] - x0).dot(down_slope));
  out.accel = std::abs(s.balls.v[0].dot(down_slope) - v0) / t_obs;
  (void)m;
  return out;
}
}  // namespace

TEST(WallRest, BallOnPlaneAndTiltedMeshCarriesItsWeight) {
  const double mg = sphere_mass(kR, kRho) * 9.81;
  for (bool mesh : {false, true}) {
    const Rest flat = rest_on(mesh, 0.0, 0.5, true);
    EXPECT_NEAR(flat.wall_force.z() / -mg, 1.0, 1e-6) << "mesh=" << mesh;
    EXPECT_NEAR(flat.wall_force.head<2>().norm(), 0.0, 1e-9 * mg);
    const Rest tilted = rest_on(mesh, 0.3, 0.5, true);  // tan 0.3 = 0.31 < 0.5: holds
    EXPECT_NEAR(tilted.wall_force.z() / -mg, 1.0, 1e-6) << "mesh=" << mesh;
    EXPECT_NEAR(tilted.wall_force.x() / mg, 0.0, 1e-6) << "mesh=" << mesh;
  }
}

TEST(WallRest, SlidingStartsAtTanThetaEqualsMu) {
  const double mu = 0.4, g = 9.81;
  for (bool mesh : {false, true}) {
    const double below = std::atan(0.95 * mu), above = std::atan(1.05 * mu);
    const Rest hold = rest_on(mesh, below, mu, true);
    EXPECT_LT(hold.travel, 1e-6) << "mesh=" << mesh;
    const Rest slide = rest_on(mesh, above, mu, true);
    const double a = g * (std::sin(above) - mu * std::cos(above));
    EXPECT_GT(slide.travel, 0.5 * 0.5 * a * 0.2 * 0.2) << "mesh=" << mesh;
    EXPECT_NEAR(slide.accel / a, 1.0, 0.03) << "mesh=" << mesh;
  }
}
