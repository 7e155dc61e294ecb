#pragma once
// Tools for the soil bin: triangle meshes from a file (STL or Wavefront OBJ) or from the sweep
// generator (sweep.hpp), validated, and placed at a pose.
#include <string>

#include "tilth/solver/types.hpp"
#include "tilth/solver/wall.hpp"

namespace tilth::solver {

// Wavefront OBJ: `v x y z` and `f i j k ...` (also i/t/n forms and negative indices; polygons are
// fanned into triangles). Other records are ignored. Throws std::runtime_error naming the file and
// line for a malformed record or an index out of range.
TriangleMesh load_obj(const std::string& path);
// By extension: .stl (ASCII or binary) or .obj (case-insensitive); anything else is an error.
TriangleMesh load_mesh_file(const std::string& path);

// Checks a tool mesh and throws std::invalid_argument "<where>: ..." for: no triangles, a
// non-finite vertex, a degenerate triangle (area below 1e-12 of the mesh extent squared, or
// repeated vertices), an edge shared by more than two triangles, or two triangles sharing an edge
// in the same direction (inconsistent orientation). Open meshes (plates) are allowed.
void validate_tool_mesh(const TriangleMesh& mesh, const std::string& where);

// Rotation from Euler angles in degrees, applied about x, then y, then z (R = Rz Ry Rx).
Mat3 rotation_from_euler_deg(const Vec3& xyz_deg);

// Lowest z and the bounding box of a mesh's vertices after pose (position + rotation * v).
struct MeshBounds {
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
};
MeshBounds posed_bounds(const TriangleMesh& mesh, const Vec3& position, const Mat3& rotation);

}  // namespace tilth::solver
