#pragma once
// Walls: infinite planes and triangle meshes with a prescribed rigid motion (linear and angular
// velocity the caller may change every step, e.g. a servo). Each wall has its own contact material
// and accumulates the force and torque (about `position`) the balls exert on it, every step.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "tilth/solver/contact_model.hpp"
#include "tilth/solver/types.hpp"

namespace tilth::solver {

// A triangle soup welded into an indexed mesh with edge/vertex topology (needed so that a ball
// touching an edge or a vertex shared by several triangles is counted once).
struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  // Topology, filled by build_topology(): triangle k's edges (v0v1, v1v2, v2v0) as edge ids.
  std::vector<std::array<std::uint32_t, 3>> triangle_edges;
  std::vector<std::array<std::uint32_t, 2>> edge_vertices;

  // Merges coincident vertices (within tol, relative to the mesh size) and builds the edge table.
  // Throws std::invalid_argument (naming `where`) for degenerate (zero-area) triangles.
  void build_topology(const std::string& where = "mesh", double rel_tol = 1e-9);
  std::size_t edge_count() const { return edge_vertices.size(); }
  void append(const TriangleMesh& other);
  // Helpers for scenarios and tests.
  static TriangleMesh from_soup(const std::vector<std::array<Vec3, 3>>& tris, const std::string& where = "mesh");
  static TriangleMesh quad(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3);
};

enum class WallKind { Plane, Mesh };

struct Wall {
  std::string name;
  WallKind kind = WallKind::Plane;
  ContactModel material;

  // Rigid motion. World point = position + rotation * body point.
  Vec3 position = Vec3::Zero();
  Mat3 rotation = Mat3::Identity();
  Vec3 velocity = Vec3::Zero();          // prescribed, may change every step
  Vec3 angular_velocity = Vec3::Zero();  // prescribed, about `position`

  // Plane: passes through `position`, balls live on the side of the (body-frame) normal.
  Vec3 normal_body = Vec3::UnitZ();
  // Mesh: body-frame geometry; world vertices are cached each step.
  TriangleMesh mesh;
  std::vector<Vec3> world_vertices;

  // Output of the last force evaluation: force and torque exerted by the balls on the wall.
  Vec3 force = Vec3::Zero();
  Vec3 torque = Vec3::Zero();
  std::size_t contacts = 0;

  Vec3 normal() const { return rotation * normal_body; }
  void update_world_vertices();
  // Velocity of the wall material at world point p.
  Vec3 velocity_at(const Vec3& p) const { return velocity + angular_velocity.cross(p - position); }

  static Wall plane(const std::string& name, const Vec3& point, const Vec3& normal, const ContactModel& material);
  static Wall from_mesh(const std::string& name, TriangleMesh mesh, const ContactModel& material,
                        const Vec3& position = Vec3::Zero());
};

// Which feature of a triangle is closest to a point (Ericson's Voronoi regions).
enum class TriangleFeature : std::uint8_t { Face, Edge0, Edge1, Edge2, Vertex0, Vertex1, Vertex2 };
// Closest point on triangle (a,b,c) to p, and its feature (edge k joins vertex k and k+1).
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, TriangleFeature& feature);

}  // namespace tilth::solver
