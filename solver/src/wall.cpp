#include "tilth/solver/wall.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <tuple>

namespace tilth::solver {

void TriangleMesh::build_topology(const std::string& where, double rel_tol) {
  if (vertices.empty() || triangles.empty()) throw std::invalid_argument(where + ": mesh has no triangles");
  Vec3 lo = vertices[0], hi = vertices[0];
  for (const auto& v : vertices) {
    if (!v.allFinite()) throw std::invalid_argument(where + ": vertex coordinate is not finite");
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double size = std::max((hi - lo).norm(), 1e-300);
  const double tol = rel_tol * size;
  // Weld: vertices whose quantised coordinates agree are one vertex (STL repeats exact copies).
  std::map<std::tuple<long long, long long, long long>, std::uint32_t> seen;
  std::vector<std::uint32_t> remap(vertices.size());
  std::vector<Vec3> welded;
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const Vec3 q = (vertices[i] - lo) / tol;
    auto key = std::make_tuple(std::llround(q.x()), std::llround(q.y()), std::llround(q.z()));
    auto [it, fresh] = seen.emplace(key, static_cast<std::uint32_t>(welded.size()));
    if (fresh) welded.push_back(vertices[i]);
    remap[i] = it->second;
  }
  vertices.swap(welded);
  for (auto& t : triangles)
    for (auto& k : t) {
      if (k >= remap.size()) throw std::invalid_argument(where + ": triangle refers to a missing vertex");
      k = remap[k];
    }
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> edges;
  triangle_edges.assign(triangles.size(), {0, 0, 0});
  edge_vertices.clear();
  for (std::size_t k = 0; k < triangles.size(); ++k) {
    const auto& t = triangles[k];
    const Vec3 nrm = (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]);
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || nrm.norm() <= 1e-12 * size * size)
      throw std::invalid_argument(where + ": triangle " + std::to_string(k) + " is degenerate (zero area)");
    for (int e = 0; e < 3; ++e) {
      std::uint32_t u = t[e], w = t[(e + 1) % 3];
      auto key = std::minmax(u, w);
      auto [it, fresh] = edges.emplace(std::make_pair(key.first, key.second),
                                       static_cast<std::uint32_t>(edge_vertices.size()));
      if (fresh) edge_vertices.push_back({key.first, key.second});
      triangle_edges[k][e] = it->second;
    }
  }
}

void TriangleMesh::append(const TriangleMesh& other) {
  const auto base = static_cast<std::uint32_t>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  for (auto t : other.triangles) triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  triangle_edges.clear();
  edge_vertices.clear();
}

TriangleMesh TriangleMesh::from_soup(const std::vector<std::array<Vec3, 3>>& tris, const std::string& where) {
  TriangleMesh m;
  for (const auto& t : tris) {
    const auto base = static_cast<std::uint32_t>(m.vertices.size());
    m.vertices.insert(m.vertices.end(), t.begin(), t.end());
    m.triangles.push_back({base, base + 1, base + 2});
  }
  m.build_topology(where);
  return m;
}

TriangleMesh TriangleMesh::quad(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3) {
  return from_soup({{p0, p1, p2}, {p0, p2, p3}}, "quad");
}

void Wall::update_world_vertices() {
  world_vertices.resize(mesh.vertices.size());
  for (std::size_t k = 0; k < mesh.vertices.size(); ++k) world_vertices[k] = position + rotation * mesh.vertices[k];
}

Wall Wall::plane(const std::string& name, const Vec3& point, const Vec3& normal, const ContactModel& material) {
  if (!(normal.norm() > 0.0)) throw std::invalid_argument("wall '" + name + "': plane normal must be non-zero");
  Wall w;
  w.name = name;
  w.kind = WallKind::Plane;
  w.material = material;
  w.position = point;
  w.normal_body = normal.normalized();
  return w;
}

Wall Wall::from_mesh(const std::string& name, TriangleMesh mesh, const ContactModel& material, const Vec3& position) {
  Wall w;
  w.name = name;
  w.kind = WallKind::Mesh;
  w.material = material;
  w.position = position;
  if (mesh.triangle_edges.size() != mesh.triangles.size()) mesh.build_topology("wall '" + name + "'");
  w.mesh = std::move(mesh);
  w.update_world_vertices();
  return w;
}

// Ericson, Real-Time Collision Detection, 5.1.5, with the Voronoi region reported.
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, TriangleFeature& feature) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) {
    feature = TriangleFeature::Vertex0;
    return a;
  }
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) {
    feature = TriangleFeature::Vertex1;
    return b;
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    feature = TriangleFeature::Edge0;
    return a + (d1 / (d1 - d3)) * ab;
  }
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) {
    feature = TriangleFeature::Vertex2;
    return c;
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    feature = TriangleFeature::Edge2;  // edge c-a
    return a + (d2 / (d2 - d6)) * ac;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    feature = TriangleFeature::Edge1;
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  }
  const double denom = 1.0 / (va + vb + vc);
  feature = TriangleFeature::Face;
  return a + ab * (vb * denom) + ac * (vc * denom);
}

}  // namespace tilth::solver
