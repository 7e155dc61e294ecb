// Ball–wall contacts: planes and triangle meshes. For a mesh, each candidate triangle yields its
// closest point and the feature it lies on (face, edge, vertex); a ball touching an edge or vertex
// shared by several triangles is counted once (see dedupe rules below). The wall's material
// branches are per wall (uniform, well predicted), not per law part.
#include <algorithm>
#include <cmath>

#include "contact_shear.hpp"
#include "tilth/solver/system.hpp"

namespace tilth::solver {

namespace {

enum : std::uint32_t { kFace = 0u << 30, kEdge = 1u << 30, kVertex = 2u << 30, kPlaneFeature = 3u << 30 };
constexpr std::uint32_t kKindMask = 3u << 30;
constexpr std::uint32_t kIdMask = ~kKindMask;

std::uint32_t encode(const TriangleMesh& m, std::size_t tri, TriangleFeature f) {
  const auto& t = m.triangles[tri];
  const auto& e = m.triangle_edges[tri];
  switch (f) {
    case TriangleFeature::Face: return kFace | static_cast<std::uint32_t>(tri);
    case TriangleFeature::Edge0: return kEdge | e[0];
    case TriangleFeature::Edge1: return kEdge | e[1];
    case TriangleFeature::Edge2: return kEdge | e[2];
    case TriangleFeature::Vertex0: return kVertex | t[0];
    case TriangleFeature::Vertex1: return kVertex | t[1];
    case TriangleFeature::Vertex2: return kVertex | t[2];
  }
  return kFace;
}

bool tri_has_edge(const TriangleMesh& m, std::int32_t tri, std::uint32_t edge) {
  const auto& e = m.triangle_edges[static_cast<std::size_t>(tri)];
  return e[0] == edge || e[1] == edge || e[2] == edge;
}
bool tri_has_vertex(const TriangleMesh& m, std::int32_t tri, std::uint32_t v) {
  const auto& t = m.triangles[static_cast<std::size_t>(tri)];
  return t[0] == v || t[1] == v || t[2] == v;
}

}  // namespace

void System::prepare_wall_forces() {
  wall_normal_.resize(walls.size());
  for (std::size_t k = 0; k < walls.size(); ++k) wall_normal_[k] = walls[k].normal();
}

// Runs inside an OpenMP parallel region: thread tid of nt handles a contiguous range of balls.
void System::wall_forces_chunk(int tid, int nt) {
  auto& wc = wall_contacts_;
  if (wc.size() == 0) return;
  const std::size_t n = balls.size();
  const std::vector<Vec3>& wall_normal = wall_normal_;
  const double dt = dt_;
  {
    const std::size_t i0 = n * static_cast<std::size_t>(tid) / static_cast<std::size_t>(nt);
    const std::size_t i1 = n * static_cast<std::size_t>(tid + 1) / static_cast<std::size_t>(nt);
    for (std::size_t i = i0; i < i1; ++i) {
      const std::uint32_t s = wc.start[i], e = wc.start[i + 1];
      if (s == e) continue;
      const Vec3 xi = balls.x[i];
      const double ri = balls.r[i];
      // Geometry of every candidate: overlap (<= 0: not touching), closest point, feature.
      for (std::uint32_t k = s; k < e; ++k) {
        const Wall& wall = walls[wc.wall[k]];
        if (wc.tri[k] < 0) {
          const Vec3& nw = wall_normal[wc.wall[k]];
          const double d = (xi - wall.position).dot(nw);
          wc.overlap[k] = (d > -ri) ? ri - d : 0.0;
          wc.point[k] = xi - d * nw;
          wc.feature[k] = kPlaneFeature;
        } else {
          const auto& t = wall.mesh.triangles[static_cast<std::size_t>(wc.tri[k])];
          const auto& V = wall.world_vertices;
          TriangleFeature f;
          const Vec3 q = closest_point_on_triangle(xi, V[t[0]], V[t[1]], V[t[2]], f);
          const double d2 = (xi - q).squaredNorm();
          wc.overlap[k] = d2 < ri * ri ? ri - std::sqrt(d2) : 0.0;
          wc.point[k] = q;
          wc.feature[k] = encode(wall.mesh, static_cast<std::size_t>(wc.tri[k]), f);
        }
      }
      // No double counting on meshes:
      //  - an edge contact is dropped if a triangle sharing that edge touches with its face, or the
      //    same edge was already reported by an earlier triangle;
      //  - a vertex contact is dropped if a triangle sharing the vertex touches with its face, an
      //    edge ending at the vertex is kept, or the vertex was already reported;
      //  - any two kept contacts with the same closest point (to 1e-9 R) are one.
      for (std::uint32_t k = s; k < e; ++k) {
        if (!(wc.overlap[k] > 0.0) || wc.tri[k] < 0) continue;
        const std::uint32_t kind = wc.feature[k] & kKindMask, fid = wc.feature[k] & kIdMask;
        if (kind != kEdge) continue;
        const TriangleMesh& m = walls[wc.wall[k]].mesh;
        for (std::uint32_t j = s; j < e; ++j) {
          if (j == k || wc.wall[j] != wc.wall[k] || !(wc.overlap[j] > 0.0)) continue;
          const std::uint32_t kj = wc.feature[j] & kKindMask;
          if ((kj == kFace && tri_has_edge(m, wc.tri[j], fid)) || (j < k && wc.feature[j] == wc.feature[k])) {
            wc.overlap[k] = -1.0;
            break;
          }
        }
      }
      for (std::uint32_t k = s; k < e; ++k) {
        if (!(wc.overlap[k] > 0.0) || wc.tri[k] < 0) continue;
        const std::uint32_t kind = wc.feature[k] & kKindMask, fid = wc.feature[k] & kIdMask;
        if (kind != kVertex) continue;
        const TriangleMesh& m = walls[wc.wall[k]].mesh;
        for (std::uint32_t j = s; j < e; ++j) {
          if (j == k || wc.wall[j] != wc.wall[k] || !(wc.overlap[j] > 0.0)) continue;
          const std::uint32_t kj = wc.feature[j] & kKindMask, fj = wc.feature[j] & kIdMask;
          const bool face_there = kj == kFace && tri_has_vertex(m, wc.tri[j], fid);
          const bool edge_there = kj == kEdge && (m.edge_vertices[fj][0] == fid || m.edge_vertices[fj][1] == fid);
          if (face_there || edge_there || (j < k && wc.feature[j] == wc.feature[k])) {
            wc.overlap[k] = -1.0;
            break;
          }
        }
      }
      const double tol2 = 1e-18 * ri * ri;
      for (std::uint32_t k = s; k < e; ++k) {
        if (!(wc.overlap[k] > 0.0) || wc.tri[k] < 0) continue;
        for (std::uint32_t j = s; j < k; ++j)
          if (wc.wall[j] == wc.wall[k] && wc.overlap[j] > 0.0 && (wc.point[j] - wc.point[k]).squaredNorm() <= tol2) {
            wc.overlap[k] = -1.0;
            break;
          }
      }
      // A contact that moves from one triangle to its neighbour keeps its shear history.
      for (std::uint32_t k = s; k < e; ++k) {
        if (!(wc.overlap[k] > 0.0) || wc.touching[k] || wc.tri[k] < 0) continue;
        for (std::uint32_t j = s; j < e; ++j)
          if (j != k && wc.wall[j] == wc.wall[k] && wc.touching[j] && !(wc.overlap[j] > 0.0)) {
            wc.fs[k] = wc.fs[j];
            wc.touching[k] = 1;
            wc.fs[j].setZero();
            wc.touching[j] = 0;
            break;
          }
      }
      // Forces.
      const Vec3 vi = balls.v[i], wi = balls.w[i];
      Vec3 F_sum = Vec3::Zero(), T_sum = Vec3::Zero();
      for (std::uint32_t k = s; k < e; ++k) {
        if (!(wc.overlap[k] > 0.0)) {
          if (wc.touching[k]) {
            wc.fs[k].setZero();
            wc.touching[k] = 0;
          }
          wc.force[k].setZero();
          continue;
        }
        const Wall& wall = walls[wc.wall[k]];
        const ContactModel& cm = wall_material_[wc.wall[k]];
        Vec3 nrm;  // from the wall towards the ball centre
        if (wc.tri[k] < 0) {
          nrm = wall_normal[wc.wall[k]];
        } else {
          const Vec3 dv = xi - wc.point[k];
          const double dn = dv.norm();
          if (dn > 1e-12 * ri) {
            nrm = dv / dn;
          } else {
            const auto& t = wall.mesh.triangles[static_cast<std::size_t>(wc.tri[k])];
            const auto& V = wall.world_vertices;
            nrm = (V[t[1]] - V[t[0]]).cross(V[t[2]] - V[t[0]]).normalized();
          }
        }
        const double overlap = wc.overlap[k];
        const double kn = cm.normal_stiffness(ri, 0.0), ks = cm.shear_stiffness(ri, 0.0);
        const Vec3 vrel = vi - ri * wi.cross(nrm) - wall.velocity_at(wc.point[k]);
        const double vn = vrel.dot(nrm);
        const Vec3 vt = vrel - vn * nrm;
        double fn = kn * overlap, cs = 0.0;
        if (cm.damping == DampingMode::Absolute) {
          fn -= cm.cn * vn;
          cs = cm.cs;
        } else if (cm.damping == DampingMode::CriticalRatio) {
          const double mstar = balls.inv_m[i] > 0.0 ? 1.0 / balls.inv_m[i] : balls.m[i];
          fn -= 2.0 * cm.beta_n * std::sqrt(mstar * kn) * vn;
          cs = 2.0 * cm.beta_s * std::sqrt(mstar * ks);
        }
        if (cm.tension_cutoff && fn < 0.0) fn = 0.0;
        Vec3 fs = detail::advance_shear_spring(wc.fs[k], wc.touching[k] != 0, nrm, vt, ks, dt);
        const Vec3 ft = detail::coulomb_limit(fs, cm.mu, fn) ? fs : Vec3(fs - cs * vt);
        wc.fs[k] = fs;
        wc.touching[k] = 1;
        const Vec3 F = fn * nrm + ft;
        wc.force[k] = F;
        F_sum += F;
        T_sum -= ri * nrm.cross(F);
      }
      sink_.add(tid, i, F_sum, T_sum);
    }
  }
}

void System::wall_totals() {
  auto& wc = wall_contacts_;
  // Wall totals in candidate order (deterministic).
  for (std::size_t k = 0; k < wc.size(); ++k) {
    if (!(wc.overlap[k] > 0.0)) continue;
    Wall& wall = walls[wc.wall[k]];
    wall.force -= wc.force[k];
    wall.torque -= (wc.point[k] - wall.position).cross(wc.force[k]);
    ++wall.contacts;
  }
}

}  // namespace tilth::solver
