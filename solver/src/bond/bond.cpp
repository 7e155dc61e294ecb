// Parallel bond part (PHYSICS §2): incremental force and moment, peripheral-stress breakage.
#include "tilth/solver/bond.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "tilth/solver/system.hpp"

namespace tilth::solver {

namespace {

void require(bool ok, const std::string& where, const std::string& field, const std::string& what) {
  if (!ok) throw std::invalid_argument(where + "." + field + ": " + what);
}

// The rotation taking unit vector u onto unit vector v (Rodrigues), worked out once per bond and
// step and applied to both the shear force and the moment: the axis needs a square root and a
// division, the costliest part of the bond update.
class PlaneTurn {
 public:
  PlaneTurn(const Vec3& u, const Vec3& v) {
    const Vec3 k = u.cross(v);
    s_ = k.norm();
    c_ = u.dot(v);
    turned_ = s_ >= 1e-300;  // otherwise parallel: the contact plane did not turn
    if (turned_) a_ = k / s_;
  }
  Vec3 apply(const Vec3& x) const {
    if (!turned_) return x;
    return x * c_ + a_.cross(x) * s_ + a_ * (a_.dot(x)) * (1.0 - c_);
  }

 private:
  Vec3 a_ = Vec3::Zero();
  double s_ = 0.0, c_ = 1.0;
  bool turned_ = false;
};

}  // namespace

double BondModel::normal_stiffness(double r1, double r2) const {
  return stiffness == Stiffness::PerArea ? kn : E / (r1 + r2);
}

double BondModel::shear_stiffness(double r1, double r2) const {
  return stiffness == Stiffness::PerArea ? ks : normal_stiffness(r1, r2) / kappa;
}

void BondModel::validate(const std::string& where) const {
  if (stiffness == Stiffness::PerArea) {
    require(std::isfinite(kn) && kn > 0.0, where, "pb_kn", "bond normal stiffness must be > 0 Pa/m");
    require(std::isfinite(ks) && ks > 0.0, where, "pb_ks", "bond shear stiffness must be > 0 Pa/m");
  } else {
    require(std::isfinite(E) && E > 0.0, where, "pb_E", "bond modulus must be > 0 Pa");
    require(std::isfinite(kappa) && kappa > 0.0, where, "pb_kappa", "bond stiffness ratio must be > 0");
  }
  require(std::isfinite(sigma_c) && sigma_c > 0.0, where, "pb_sigma",
          "bond tensile strength must be > 0 Pa (got " + std::to_string(sigma_c) + ")");
  require(std::isfinite(tau_c) && tau_c > 0.0, where, "pb_tau",
          "bond shear strength must be > 0 Pa (got " + std::to_string(tau_c) + ")");
  require(std::isfinite(lambda) && lambda > 0.0, where, "pb_lambda", "bond radius multiplier must be > 0");
  require(std::isfinite(install_gap) && install_gap >= 0.0, where, "install_gap", "must be >= 0");
  require(cn >= 0.0 && cs >= 0.0 && beta_n >= 0.0 && beta_s >= 0.0 && beta_n < 1.0 && beta_s < 1.0, where,
          "damping", "bond damping must be >= 0 (critical ratios < 1)");
}

BondPart::BondPart(BondModel model) : model_(model) { model_.validate("bond"); }

void BondPart::attach(System& system) {
  even_ = system.pairs().add_field("pbond", bond_slot::kEvenWidth, false);
  odd_ = system.pairs().add_field("pbond_vec", bond_slot::kOddWidth, true);
}

double BondPart::extra_stiffness(const System& system, std::size_t ball) const {
  if (installed_ == broken_) return 0.0;
  const double r = system.balls.r[ball];
  const double area = kPi * model_.lambda * model_.lambda * r * r;
  // Translation plus the shear spring's rotational stiffness: the estimate of System uses
  // sqrt(m/K) for translation, and I = 0.4 m r^2 with lever r makes a shear spring of stiffness k
  // as restrictive as a translational spring of 2.5 k.
  return (model_.normal_stiffness(r, r) + 2.5 * model_.shear_stiffness(r, r)) * area;
}

bool BondPart::is_bonded(const System& system, std::size_t p) const {
  return system.pairs().extra_of(p)[even_ + bond_slot::kActive] != 0.0;
}

std::size_t BondPart::active(const System& system) const {
  std::size_t n = 0;
  for (std::size_t p = 0; p < system.pairs().size(); ++p) n += is_bonded(system, p);
  return n;
}

void BondPart::refresh_list(const System& system) {
  const PairList& P = system.pairs();
  bonded_.clear();
  for (std::size_t p = 0; p < P.size(); ++p)
    if ((P.flags[p] & pair_flag::kPersistent) && P.extra_of(p)[even_ + bond_slot::kActive] != 0.0)
      bonded_.push_back(static_cast<std::uint32_t>(p));
  list_rebuilds_ = system.rebuilds();
  list_size_ = P.size();
}

bool BondPart::install_pair(System& system, std::size_t i, std::size_t j) {
  PairList& P = system.pairs();
  const std::uint32_t a = static_cast<std::uint32_t>(std::min(i, j)), b = static_cast<std::uint32_t>(std::max(i, j));
  for (std::size_t p = 0; p < P.size(); ++p) {
    if (!((P.a[p] == a && P.b[p] == b) || (P.a[p] == b && P.b[p] == a))) continue;
    double* e = P.extra_of(p) + even_;
    if (e[bond_slot::kActive] != 0.0) return true;
    double* o = P.extra_of(p) + odd_;
    const Vec3 d = system.balls.x[P.b[p]] - system.balls.x[P.a[p]];
    const Vec3 n = d / d.norm();
    e[bond_slot::kActive] = 1.0;
    e[bond_slot::kFn] = 0.0;
    e[bond_slot::kRadius] = model_.lambda * std::min(system.balls.r[a], system.balls.r[b]);
    for (int k = 0; k < bond_slot::kOddWidth; ++k) o[k] = 0.0;
    for (int k = 0; k < 3; ++k) o[bond_slot::kN + k] = n[k];
    P.flags[p] |= static_cast<std::uint8_t>(pair_flag::kPersistent | pair_flag::kPartState);
    ++installed_;
    refresh_list(system);
    return true;
  }
  return false;
}

std::size_t BondPart::install(System& system) {
  PairList& P = system.pairs();
  const Balls& B = system.balls;
  std::size_t added = 0;
  for (std::size_t p = 0; p < P.size(); ++p) {
    double* e = P.extra_of(p) + even_;
    if (e[bond_slot::kActive] != 0.0) continue;
    const std::uint32_t a = P.a[p], b = P.b[p];
    const Vec3 d = B.x[b] - B.x[a];
    const double dist = d.norm();
    const double rmin = std::min(B.r[a], B.r[b]);
    if (!(dist - B.r[a] - B.r[b] < model_.install_gap * rmin)) continue;
    double* o = P.extra_of(p) + odd_;
    e[bond_slot::kActive] = 1.0;
    e[bond_slot::kFn] = 0.0;
    e[bond_slot::kRadius] = model_.lambda * rmin;
    for (int k = 0; k < bond_slot::kOddWidth; ++k) o[k] = 0.0;
    const Vec3 n = d / dist;
    for (int k = 0; k < 3; ++k) o[bond_slot::kN + k] = n[k];
    P.flags[p] |= static_cast<std::uint8_t>(pair_flag::kPersistent | pair_flag::kPartState);
    ++added;
  }
  installed_ += added;
  refresh_list(system);
  return added;
}

void BondPart::add_forces(System& system, ForceSink& sink) {
  PairList& P = system.pairs();
  if (system.rebuilds() != list_rebuilds_ || P.size() != list_size_) refresh_list(system);
  if (bonded_.empty()) return;
  const Balls& B = system.balls;
  const double dt = system.dt();
  const BondModel& m = model_;
  const std::int64_t nb = static_cast<std::int64_t>(bonded_.size());
  const int threads = system.threads();
  // Positions k in bonded_ whose bond broke this step, per thread: each thread's static chunk is
  // ascending, so the lists in thread order are the ascending positions to drop. Dropping them by
  // position keeps the compaction on bonded_ alone; testing every bond's state slot instead reads
  // one scattered cache line per bond, which cost more than the bond forces.
  broke_at_.resize(static_cast<std::size_t>(threads));
  for (auto& b : broke_at_) b.clear();
  const int ev = even_, od = odd_;
#pragma omp parallel num_threads(threads)
  {
    const int tid = omp_get_thread_num();
#pragma omp for schedule(static)
    for (std::int64_t k = 0; k < nb; ++k) {
      const std::size_t p = bonded_[static_cast<std::size_t>(k)];
      double* e = P.extra_of(p) + ev;
      double* o = P.extra_of(p) + od;
      const std::uint32_t a = P.a[p], b = P.b[p];
      const double ra = B.r[a], rb = B.r[b];
      const Vec3 d = B.x[b] - B.x[a];
      const double dist = d.norm();
      const Vec3 n = d / dist;
      const double R = e[bond_slot::kRadius];
      const double A = kPi * R * R, I = 0.25 * kPi * R * R * R * R, J = 2.0 * I;
      const double kn = m.normal_stiffness(ra, rb), ks = m.shear_stiffness(ra, rb);
      // Turn the stored shear force and moment with the contact plane (n_old -> n).
      const Vec3 n_old(o[bond_slot::kN], o[bond_slot::kN + 1], o[bond_slot::kN + 2]);
      Vec3 Fs(o[bond_slot::kFs], o[bond_slot::kFs + 1], o[bond_slot::kFs + 2]);
      Vec3 M(o[bond_slot::kM], o[bond_slot::kM + 1], o[bond_slot::kM + 2]);
      const PlaneTurn turn(n_old, n);
      Fs = turn.apply(Fs);
      M = turn.apply(M);
      Fs -= Fs.dot(n) * n;  // keep it in the plane against round-off
      // Contact point halfway across the gap, so the pair's angular momentum is conserved.
      const double gap = dist - ra - rb;
      const double la = ra + 0.5 * gap, lb = rb + 0.5 * gap;
      const Vec3 vrel = (B.v[b] - B.v[a]) - (la * B.w[a] + lb * B.w[b]).cross(n);
      const double vn = vrel.dot(n);
      const Vec3 vt = vrel - vn * n;
      double Fn = e[bond_slot::kFn] - kn * A * vn * dt;  // approach compresses
      Fs -= (ks * A * dt) * vt;
      const Vec3 dth = (B.w[b] - B.w[a]) * dt;
      const double dthn = dth.dot(n);
      const double Mt = M.dot(n) - ks * J * dthn;          // twist (along n)
      const Vec3 Mb = (M - M.dot(n) * n) - (kn * I) * (dth - dthn * n);  // bending (in the plane)
      const double sigma = -Fn / A + Mb.norm() * R / I;
      const double tau = Fs.norm() / A + std::abs(Mt) * R / J;
      if (sigma >= m.sigma_c || tau >= m.tau_c) {
        // Broken for good: no force, moment or stiffness from now on; an ordinary contact.
        e[bond_slot::kActive] = 0.0;
        e[bond_slot::kFn] = 0.0;
        for (int q = 0; q < bond_slot::kOddWidth; ++q) o[q] = 0.0;
        P.flags[p] &= static_cast<std::uint8_t>(~(pair_flag::kPersistent | pair_flag::kPartState));
        broke_at_[static_cast<std::size_t>(tid)].push_back(static_cast<std::size_t>(k));
        continue;
      }
      M = Mt * n + Mb;
      e[bond_slot::kFn] = Fn;
      for (int q = 0; q < 3; ++q) {
        o[bond_slot::kFs + q] = Fs[q];
        o[bond_slot::kM + q] = M[q];
        o[bond_slot::kN + q] = n[q];
      }
      Vec3 F = Fn * n + Fs;  // on b
      if (m.damping == DampingMode::Absolute) {
        F -= m.cn * vn * n + m.cs * vt;
      } else if (m.damping == DampingMode::CriticalRatio) {
        const double mstar = 1.0 / (B.inv_m[a] + B.inv_m[b]);
        F -= 2.0 * m.beta_n * std::sqrt(mstar * kn * A) * vn * n + 2.0 * m.beta_s * std::sqrt(mstar * ks * A) * vt;
      }
      const Vec3 nxF = n.cross(F);
      sink.add(tid, b, F, M - lb * nxF);
      sink.add(tid, a, -F, -M - la * nxF);
    }
  }
  std::size_t total = 0;
  for (const auto& b : broke_at_) total += b.size();
  if (total > 0) {
    broken_ += total;
    // Stable removal of the recorded positions (ascending across the threads' lists).
    std::size_t write = 0, read = 0;
    for (const auto& b : broke_at_)
      for (const std::size_t k : b) {
        while (read < k) bonded_[write++] = bonded_[read++];
        ++read;  // the broken one
      }
    while (read < bonded_.size()) bonded_[write++] = bonded_[read++];
    bonded_.resize(write);
  }
}

BondLoads BondPart::loads(const System& system, std::size_t p) const {
  const double* e = system.pairs().extra_of(p) + even_;
  const double* o = system.pairs().extra_of(p) + odd_;
  BondLoads L;
  if (e[bond_slot::kActive] == 0.0) return L;
  const Vec3 n(o[bond_slot::kN], o[bond_slot::kN + 1], o[bond_slot::kN + 2]);
  const Vec3 M(o[bond_slot::kM], o[bond_slot::kM + 1], o[bond_slot::kM + 2]);
  L.fn = e[bond_slot::kFn];
  L.fs = Vec3(o[bond_slot::kFs], o[bond_slot::kFs + 1], o[bond_slot::kFs + 2]);
  L.twist = M.dot(n) * n;
  L.bending = M - L.twist;
  L.radius = e[bond_slot::kRadius];
  const double R = L.radius, A = kPi * R * R, I = 0.25 * kPi * R * R * R * R, J = 2.0 * I;
  L.sigma_max = -L.fn / A + L.bending.norm() * R / I;
  L.tau_max = L.fs.norm() / A + L.twist.norm() * R / J;
  return L;
}

double BondPart::elastic_energy(const System& system) const {
  const PairList& P = system.pairs();
  double energy = 0.0;
  for (std::size_t p = 0; p < P.size(); ++p) {
    const BondLoads L = loads(system, p);
    if (L.radius == 0.0) continue;
    const double ra = system.balls.r[P.a[p]], rb = system.balls.r[P.b[p]];
    const double kn = model_.normal_stiffness(ra, rb), ks = model_.shear_stiffness(ra, rb);
    const double R = L.radius, A = kPi * R * R, I = 0.25 * kPi * R * R * R * R, J = 2.0 * I;
    energy += 0.5 * L.fn * L.fn / (kn * A) + 0.5 * L.fs.squaredNorm() / (ks * A) +
              0.5 * L.twist.squaredNorm() / (ks * J) + 0.5 * L.bending.squaredNorm() / (kn * I);
  }
  return energy;
}

BondPart* find_bond_part(System& system) {
  for (const auto& p : system.parts())
    if (auto* b = dynamic_cast<BondPart*>(p.get())) return b;
  return nullptr;
}

const BondPart* find_bond_part(const System& system) {
  for (const auto& p : system.parts())
    if (const auto* b = dynamic_cast<const BondPart*>(p.get())) return b;
  return nullptr;
}

}  // namespace tilth::solver
