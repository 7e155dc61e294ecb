// Neighbour search: cell grid + Verlet list with skin, history carried across rebuilds by ball
// ids, periodic spatial re-sort, ball–wall candidate lists.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "tilth/solver/system.hpp"

namespace tilth::solver {

namespace {

struct Grid {
  Vec3 lo;
  double h = 1.0;
  int nx = 1, ny = 1, nz = 1;
  std::vector<std::uint32_t> start, items;  // CSR: balls of cell c
  std::vector<std::uint32_t> cell_id, fill;  // scratch of build()

  int clampi(double v, int n) const {
    const int k = static_cast<int>(std::floor(v));
    return k < 0 ? 0 : (k >= n ? n - 1 : k);
  }
  std::array<int, 3> cell_of(const Vec3& x) const {
    return {clampi((x.x() - lo.x()) / h, nx), clampi((x.y() - lo.y()) / h, ny), clampi((x.z() - lo.z()) / h, nz)};
  }
  std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * ny + static_cast<std::size_t>(j)) * nx + static_cast<std::size_t>(i);
  }

  void build(const std::vector<Vec3>& x, double cell) {
    const std::size_t n = x.size();
    lo = x[0];
    Vec3 hi = x[0];
    for (const auto& p : x) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    h = cell;
    // Cap the cell count (a stray ball far away must not allocate a huge grid).
    const double cap = 8.0 * static_cast<double>(n) + 1000.0;
    for (;;) {
      const Vec3 ext = (hi - lo) / h;
      const double cells = (std::floor(ext.x()) + 1) * (std::floor(ext.y()) + 1) * (std::floor(ext.z()) + 1);
      if (cells <= cap) break;
      h *= 1.5;
    }
    nx = static_cast<int>(std::floor((hi.x() - lo.x()) / h)) + 1;
    ny = static_cast<int>(std::floor((hi.y() - lo.y()) / h)) + 1;
    nz = static_cast<int>(std::floor((hi.z() - lo.z()) / h)) + 1;
    const std::size_t nc = static_cast<std::size_t>(nx) * ny * nz;
    start.assign(nc + 1, 0);
    cell_id.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto c = cell_of(x[i]);
      cell_id[i] = static_cast<std::uint32_t>(index(c[0], c[1], c[2]));
      ++start[cell_id[i] + 1];
    }
    for (std::size_t c = 0; c < nc; ++c) start[c + 1] += start[c];
    items.resize(n);
    fill.assign(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) items[fill[cell_id[i]]++] = static_cast<std::uint32_t>(i);
  }
};

// Old history entries, bucketed by the smaller ball id for O(1) lookup.
struct OldPairs {
  std::vector<std::uint32_t> ida, idb;
  std::vector<Vec3> fs;
  std::vector<double> fn, extra;
  std::vector<std::uint8_t> flags;
  std::vector<std::uint32_t> bucket_start, bucket;  // by min(ida, idb)
  std::vector<std::uint8_t> used;
  void clear() {
    ida.clear();
    idb.clear();
    fs.clear();
    fn.clear();
    extra.clear();
    flags.clear();
  }
};

struct OldWall {
  std::uint32_t id, wall;
  std::int32_t tri;
  Vec3 fs;
};

struct Cand {
  std::uint32_t ball, wall;
  std::int32_t tri;
};

// Everything rebuild() needs besides the System's own state. A moving tool makes a rebuild every few
// dozen steps; fresh buffers of a few MB each time came from new pages (mmap and page faults) and
// took as long as the pair search. One instance per calling thread, so Systems stepped by different
// threads never share it; parallel regions below use it through a reference taken outside them.
struct RebuildScratch {
  Grid sort_grid, grid;
  OldPairs old;
  std::vector<OldWall> old_wall;
  std::vector<Cand> cands;
  std::vector<Vec3> cell_x;         // positions in the grid's cell order (the pair search streams them)
  std::vector<double> cell_r;       // radii in the same order
  std::vector<std::uint32_t> fill;  // CSR fill pointers
};

RebuildScratch& rebuild_scratch() {
  static thread_local RebuildScratch s;
  return s;
}

}  // namespace

void System::rebuild(bool resort) {
  const std::size_t n = balls.size();
  const int stride = pairs_.extra_stride();
  RebuildScratch& scratch = rebuild_scratch();
  // 1. Save live history keyed by ids.
  OldPairs& old = scratch.old;
  old.clear();
  for (std::size_t p = 0; p < pairs_.size(); ++p) {
    if (pairs_.flags[p] == 0) continue;
    old.ida.push_back(balls.id[pairs_.a[p]]);
    old.idb.push_back(balls.id[pairs_.b[p]]);
    old.fs.push_back(pairs_.fs[p]);
    old.fn.push_back(pairs_.fn[p]);
    old.flags.push_back(pairs_.flags[p]);
    old.extra.insert(old.extra.end(), pairs_.extra_of(p), pairs_.extra_of(p) + stride);
  }
  std::vector<OldWall>& old_wall = scratch.old_wall;
  old_wall.clear();
  for (std::size_t k = 0; k < wall_contacts_.size(); ++k)
    if (wall_contacts_.touching[k])
      old_wall.push_back({balls.id[wall_contacts_.ball[k]], wall_contacts_.wall[k], wall_contacts_.tri[k], wall_contacts_.fs[k]});

  double rmax = 0.0;
  for (double r : balls.r) rmax = std::max(rmax, r);
  const double cell = 2.0 * rmax + range_ + skin_;

  // 2. Optional spatial re-sort for cache locality (order of grid cells).
  if (resort) {
    Grid& g = scratch.sort_grid;
    g.build(balls.x, cell);
    balls.permute(g.items);
  }
  rebuild_index();

  // 3. Pairs.
  Grid& grid = scratch.grid;
  grid.build(balls.x, cell);
  std::vector<Vec3>& cx = scratch.cell_x;
  std::vector<double>& cr = scratch.cell_r;
  cx.resize(n);
  cr.resize(n);
  for (std::size_t q = 0; q < n; ++q) {
    cx[q] = balls.x[grid.items[q]];
    cr[q] = balls.r[grid.items[q]];
  }
  // Half stencil: the ball's own cell (partners of higher slot only) and 13 forward cells, so each
  // pair is seen once. One pass: each thread fills its own buffer for a contiguous range of balls;
  // the buffers are concatenated in thread order, which is the serial order.
  static constexpr int kForward[13][3] = {{1, 0, 0},  {-1, 1, 0}, {0, 1, 0},  {1, 1, 0},  {-1, -1, 1},
                                          {0, -1, 1}, {1, -1, 1}, {-1, 0, 1}, {0, 0, 1},  {1, 0, 1},
                                          {-1, 1, 1}, {0, 1, 1},  {1, 1, 1}};
  const double reach = range_ + skin_;
  const int nt = threads();
  if (static_cast<int>(build_buf_.size()) < nt) build_buf_.resize(static_cast<std::size_t>(nt));
#pragma omp parallel num_threads(nt)
  {
    const int tid = omp_get_thread_num();
    const int nth = omp_get_num_threads();
    auto& buf = build_buf_[static_cast<std::size_t>(tid)];
    buf.clear();
    // contiguous range of cells per thread, balls visited in cell order (cache friendly)
    const std::size_t ncell = grid.start.size() - 1;
    const std::size_t c0 = ncell * static_cast<std::size_t>(tid) / static_cast<std::size_t>(nth);
    const std::size_t c1 = ncell * static_cast<std::size_t>(tid + 1) / static_cast<std::size_t>(nth);
    for (std::size_t cc = c0; cc < c1; ++cc) {
      const int kx = static_cast<int>(cc % static_cast<std::size_t>(grid.nx));
      const int ky = static_cast<int>((cc / static_cast<std::size_t>(grid.nx)) % static_cast<std::size_t>(grid.ny));
      const int kz = static_cast<int>(cc / (static_cast<std::size_t>(grid.nx) * static_cast<std::size_t>(grid.ny)));
      for (std::uint32_t q = grid.start[cc]; q < grid.start[cc + 1]; ++q) {
        const std::uint32_t i = grid.items[q];
        const Vec3 xi = cx[q];
        const double ri = cr[q] + reach;
        for (std::uint32_t u = q + 1; u < grid.start[cc + 1]; ++u) {
          const double cut = ri + cr[u];
          if ((cx[u] - xi).squaredNorm() < cut * cut) buf.push_back({i, grid.items[u]});
        }
        for (const auto& o : kForward) {
          const int ax = kx + o[0], ay = ky + o[1], az = kz + o[2];
          if (ax < 0 || ax >= grid.nx || ay < 0 || ay >= grid.ny || az >= grid.nz) continue;
          const std::size_t nc = grid.index(ax, ay, az);
          for (std::uint32_t u = grid.start[nc]; u < grid.start[nc + 1]; ++u) {
            const double cut = ri + cr[u];
            if ((cx[u] - xi).squaredNorm() < cut * cut) buf.push_back({i, grid.items[u]});
          }
        }
      }
    }
  }
  std::size_t np = 0;
  for (int t = 0; t < nt; ++t) np += build_buf_[static_cast<std::size_t>(t)].size();
  pairs_.resize(0);
  pairs_.resize(np);
  {
    std::size_t k = 0;
    for (int t = 0; t < nt; ++t)
      for (const auto& pr : build_buf_[static_cast<std::size_t>(t)]) {
        pairs_.a[k] = pr[0];
        pairs_.b[k] = pr[1];
        ++k;
      }
  }

  // 4. Carry history over, by ids. Bucket the old entries by their smaller id.
  const std::size_t nold = old.ida.size();
  std::uint32_t maxid = 0;
  for (auto id : balls.id) maxid = std::max(maxid, id);
  for (std::size_t e = 0; e < nold; ++e) maxid = std::max(maxid, std::max(old.ida[e], old.idb[e]));
  old.bucket_start.assign(static_cast<std::size_t>(maxid) + 2, 0);
  for (std::size_t e = 0; e < nold; ++e) ++old.bucket_start[std::min(old.ida[e], old.idb[e]) + 1];
  for (std::size_t k = 0; k + 1 < old.bucket_start.size(); ++k) old.bucket_start[k + 1] += old.bucket_start[k];
  old.bucket.resize(nold);
  {
    std::vector<std::uint32_t>& fill = scratch.fill;
    fill.assign(old.bucket_start.begin(), old.bucket_start.end() - 1);
    for (std::size_t e = 0; e < nold; ++e) old.bucket[fill[std::min(old.ida[e], old.idb[e])]++] = static_cast<std::uint32_t>(e);
  }
  old.used.assign(nold, 0);
  const auto& fields = pairs_.fields();
  auto copy_entry = [&](std::size_t p, std::size_t e, bool swapped) {
    pairs_.fs[p] = swapped ? Vec3(-old.fs[e]) : old.fs[e];
    pairs_.fn[p] = old.fn[e];
    pairs_.flags[p] = old.flags[e];
    double* dst = pairs_.extra_of(p);
    const double* src = old.extra.data() + e * static_cast<std::size_t>(stride);
    for (const auto& f : fields)
      for (int k = 0; k < f.width; ++k) dst[f.offset + k] = (swapped && f.odd) ? -src[f.offset + k] : src[f.offset + k];
  };
  if (nold > 0) {
    const std::int64_t npi = static_cast<std::int64_t>(np);
#pragma omp parallel for schedule(static) num_threads(threads())
    for (std::int64_t p = 0; p < npi; ++p) {
      const std::uint32_t ia = balls.id[pairs_.a[p]], ib = balls.id[pairs_.b[p]];
      const std::uint32_t lo = std::min(ia, ib), hi = std::max(ia, ib);
      for (std::uint32_t q = old.bucket_start[lo]; q < old.bucket_start[lo + 1]; ++q) {
        const std::uint32_t e = old.bucket[q];
        if (std::max(old.ida[e], old.idb[e]) != hi) continue;
        copy_entry(static_cast<std::size_t>(p), e, old.ida[e] != ia);
        old.used[e] = 1;
        break;
      }
    }
    // Persistent entries (e.g. bonds) whose balls drifted out of range stay in the list.
    for (std::size_t e = 0; e < nold; ++e) {
      if (old.used[e] || !(old.flags[e] & pair_flag::kPersistent)) continue;
      if (old.ida[e] >= index_of_id_.size() || old.idb[e] >= index_of_id_.size()) continue;
      std::uint32_t sa = index_of_id_[old.ida[e]], sb = index_of_id_[old.idb[e]];
      if (sa == 0xffffffffu || sb == 0xffffffffu) continue;  // a ball was removed
      const bool swapped = sa > sb;
      if (swapped) std::swap(sa, sb);
      const std::size_t p = pairs_.size();
      pairs_.resize(p + 1);
      pairs_.a[p] = sa;
      pairs_.b[p] = sb;
      copy_entry(p, e, swapped);
    }
  }

  // 5. Per-ball adjacency (CSR) for parts and diagnostics.
  pairs_.adj_start.assign(n + 1, 0);
  for (std::size_t p = 0; p < pairs_.size(); ++p) {
    ++pairs_.adj_start[pairs_.a[p] + 1];
    ++pairs_.adj_start[pairs_.b[p] + 1];
  }
  for (std::size_t i = 0; i < n; ++i) pairs_.adj_start[i + 1] += pairs_.adj_start[i];
  pairs_.adj_pair.resize(2 * pairs_.size());
  {
    std::vector<std::uint32_t>& fill = scratch.fill;
    fill.assign(pairs_.adj_start.begin(), pairs_.adj_start.end() - 1);
    for (std::size_t p = 0; p < pairs_.size(); ++p) {
      pairs_.adj_pair[fill[pairs_.a[p]]++] = static_cast<std::uint32_t>(p);
      pairs_.adj_pair[fill[pairs_.b[p]]++] = static_cast<std::uint32_t>(p);
    }
  }

  // 6. Ball–wall candidates.
  std::vector<Cand>& cands = scratch.cands;
  cands.clear();
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const Wall& wall = walls[w];
    if (wall.kind == WallKind::Plane) {
      const Vec3 nrm = wall.normal();
      for (std::size_t i = 0; i < n; ++i) {
        const double d = (balls.x[i] - wall.position).dot(nrm);
        if (d < balls.r[i] + skin_ && d > -balls.r[i] - skin_)
          cands.push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(w), -1});
      }
    } else {
      const auto& V = wall.world_vertices;
      for (std::size_t t = 0; t < wall.mesh.triangles.size(); ++t) {
        const auto& tri = wall.mesh.triangles[t];
        Vec3 lo = V[tri[0]].cwiseMin(V[tri[1]]).cwiseMin(V[tri[2]]);
        Vec3 hi = V[tri[0]].cwiseMax(V[tri[1]]).cwiseMax(V[tri[2]]);
        lo.array() -= rmax + skin_;
        hi.array() += rmax + skin_;
        const Vec3 glo = grid.lo, ghi = grid.lo + grid.h * Vec3(grid.nx, grid.ny, grid.nz);
        if ((hi.array() < glo.array()).any() || (lo.array() > ghi.array()).any()) continue;
        const auto c0 = grid.cell_of(lo), c1 = grid.cell_of(hi);
        for (int kz = c0[2]; kz <= c1[2]; ++kz)
          for (int ky = c0[1]; ky <= c1[1]; ++ky)
            for (int kx = c0[0]; kx <= c1[0]; ++kx) {
              const std::size_t cc = grid.index(kx, ky, kz);
              for (std::uint32_t q = grid.start[cc]; q < grid.start[cc + 1]; ++q) {
                const std::uint32_t i = grid.items[q];
                TriangleFeature feat;
                const Vec3 cp = closest_point_on_triangle(balls.x[i], V[tri[0]], V[tri[1]], V[tri[2]], feat);
                const double cut = balls.r[i] + skin_;
                if ((balls.x[i] - cp).squaredNorm() < cut * cut)
                  cands.push_back({i, static_cast<std::uint32_t>(w), static_cast<std::int32_t>(t)});
              }
            }
      }
    }
  }
  std::sort(cands.begin(), cands.end(), [](const Cand& p, const Cand& q) {
    if (p.ball != q.ball) return p.ball < q.ball;
    if (p.wall != q.wall) return p.wall < q.wall;
    return p.tri < q.tri;
  });
  auto& wc = wall_contacts_;
  wc.resize(0);
  wc.resize(cands.size());
  wc.start.assign(n + 1, 0);
  std::sort(old_wall.begin(), old_wall.end(), [](const OldWall& p, const OldWall& q) {
    if (p.id != q.id) return p.id < q.id;
    if (p.wall != q.wall) return p.wall < q.wall;
    return p.tri < q.tri;
  });
  for (std::size_t k = 0; k < cands.size(); ++k) {
    wc.ball[k] = cands[k].ball;
    wc.wall[k] = cands[k].wall;
    wc.tri[k] = cands[k].tri;
    wc.fs[k].setZero();
    wc.touching[k] = 0;
    ++wc.start[cands[k].ball + 1];
    const OldWall key{balls.id[cands[k].ball], cands[k].wall, cands[k].tri, Vec3::Zero()};
    auto it = std::lower_bound(old_wall.begin(), old_wall.end(), key, [](const OldWall& p, const OldWall& q) {
      if (p.id != q.id) return p.id < q.id;
      if (p.wall != q.wall) return p.wall < q.wall;
      return p.tri < q.tri;
    });
    if (it != old_wall.end() && it->id == key.id && it->wall == key.wall && it->tri == key.tri) {
      wc.fs[k] = it->fs;
      wc.touching[k] = 1;
    }
  }
  for (std::size_t i = 0; i < n; ++i) wc.start[i + 1] += wc.start[i];

  // 7. References for the displacement trigger.
  x_ref_ = balls.x;
  Vec3 blo = balls.x[0], bhi = balls.x[0];
  for (const auto& p : balls.x) {
    blo = blo.cwiseMin(p);
    bhi = bhi.cwiseMax(p);
  }
  const double extent = (bhi - blo).norm() + 2.0 * rmax;
  wall_ref_.resize(walls.size());
  for (std::size_t w = 0; w < walls.size(); ++w) {
    if (walls[w].kind == WallKind::Plane)
      wall_ref_[w] = {walls[w].position, walls[w].normal(), Vec3(extent, 0.0, 0.0)};
    else
      wall_ref_[w] = walls[w].world_vertices;
  }
  max_disp_ = 0.0;
  ++rebuilds_;
  if (sink_.threads() != threads()) sink_.resize(threads(), n);
}

}  // namespace tilth::solver
