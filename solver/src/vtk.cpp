#include "tilth/solver/vtk.hpp"

#include <fstream>
#include <stdexcept>

namespace tilth::solver {

namespace {
std::ofstream open_out(const std::string& path) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write VTK file '" + path + "'");
  f.precision(9);
  return f;
}
void vectors(std::ofstream& f, const char* name, const std::vector<Vec3>& v) {
  f << "VECTORS " << name << " double\n";
  for (const auto& x : v) f << x.x() << " " << x.y() << " " << x.z() << "\n";
}
}  // namespace

void write_vtk_balls(const System& s, const std::string& path) {
  auto f = open_out(path);
  const auto& b = s.balls;
  const std::size_t n = b.size();
  f << "# vtk DataFile Version 3.0\ntilth balls t=" << s.time() << "\nASCII\nDATASET POLYDATA\n";
  f << "POINTS " << n << " double\n";
  for (const auto& x : b.x) f << x.x() << " " << x.y() << " " << x.z() << "\n";
  f << "VERTICES " << n << " " << 2 * n << "\n";
  for (std::size_t i = 0; i < n; ++i) f << "1 " << i << "\n";
  f << "POINT_DATA " << n << "\nSCALARS radius double 1\nLOOKUP_TABLE default\n";
  for (double r : b.r) f << r << "\n";
  f << "SCALARS id int 1\nLOOKUP_TABLE default\n";
  for (auto id : b.id) f << id << "\n";
  vectors(f, "velocity", b.v);
  vectors(f, "force", b.f);
  vectors(f, "spin", b.w);
  if (!f) throw std::runtime_error("error writing VTK file '" + path + "'");
}

void write_vtk_walls(const System& s, const std::string& path, double plane_size) {
  std::vector<Vec3> pts;
  std::vector<std::vector<std::size_t>> polys;
  std::vector<int> wall_of;
  Vec3 centre = Vec3::Zero();
  Vec3 lo = s.balls.size() ? s.balls.x[0] : Vec3::Zero(), hi = lo;
  for (const auto& x : s.balls.x) {
    centre += x;
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  if (s.balls.size()) centre /= static_cast<double>(s.balls.size());
  const double size = plane_size > 0.0 ? plane_size : std::max(1e-3, 1.2 * (hi - lo).maxCoeff());
  for (std::size_t w = 0; w < s.walls.size(); ++w) {
    const Wall& wall = s.walls[w];
    if (wall.kind == WallKind::Plane) {
      const Vec3 n = wall.normal();
      const Vec3 c = centre - (centre - wall.position).dot(n) * n;
      const Vec3 u = (std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(n).normalized() * (size / 2);
      const Vec3 v = n.cross(u);
      const std::size_t base = pts.size();
      const Vec3 corners[4] = {c - u - v, c + u - v, c + u + v, c - u + v};
      for (const Vec3& p : corners) pts.push_back(p);
      polys.push_back({base, base + 1, base + 2, base + 3});
      wall_of.push_back(static_cast<int>(w));
    } else {
      const std::size_t base = pts.size();
      for (const auto& p : wall.world_vertices) pts.push_back(p);
      for (const auto& t : wall.mesh.triangles) {
        polys.push_back({base + t[0], base + t[1], base + t[2]});
        wall_of.push_back(static_cast<int>(w));
      }
    }
  }
  auto f = open_out(path);
  f << "# vtk DataFile Version 3.0\ntilth walls t=" << s.time() << "\nASCII\nDATASET POLYDATA\n";
  f << "POINTS " << pts.size() << " double\n";
  for (const auto& p : pts) f << p.x() << " " << p.y() << " " << p.z() << "\n";
  std::size_t total = 0;
  for (const auto& p : polys) total += p.size() + 1;
  f << "POLYGONS " << polys.size() << " " << total << "\n";
  for (const auto& p : polys) {
    f << p.size();
    for (auto k : p) f << " " << k;
    f << "\n";
  }
  f << "CELL_DATA " << polys.size() << "\nSCALARS wall int 1\nLOOKUP_TABLE default\n";
  for (int w : wall_of) f << w << "\n";
  f << "VECTORS wall_force double\n";
  for (int w : wall_of) f << s.walls[w].force.x() << " " << s.walls[w].force.y() << " " << s.walls[w].force.z() << "\n";
  if (!f) throw std::runtime_error("error writing VTK file '" + path + "'");
}

}  // namespace tilth::solver
