#include "tilth/solver/tool_generator.hpp"

#include <cmath>
#include <stdexcept>

namespace tilth::solver {

TriangleMesh make_blade_tool(const BladeTool& p) {
  if (!(p.width > 0.0)) throw std::invalid_argument("tool.width: must be > 0");
  if (!(p.length > 0.0)) throw std::invalid_argument("tool.length: must be > 0");
  if (!(p.rake_deg > 0.0 && p.rake_deg < 90.0)) throw std::invalid_argument("tool.rake_deg: must be in (0, 90)");
  if (!(p.shank_width > 0.0 && p.shank_width <= p.width)) throw std::invalid_argument("tool.shank_width: must be in (0, width]");
  const double rake = p.rake_deg * kPi / 180.0;
  const double dx = p.length * std::cos(rake), dz = p.length * std::sin(rake);
  if (!(p.shank_top > dz)) throw std::invalid_argument("tool.shank_top: must be above the blade's back edge");
  const double hw = p.width / 2, hs = p.shank_width / 2;
  std::vector<std::array<Vec3, 3>> tris;
  auto quad = [&](const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    tris.push_back({a, b, c});
    tris.push_back({a, c, d});
  };
  quad(Vec3(0, -hw, 0), Vec3(0, hw, 0), Vec3(-dx, hw, dz), Vec3(-dx, -hw, dz));
  quad(Vec3(-dx, -hs, dz), Vec3(-dx, hs, dz), Vec3(-dx, hs, p.shank_top), Vec3(-dx, -hs, p.shank_top));
  return TriangleMesh::from_soup(tris, "blade tool");
}

}  // namespace tilth::solver
