// The parametric sweep and tool meshes: geometry of the generated sweep (width, 2γ, rake, closed
// and consistently oriented), OBJ loading, and errors for degenerate or inconsistent meshes.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "tilth/solver/sweep.hpp"
#include "tilth/solver/tool.hpp"

using namespace tilth::solver;

namespace {
std::string temp_file(const std::string& name, const std::string& text) {
  const std::string p = ::testing::TempDir() + "/" + name;
  std::ofstream(p) << text;
  return p;
}
double signed_volume(const TriangleMesh& m) {
  double v = 0.0;
  for (const auto& t : m.triangles) v += m.vertices[t[0]].dot(m.vertices[t[1]].cross(m.vertices[t[2]])) / 6.0;
  return v;
}
}  // namespace

TEST(Sweep, GeneratedSweepHasThePapersDimensionsAndIsClosed) {
  SweepParams p;  // 228 mm, 2γ = 70°, β = 25°
  const TriangleMesh m = make_sweep(p);
  EXPECT_NO_THROW(validate_tool_mesh(m, "sweep"));
  // Closed: every edge in exactly two triangles; outward orientation: positive volume.
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
  for (const auto& t : m.triangles)
    for (int e = 0; e < 3; ++e) ++edges[std::minmax(t[e], t[(e + 1) % 3])];
  for (const auto& [e, n] : edges) EXPECT_EQ(n, 2);
  EXPECT_GT(signed_volume(m), 0.0);
  // Lowest point z = 0 at the tip; the lower wing tips at y = ±width/2 (on z = 0).
  double zmin = 1e9, ymax0 = 0.0;
  Vec3 wing_tip = Vec3::Zero();
  for (const auto& v : m.vertices) {
    zmin = std::min(zmin, v.z());
    if (std::abs(v.z()) < 1e-12 && v.y() > ymax0) {
      ymax0 = v.y();
      wing_tip = v;
    }
  }
  EXPECT_NEAR(zmin, 0.0, 1e-12);
  EXPECT_NEAR(ymax0, 0.114, 1e-12);
  // Included angle of the leading edges, 2γ = 70°.
  EXPECT_NEAR(2.0 * std::atan2(wing_tip.y(), -wing_tip.x()) * 180.0 / kPi, 70.0, 1e-9);
  // Rake: the lower surface rises at β = 25° backwards (a vertex at the rear of the centre line).
  bool found = false;
  for (const auto& v : m.vertices)
    if (std::abs(v.y()) < 1e-12 && std::abs(v.x() + p.wing_chord * std::cos(25 * kPi / 180)) < 1e-12 &&
        std::abs(v.z() - p.wing_chord * std::sin(25 * kPi / 180)) < 1e-12)
      found = true;
  EXPECT_TRUE(found);
}

TEST(Sweep, BadParametersNameTheField) {
  SweepParams p;
  p.rake_deg = 95;
  try {
    make_sweep(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("tool.generator.rake_deg"), std::string::npos);
  }
  p = SweepParams{};
  p.width = -1;
  EXPECT_THROW(make_sweep(p), std::invalid_argument);
}

TEST(ToolMesh, ObjLoaderReadsPolygonsAndNegativeIndices) {
  // A unit tetrahedron written with a quad-free mix of forms: v/t/n and a negative index.
  const std::string p = temp_file("tet.obj",
                                  "# tetrahedron\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                                  "f 1 3 2\nf 1/1/1 2/2/2 4/4/4\nf 2 3 4\nf -4 -1 -2\n");
  const TriangleMesh m = load_mesh_file(p);
  EXPECT_EQ(m.triangles.size(), 4u);
  EXPECT_EQ(m.vertices.size(), 4u);
  EXPECT_NO_THROW(validate_tool_mesh(m, "tet"));
  EXPECT_NEAR(std::abs(signed_volume(m)), 1.0 / 6.0, 1e-12);
  // A quad face is fanned into two triangles.
  const TriangleMesh q = load_obj(temp_file("quad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n"));
  EXPECT_EQ(q.triangles.size(), 2u);
}

TEST(ToolMesh, BadMeshesAreRejectedWithTheReason) {
  EXPECT_THROW(load_obj(temp_file("bad_index.obj", "v 0 0 0\nv 1 0 0\nf 1 2 7\n")), std::runtime_error);
  EXPECT_THROW(load_obj(temp_file("degenerate.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n")), std::runtime_error);
  EXPECT_THROW(load_mesh_file(temp_file("tool.ply", "ply\n")), std::runtime_error);
  // Two triangles sharing edge (0,1) in the same direction: inconsistent orientation.
  const TriangleMesh inc = load_obj(temp_file("inconsistent.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nf 1 2 3\nf 1 2 4\n"));
  try {
    validate_tool_mesh(inc, "tool.mesh_file");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("inconsistent orientation"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("tool.mesh_file"), std::string::npos);
  }
  // Three triangles on one edge: non-manifold.
  const TriangleMesh nm = load_obj(temp_file("nonmanifold.obj",
                                             "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n"));
  EXPECT_THROW(validate_tool_mesh(nm, "tool"), std::invalid_argument);
}
