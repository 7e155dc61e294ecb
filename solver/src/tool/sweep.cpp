// The parametric cultivator sweep (see sweep.hpp for the geometry).
#include "tilth/solver/sweep.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "tilth/solver/tool.hpp"

namespace tilth::solver {

namespace {

void require(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw std::invalid_argument("tool.generator." + field + ": " + what);
}

// Appends quad (a,b,c,d) as two triangles whose normal points away from `inside`.
void add_quad(std::vector<std::array<Vec3, 3>>& tris, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d,
              const Vec3& inside) {
  const Vec3 n = (b - a).cross(c - a) + (c - a).cross(d - a);
  const Vec3 mid = 0.25 * (a + b + c + d);
  if (n.dot(mid - inside) >= 0.0) {
    tris.push_back({a, b, c});
    tris.push_back({a, c, d});
  } else {
    tris.push_back({a, c, b});
    tris.push_back({a, d, c});
  }
}

}  // namespace

double sweep_length_x(const SweepParams& p) {
  const double beta = p.rake_deg * kPi / 180.0;
  const double gamma = 0.5 * p.cutting_angle_deg * kPi / 180.0;
  const double lx = 0.5 * p.width / std::tan(gamma);
  const double rear = p.wing_chord * std::cos(beta);
  return std::max(lx + rear, rear + 0.5 * p.shank_thickness);
}

TriangleMesh make_sweep(const SweepParams& p) {
  require(p.width > 0.0, "width", "must be > 0 m");
  require(p.cutting_angle_deg > 0.0 && p.cutting_angle_deg < 180.0, "cutting_angle_deg", "must be in (0, 180)");
  require(p.rake_deg > 0.0 && p.rake_deg < 90.0, "rake_deg", "must be in (0, 90)");
  require(p.wing_chord > 0.0, "wing_chord", "must be > 0 m");
  require(p.wing_thickness > 0.0 && p.wing_thickness < p.wing_chord, "wing_thickness", "must be in (0, wing_chord)");
  require(p.shank_width > 0.0 && p.shank_width < p.width, "shank_width", "must be in (0, width)");
  require(p.shank_thickness > 0.0, "shank_thickness", "must be > 0 m");
  const double beta = p.rake_deg * kPi / 180.0;
  const double gamma = 0.5 * p.cutting_angle_deg * kPi / 180.0;
  const double hw = 0.5 * p.width, lx = hw / std::tan(gamma);
  const Vec3 u = p.wing_chord * Vec3(-std::cos(beta), 0.0, std::sin(beta));
  require(p.shank_top > u.z() + p.wing_thickness, "shank_top", "must be above the wings' rear edge plus thickness");
  const double t = p.wing_thickness;

  std::vector<std::array<Vec3, 3>> tris;
  // Plate normals of the two wings (upwards) and the upper centre offset lying on both offset planes.
  const Vec3 np = Vec3(hw * std::sin(beta), lx * std::sin(beta), hw * std::cos(beta)).normalized();
  const Vec3 nm(np.x(), -np.y(), np.z());
  const Vec3 pc = t * (np + nm) / (1.0 + np.dot(nm));
  const Vec3 C0 = Vec3::Zero(), C1 = u, C0u = C0 + pc, C1u = C1 + pc;
  for (int s : {+1, -1}) {
    const Vec3 n = s > 0 ? np : nm;
    const Vec3 A0(-lx, s * hw, 0.0), A1 = A0 + u, A0u = A0 + t * n, A1u = A1 + t * n;
    const Vec3 inside = (C0 + C1 + A0 + A1 + C0u + C1u + A0u + A1u) / 8.0;
    add_quad(tris, C0, A0, A1, C1, inside);      // lower (working) surface
    add_quad(tris, C0u, C1u, A1u, A0u, inside);  // upper surface
    add_quad(tris, C0, C0u, A0u, A0, inside);    // leading edge face
    add_quad(tris, C1, A1, A1u, C1u, inside);    // rear edge face
    add_quad(tris, A0, A0u, A1u, A1, inside);    // wing-tip face
  }
  // Shank: a box centred on the wings' rear centre, up to shank_top.
  const double xs = u.x(), ys = 0.5 * p.shank_width, xt = 0.5 * p.shank_thickness;
  const double z0 = 0.5 * u.z(), z1 = p.shank_top;
  const Vec3 lo(xs - xt, -ys, z0), hi(xs + xt, ys, z1);
  const Vec3 mid = 0.5 * (lo + hi);
  auto P = [&](int i, int j, int k) { return Vec3(i ? hi.x() : lo.x(), j ? hi.y() : lo.y(), k ? hi.z() : lo.z()); };
  add_quad(tris, P(0, 0, 0), P(1, 0, 0), P(1, 1, 0), P(0, 1, 0), mid);
  add_quad(tris, P(0, 0, 1), P(1, 0, 1), P(1, 1, 1), P(0, 1, 1), mid);
  add_quad(tris, P(0, 0, 0), P(1, 0, 0), P(1, 0, 1), P(0, 0, 1), mid);
  add_quad(tris, P(0, 1, 0), P(1, 1, 0), P(1, 1, 1), P(0, 1, 1), mid);
  add_quad(tris, P(0, 0, 0), P(0, 1, 0), P(0, 1, 1), P(0, 0, 1), mid);
  add_quad(tris, P(1, 0, 0), P(1, 1, 0), P(1, 1, 1), P(1, 0, 1), mid);
  TriangleMesh m = TriangleMesh::from_soup(tris, "sweep tool");
  validate_tool_mesh(m, "tool.generator (sweep)");
  return m;
}

}  // namespace tilth::solver
