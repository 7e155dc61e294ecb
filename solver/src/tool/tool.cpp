// Tool meshes: OBJ reader, file dispatch, validation, poses.
#include "tilth/solver/tool.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "tilth/solver/stl.hpp"

namespace tilth::solver {

TriangleMesh load_obj(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open OBJ file");
  std::vector<Vec3> verts;
  std::vector<std::array<Vec3, 3>> tris;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    std::istringstream ss(line);
    std::string tag;
    if (!(ss >> tag) || tag[0] == '#') continue;
    const std::string at = path + ":" + std::to_string(lineno) + ": ";
    if (tag == "v") {
      double x, y, z;
      if (!(ss >> x >> y >> z)) throw std::runtime_error(at + "vertex needs three numbers");
      verts.emplace_back(x, y, z);
    } else if (tag == "f") {
      std::vector<std::size_t> idx;
      std::string tok;
      while (ss >> tok) {
        const std::string first = tok.substr(0, tok.find('/'));
        long k = 0;
        try {
          std::size_t used = 0;
          k = std::stol(first, &used);
          if (used != first.size()) throw std::invalid_argument("trailing");
        } catch (const std::exception&) {
          throw std::runtime_error(at + "face index '" + tok + "' is not an integer");
        }
        const long nv = static_cast<long>(verts.size());
        const long i = k > 0 ? k - 1 : nv + k;
        if (k == 0 || i < 0 || i >= nv)
          throw std::runtime_error(at + "face index " + std::to_string(k) + " out of range (" + std::to_string(nv) + " vertices so far)");
        idx.push_back(static_cast<std::size_t>(i));
      }
      if (idx.size() < 3) throw std::runtime_error(at + "face needs at least three vertices");
      for (std::size_t j = 1; j + 1 < idx.size(); ++j) tris.push_back({verts[idx[0]], verts[idx[j]], verts[idx[j + 1]]});
    }
  }
  if (tris.empty()) throw std::runtime_error(path + ": OBJ file has no faces");
  try {
    return TriangleMesh::from_soup(tris, path);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
}

TriangleMesh load_mesh_file(const std::string& path) {
  std::string ext = path.size() >= 4 ? path.substr(path.size() - 4) : "";
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".stl") return load_stl(path);
  if (ext == ".obj") return load_obj(path);
  throw std::runtime_error(path + ": tool mesh file must end in .stl or .obj");
}

void validate_tool_mesh(const TriangleMesh& m, const std::string& where) {
  if (m.triangles.empty()) throw std::invalid_argument(where + ": mesh has no triangles");
  Vec3 lo = m.vertices.at(0), hi = lo;
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    const Vec3& v = m.vertices[i];
    if (!v.allFinite()) throw std::invalid_argument(where + ": vertex " + std::to_string(i) + " is not finite");
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double ext = (hi - lo).norm();
  if (!(ext > 0.0)) throw std::invalid_argument(where + ": mesh has zero extent");
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::size_t>> directed;
  for (std::size_t k = 0; k < m.triangles.size(); ++k) {
    const auto& t = m.triangles[k];
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
      throw std::invalid_argument(where + ": triangle " + std::to_string(k) + " is degenerate (repeated vertex)");
    const Vec3 a = m.vertices[t[0]], b = m.vertices[t[1]], c = m.vertices[t[2]];
    if (!((b - a).cross(c - a).norm() > 1e-12 * ext * ext))
      throw std::invalid_argument(where + ": triangle " + std::to_string(k) + " is degenerate (zero area)");
    for (int e = 0; e < 3; ++e) directed[{t[e], t[(e + 1) % 3]}].push_back(k);
  }
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> undirected;
  for (const auto& [edge, tris] : directed) {
    if (tris.size() > 1)
      throw std::invalid_argument(where + ": triangles " + std::to_string(tris[0]) + " and " + std::to_string(tris[1]) +
                                  " share edge (" + std::to_string(edge.first) + ", " + std::to_string(edge.second) +
                                  ") in the same direction (inconsistent orientation)");
    const auto key = std::minmax(edge.first, edge.second);
    if (++undirected[{key.first, key.second}] > 2)
      throw std::invalid_argument(where + ": edge (" + std::to_string(key.first) + ", " + std::to_string(key.second) +
                                  ") is shared by more than two triangles (non-manifold)");
  }
}

Mat3 rotation_from_euler_deg(const Vec3& d) {
  const double f = kPi / 180.0;
  return (Eigen::AngleAxisd(d.z() * f, Vec3::UnitZ()) * Eigen::AngleAxisd(d.y() * f, Vec3::UnitY()) *
          Eigen::AngleAxisd(d.x() * f, Vec3::UnitX()))
      .toRotationMatrix();
}

MeshBounds posed_bounds(const TriangleMesh& mesh, const Vec3& position, const Mat3& rotation) {
  MeshBounds b;
  b.lo = b.hi = position + rotation * mesh.vertices.at(0);
  for (const auto& v : mesh.vertices) {
    const Vec3 w = position + rotation * v;
    b.lo = b.lo.cwiseMin(w);
    b.hi = b.hi.cwiseMax(w);
  }
  return b;
}

}  // namespace tilth::solver
