// The linear contact law (PHYSICS §1, §3) over all ball–ball pairs. The parts of the law are
// template parameters chosen once per evaluation, so a switched-off part costs nothing per contact.
#include <algorithm>
#include <cmath>

#include "contact_shear.hpp"
#include "tilth/solver/system.hpp"

namespace tilth::solver {

namespace {

// Two passes over the thread's chunk. About half of a Verlet list's pairs do not touch, in no
// predictable order, so a branch on it mispredicts once in two pairs; the first pass only finds the
// touching pairs (branch-free) and clears the history of those that have just separated, the second
// runs the law on the touching ones. The law's arithmetic and the order in which forces are added
// are those of a single pass: `run` numbers the owner groups of the chunk, so a ball's sum is flushed
// exactly where a single pass would flush it (a skipped group adds +0, which changes nothing).
template <StiffnessMode SM, DampingMode DM, bool Cutoff>
void linear_pairs(const Balls& B, PairList& P, const ContactModel& c, double dt, ForceSink& sink,
                  std::vector<TouchingPair>& touching, int tid, int nt) {
  const std::size_t n = P.size();
  const Vec3* x = B.x.data();
  const Vec3* v = B.v.data();
  const Vec3* w = B.w.data();
  const double* r = B.r.data();
  const double* im = B.inv_m.data();
  const std::uint32_t* pa = P.a.data();
  const std::uint32_t* pb = P.b.data();
  Vec3* pfs = P.fs.data();
  double* pfn = P.fn.data();
  std::uint8_t* pfl = P.flags.data();
  constexpr std::uint8_t kLive = pair_flag::kTouching | pair_flag::kSliding;
  Vec3* sf = sink.forces(tid);
  Vec3* st = sink.torques(tid);
  // Fixed contiguous chunk per thread: the sum order depends only on the thread count.
  const std::size_t p0 = n * static_cast<std::size_t>(tid) / static_cast<std::size_t>(nt);
  const std::size_t p1 = n * static_cast<std::size_t>(tid + 1) / static_cast<std::size_t>(nt);
  if (touching.size() < p1 - p0) touching.resize(p1 - p0);  // grows once, then reused
  TouchingPair* tp = touching.data();
  std::size_t nt_pairs = 0;
  std::uint32_t run = 0;
  for (std::size_t p = p0; p < p1; ++p) {
    const std::uint32_t a = pa[p], b = pb[p];
    run += static_cast<std::uint32_t>(p > p0 && a != pa[p - 1]);
    const Vec3 d = x[b] - x[a];
    const double rs = r[a] + r[b];
    const double d2 = d.squaredNorm();
    const bool touch = !(d2 >= rs * rs);
    tp[nt_pairs] = {static_cast<std::uint32_t>(p), run, d2};
    nt_pairs += touch;
    if (((pfl[p] & kLive) != 0) & !touch) {
      pfs[p].setZero();
      pfn[p] = 0.0;
      pfl[p] &= static_cast<std::uint8_t>(~kLive);
    }
  }
  std::uint32_t cur = 0, cur_run = 0;
  Vec3 fa = Vec3::Zero(), ta = Vec3::Zero();
  for (std::size_t k = 0; k < nt_pairs; ++k) {
    const std::size_t p = tp[k].p;
    const std::uint32_t a = pa[p], b = pb[p];
    if (k == 0 || tp[k].run != cur_run) {
      if (k > 0) {
        sf[cur] += fa;
        st[cur] += ta;
        fa.setZero();
        ta.setZero();
      }
      cur = a;
      cur_run = tp[k].run;
    }
    const Vec3 d = x[b] - x[a];
    const double ra = r[a], rb = r[b], rs = ra + rb;
    const double dist = std::sqrt(tp[k].d2);
    const Vec3 nrm = d / dist;
    const double overlap = rs - dist;
    double kn, ks;
    if constexpr (SM == StiffnessMode::Fixed) {
      kn = c.kn;
      ks = c.ks;
    } else {
      const double rm = std::min(ra, rb);
      kn = kPi * rm * rm * c.E / rs;
      ks = kn / c.kappa;
    }
    const Vec3 vrel = (v[b] - v[a]) - (ra * w[a] + rb * w[b]).cross(nrm);
    const double vn = vrel.dot(nrm);
    const Vec3 vt = vrel - vn * nrm;
    double fn = kn * overlap;
    [[maybe_unused]] double cs = 0.0;
    if constexpr (DM == DampingMode::Absolute) {
      fn -= c.cn * vn;
      cs = c.cs;
    } else if constexpr (DM == DampingMode::CriticalRatio) {
      const double mstar = 1.0 / (im[a] + im[b]);
      fn -= 2.0 * c.beta_n * std::sqrt(mstar * kn) * vn;
      cs = 2.0 * c.beta_s * std::sqrt(mstar * ks);
    }
    if constexpr (Cutoff) fn = fn > 0.0 ? fn : 0.0;
    Vec3 fs = detail::advance_shear_spring(pfs[p], (pfl[p] & pair_flag::kTouching) != 0, nrm, vt, ks, dt);
    std::uint8_t fl = pair_flag::kTouching;
    Vec3 ft;
    if (detail::coulomb_limit(fs, c.mu, fn)) {  // sliding: shear dashpot inactive
      ft = fs;
      fl |= pair_flag::kSliding;
    } else {
      ft = fs;
      if constexpr (DM != DampingMode::None) ft -= cs * vt;
    }
    pfs[p] = fs;
    pfn[p] = fn;
    pfl[p] = static_cast<std::uint8_t>((pfl[p] & ~kLive) | fl);
    const Vec3 F = fn * nrm + ft;  // on b
    const Vec3 nxF = nrm.cross(F);
    fa -= F;
    ta -= ra * nxF;
    sf[b] += F;
    st[b] -= rb * nxF;
  }
  if (nt_pairs > 0) {
    sf[cur] += fa;
    st[cur] += ta;
  }
}

template <StiffnessMode SM, DampingMode DM>
void dispatch_cutoff(const Balls& B, PairList& P, const ContactModel& c, double dt, ForceSink& s, std::vector<TouchingPair>& tb, int t, int nt) {
  if (c.tension_cutoff)
    linear_pairs<SM, DM, true>(B, P, c, dt, s, tb, t, nt);
  else
    linear_pairs<SM, DM, false>(B, P, c, dt, s, tb, t, nt);
}

template <StiffnessMode SM>
void dispatch_damping(const Balls& B, PairList& P, const ContactModel& c, double dt, ForceSink& s, std::vector<TouchingPair>& tb, int t, int nt) {
  switch (c.damping) {
    case DampingMode::None: linear_pairs<SM, DampingMode::None, false>(B, P, c, dt, s, tb, t, nt); break;
    case DampingMode::Absolute: dispatch_cutoff<SM, DampingMode::Absolute>(B, P, c, dt, s, tb, t, nt); break;
    case DampingMode::CriticalRatio: dispatch_cutoff<SM, DampingMode::CriticalRatio>(B, P, c, dt, s, tb, t, nt); break;
  }
}

}  // namespace

// Runs inside an OpenMP parallel region: thread tid of nt handles its chunk of the pairs.
void System::pair_forces_chunk(int tid, int nt) {
  if (contact.stiffness == StiffnessMode::Fixed)
    dispatch_damping<StiffnessMode::Fixed>(balls, pairs_, contact, dt_, sink_, touching_buf_[static_cast<std::size_t>(tid)], tid, nt);
  else
    dispatch_damping<StiffnessMode::Deformability>(balls, pairs_, contact, dt_, sink_, touching_buf_[static_cast<std::size_t>(tid)], tid, nt);
}

}  // namespace tilth::solver
