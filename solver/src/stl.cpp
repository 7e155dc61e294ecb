#include "tilth/solver/stl.hpp"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace tilth::solver {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error("STL file '" + path + "': " + what);
}

TriangleMesh parse_ascii(const std::string& path, const std::string& text) {
  std::istringstream in(text);
  std::string word;
  std::vector<std::array<Vec3, 3>> tris;
  std::array<Vec3, 3> cur;
  int nv = 0;
  std::size_t facets = 0;
  in >> word;  // "solid"
  while (in >> word) {
    if (word == "vertex") {
      double x, y, z;
      if (!(in >> x >> y >> z)) fail(path, "facet " + std::to_string(facets) + ": vertex needs three numbers");
      if (nv >= 3) fail(path, "facet " + std::to_string(facets) + ": more than three vertices");
      cur[nv++] = Vec3(x, y, z);
    } else if (word == "endfacet") {
      if (nv != 3) fail(path, "facet " + std::to_string(facets) + ": expected 3 vertices, got " + std::to_string(nv));
      tris.push_back(cur);
      nv = 0;
      ++facets;
    } else if (word == "facet" || word == "normal" || word == "outer" || word == "loop" || word == "endloop" ||
               word == "endsolid") {
      if (word == "normal") {
        double x, y, z;
        if (!(in >> x >> y >> z)) fail(path, "facet " + std::to_string(facets) + ": normal needs three numbers");
      }
      if (word == "endsolid") break;
    } else {
      // tolerate the solid name's remaining words only before the first facet
      if (facets != 0 || nv != 0) fail(path, "unexpected token '" + word + "'");
    }
  }
  if (nv != 0) fail(path, "truncated: facet " + std::to_string(facets) + " is incomplete");
  if (tris.empty()) fail(path, "no facets found (not an STL file?)");
  try {
    return TriangleMesh::from_soup(tris, "STL file '" + path + "'");
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
}

TriangleMesh parse_binary(const std::string& path, const std::string& data) {
  if (data.size() < 84) fail(path, "too short for a binary STL (" + std::to_string(data.size()) + " bytes)");
  std::uint32_t n = 0;
  std::memcpy(&n, data.data() + 80, 4);
  const std::size_t need = 84 + static_cast<std::size_t>(n) * 50;
  if (n == 0) fail(path, "binary STL declares 0 triangles");
  if (data.size() < need)
    fail(path, "truncated binary STL: header declares " + std::to_string(n) + " triangles (" + std::to_string(need) +
                   " bytes), file has " + std::to_string(data.size()));
  std::vector<std::array<Vec3, 3>> tris(n);
  for (std::uint32_t k = 0; k < n; ++k) {
    const char* p = data.data() + 84 + static_cast<std::size_t>(k) * 50 + 12;
    for (int v = 0; v < 3; ++v) {
      float c[3];
      std::memcpy(c, p + 12 * v, 12);
      tris[k][v] = Vec3(c[0], c[1], c[2]);
    }
  }
  try {
    return TriangleMesh::from_soup(tris, "STL file '" + path + "'");
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
}

}  // namespace

TriangleMesh load_stl(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) fail(path, "cannot open");
  std::string data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (data.empty()) fail(path, "file is empty");
  // ASCII files start with "solid" and contain "facet"; some binary files also start with "solid",
  // so the size rule of the binary format decides when both could apply.
  bool ascii = data.compare(0, 5, "solid") == 0 && data.find("facet") != std::string::npos;
  if (ascii && data.size() >= 84) {
    std::uint32_t n = 0;
    std::memcpy(&n, data.data() + 80, 4);
    if (84 + static_cast<std::size_t>(n) * 50 == data.size()) ascii = false;
  }
  return ascii ? parse_ascii(path, data) : parse_binary(path, data);
}

void save_stl_ascii(const TriangleMesh& mesh, const std::string& path, const std::string& solid_name) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write STL file '" + path + "'");
  f.precision(17);
  f << "solid " << solid_name << "\n";
  for (const auto& t : mesh.triangles) {
    const Vec3 n = (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]).normalized();
    f << " facet normal " << n.x() << " " << n.y() << " " << n.z() << "\n  outer loop\n";
    for (auto k : t) f << "   vertex " << mesh.vertices[k].x() << " " << mesh.vertices[k].y() << " " << mesh.vertices[k].z() << "\n";
    f << "  endloop\n endfacet\n";
  }
  f << "endsolid " << solid_name << "\n";
  if (!f) throw std::runtime_error("error writing STL file '" + path + "'");
}

}  // namespace tilth::solver
