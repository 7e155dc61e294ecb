// System: set-up, the step loop, velocity-Verlet integration, time step and diagnostics.
#include "tilth/solver/system.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "list_capacity.hpp"

namespace tilth::solver {

namespace {
// Contacts a ball is assumed to carry at most in the time-step estimate (kissing number of equal
// spheres); real packings of similar radii stay below it.
constexpr double kAssumedContacts = 12.0;
}  // namespace

void WallContacts::resize(std::size_t n) {
  if (n > ball.capacity())  // see list_capacity.hpp
    detail::reserve_all(detail::with_headroom(n), ball, wall, tri, fs, touching, force, point, feature, overlap);
  ball.resize(n);
  wall.resize(n);
  tri.resize(n);
  fs.resize(n, Vec3::Zero());
  touching.resize(n, 0);
  force.resize(n, Vec3::Zero());
  point.resize(n, Vec3::Zero());
  feature.resize(n, 0);
  overlap.resize(n, 0.0);
}

ContactPart& System::add_part(std::unique_ptr<ContactPart> part) {
  if (!part) throw std::invalid_argument("System::add_part: null part");
  parts_.push_back(std::move(part));
  parts_.back()->attach(*this);
  if (prepared_) {
    range_ = std::max(range_, parts_.back()->interaction_range(*this));
    rebuild_requested_ = true;
  }
  return *parts_.back();
}

std::size_t System::add_wall(Wall w) {
  if (w.kind == WallKind::Mesh) w.update_world_vertices();
  walls.push_back(std::move(w));
  if (prepared_) {
    // Mid-run: the new wall joins at the next step's rebuild; the step must suit its stiffness.
    walls.back().material.validate("walls[" + std::to_string(walls.size() - 1) + "] '" + walls.back().name + "'");
    compute_wall_materials();
    choose_time_step();
    rebuild_requested_ = true;
  }
  return walls.size() - 1;
}

std::size_t System::add_box(const Vec3& lo, const Vec3& hi, const ContactModel& material, bool open_top,
                            const std::string& name) {
  if (!((hi - lo).minCoeff() > 0.0)) throw std::invalid_argument("box '" + name + "': hi must exceed lo in x, y and z");
  const std::size_t first = walls.size();
  add_wall(Wall::plane(name + ".xmin", lo, Vec3::UnitX(), material));
  add_wall(Wall::plane(name + ".xmax", hi, -Vec3::UnitX(), material));
  add_wall(Wall::plane(name + ".ymin", lo, Vec3::UnitY(), material));
  add_wall(Wall::plane(name + ".ymax", hi, -Vec3::UnitY(), material));
  add_wall(Wall::plane(name + ".zmin", lo, Vec3::UnitZ(), material));
  if (!open_top) add_wall(Wall::plane(name + ".zmax", hi, -Vec3::UnitZ(), material));
  return first;
}

bool System::wall_stiffness_capped(std::size_t w) const {
  return w < wall_material_.size() && walls[w].material.stiffness == StiffnessMode::Fixed &&
         wall_material_[w].kn < walls[w].material.kn;
}

void System::validate() const {
  contact.validate("contact");
  for (std::size_t w = 0; w < walls.size(); ++w) walls[w].material.validate("walls[" + std::to_string(w) + "] '" + walls[w].name + "'");
  for (std::size_t i = 0; i < balls.size(); ++i) {
    if (!(balls.r[i] > 0.0)) throw std::invalid_argument("ball " + std::to_string(balls.id[i]) + ": radius must be > 0");
    if (!(balls.m[i] > 0.0)) throw std::invalid_argument("ball " + std::to_string(balls.id[i]) + ": mass must be > 0");
  }
  if (!(options.dt >= 0.0)) throw std::invalid_argument("options.dt: must be >= 0 (0 = automatic)");
  if (!(options.dt_safety > 0.0 && options.dt_safety <= 1.0)) throw std::invalid_argument("options.dt_safety: must be in (0, 1]");
  if (!(options.skin >= 0.0)) throw std::invalid_argument("options.skin: must be >= 0 (0 = automatic)");
  if (!(options.local_damping >= 0.0 && options.local_damping < 1.0))
    throw std::invalid_argument("options.local_damping: must be in [0, 1)");
  if (options.threads > 64) throw std::invalid_argument("options.threads: at most 64");
  if (!(options.wall_stiffness_cap >= 0.0)) throw std::invalid_argument("options.wall_stiffness_cap: must be >= 0");
}

void System::compute_wall_materials() {
  wall_material_.clear();
  double kb = 0.0;
  for (std::size_t i = 0; i < balls.size(); ++i) kb = std::max(kb, contact.max_normal_stiffness(balls.r[i], false));
  for (const auto& w : walls) {
    ContactModel m = w.material;
    if (options.wall_stiffness_cap > 0.0 && kb > 0.0 && m.stiffness == StiffnessMode::Fixed) {
      const double cap = options.wall_stiffness_cap * kb;
      if (m.kn > cap) {
        const double s = cap / m.kn;  // keep kn/ks
        m.kn *= s;
        m.ks *= s;
      }
    }
    wall_material_.push_back(m);
  }
}

double System::critical_time_step() const {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < balls.size(); ++i) {
    if (balls.inv_m[i] == 0.0 && balls.inv_I[i] == 0.0) continue;
    const double r = balls.r[i], m = balls.m[i];
    double kbb = contact.max_normal_stiffness(r, false);
    for (const auto& p : parts_) kbb += p->extra_stiffness(*this, i);
    const double ksb = contact.stiffness == StiffnessMode::Fixed ? contact.ks : kbb / contact.kappa;
    double kw = 0.0, ksw = 0.0, cw = 0.0, bw = 0.0;
    for (const auto& wm : wall_material_) {
      kw = std::max(kw, wm.max_normal_stiffness(r, true));
      ksw = std::max(ksw, wm.stiffness == StiffnessMode::Fixed ? wm.ks : wm.max_normal_stiffness(r, true) / wm.kappa);
      if (wm.damping == DampingMode::Absolute) cw = std::max(cw, std::max(wm.cn, wm.cs));
      if (wm.damping == DampingMode::CriticalRatio) bw = std::max(bw, std::max(wm.beta_n, wm.beta_s));
    }
    const double K = kAssumedContacts * kbb + kw;
    const double Krot = (kAssumedContacts * ksb + ksw) * r * r;
    double zeta = 0.0;
    if (contact.damping == DampingMode::Absolute)
      zeta = (kAssumedContacts * std::max(contact.cn, contact.cs) + cw) / (2.0 * std::sqrt(m * K));
    else if (contact.damping == DampingMode::CriticalRatio)
      zeta = std::max(std::max(contact.beta_n, contact.beta_s), bw);
    else
      zeta = cw / (2.0 * std::sqrt(m * K));
    zeta = std::max(zeta, bw);
    double dt_i = std::sqrt(m / K);
    if (balls.inv_I[i] > 0.0 && Krot > 0.0) dt_i = std::min(dt_i, std::sqrt((1.0 / balls.inv_I[i]) / Krot));
    dt_i *= std::sqrt(1.0 + zeta * zeta) - zeta;
    best = std::min(best, dt_i);
  }
  return best;
}

void System::choose_time_step() {
  const double crit = critical_time_step();
  if (options.dt > 0.0) {
    if (std::isfinite(crit) && options.dt > crit) {
      std::ostringstream s;
      s << "options.dt: time step " << options.dt << " s is above the stable limit " << crit
        << " s (sqrt(m/K) with K = 12 kn + kn_wall, damping-corrected; see solver/README.md)";
      throw std::invalid_argument(s.str());
    }
    dt_ = options.dt;
  } else {
    if (!std::isfinite(crit)) throw std::invalid_argument("options.dt: automatic time step needs at least one movable ball");
    dt_ = options.dt_safety * crit;
  }
}

void System::rebuild_index() {
  index_of_id_.assign(balls.next_id, 0xffffffffu);
  for (std::size_t i = 0; i < balls.size(); ++i) {
    if (balls.id[i] >= index_of_id_.size()) index_of_id_.resize(balls.id[i] + 1, 0xffffffffu);
    index_of_id_[balls.id[i]] = static_cast<std::uint32_t>(i);
  }
}

std::size_t System::index_of(std::uint32_t id) const {
  if (id >= index_of_id_.size() || index_of_id_[id] == 0xffffffffu)
    throw std::out_of_range("no ball with id " + std::to_string(id) + " (call prepare() after adding balls)");
  return index_of_id_[id];
}

void System::prepare() {
  validate();
  if (balls.size() == 0) throw std::invalid_argument("balls: the system has no balls");
  compute_wall_materials();
  double rmin = balls.r[0];
  for (double r : balls.r) rmin = std::min(rmin, r);
  skin_ = options.skin > 0.0 ? options.skin : 0.4 * rmin;
  range_ = 0.0;
  for (const auto& p : parts_) range_ = std::max(range_, p->interaction_range(*this));
  choose_time_step();
  sink_.resize(threads(), balls.size());
  for (auto& w : walls)
    if (w.kind == WallKind::Mesh) w.update_world_vertices();
  rebuild(false);
  compute_forces();
  // forces of the initial state (incl. gravity) for the first half kick
  const Vec3 g = options.gravity;
  for (std::size_t i = 0; i < balls.size(); ++i) {
    Vec3 F, T;
    sink_.take(i, F, T);
    balls.f[i] = F + balls.m[i] * g;
    balls.t[i] = T;
  }
  prepared_ = true;
  rebuild_requested_ = false;
}

void System::integrate_first_half() {
  const std::int64_t n = static_cast<std::int64_t>(balls.size());
  const double h = 0.5 * dt_, dt = dt_;
  double md2 = 0.0;
  Vec3* x = balls.x.data();
  Vec3* v = balls.v.data();
  Vec3* w = balls.w.data();
  const Vec3* f = balls.f.data();
  const Vec3* t = balls.t.data();
  const double* im = balls.inv_m.data();
  const double* iI = balls.inv_I.data();
  const Vec3* xr = x_ref_.data();
#pragma omp parallel for schedule(static) num_threads(threads()) reduction(max : md2)
  for (std::int64_t i = 0; i < n; ++i) {
    v[i] += (h * im[i]) * f[i];
    w[i] += (h * iI[i]) * t[i];
    x[i] += dt * v[i];
    const double d2 = (x[i] - xr[i]).squaredNorm();
    md2 = d2 > md2 ? d2 : md2;
  }
  max_disp_ = std::sqrt(md2);
}

// The second half kick of balls [i0, i1); returns whether any of them moved too far or became NaN.
// Runs inside the force evaluation's last parallel region, after its barrier (it reads every
// thread's force buffer), so a step forks no extra team for it.
bool System::kick_chunk(std::size_t i0, std::size_t i1) {
  const double h = 0.5 * dt_;
  const double alpha = options.local_damping;
  const Vec3 g = options.gravity;
  const double limit = options.max_step_travel;
  const double dt2 = dt_ * dt_;
  int bad = 0;
  const int nt = sink_.threads();
  Vec3* bf[64];
  Vec3* bt[64];
  for (int k = 0; k < nt && k < 64; ++k) {
    bf[k] = sink_.forces(k);
    bt[k] = sink_.torques(k);
  }
  for (std::size_t i = i0; i < i1; ++i) {
    // sum of the thread buffers in thread order, zeroed for the next evaluation
    Vec3 F = bf[0][i], T = bt[0][i];
    bf[0][i].setZero();
    bt[0][i].setZero();
    for (int k = 1; k < nt; ++k) {
      F += bf[k][i];
      T += bt[k][i];
      bf[k][i].setZero();
      bt[k][i].setZero();
    }
    F += balls.m[i] * g;
    Vec3& v = balls.v[i];
    Vec3& w = balls.w[i];
    if (alpha > 0.0) {
      for (int k = 0; k < 3; ++k) {
        F[k] -= alpha * std::abs(F[k]) * static_cast<double>((v[k] > 0.0) - (v[k] < 0.0));
        T[k] -= alpha * std::abs(T[k]) * static_cast<double>((w[k] > 0.0) - (w[k] < 0.0));
      }
    }
    balls.f[i] = F;
    balls.t[i] = T;
    v += (h * balls.inv_m[i]) * F;
    w += (h * balls.inv_I[i]) * T;
    // squared forms: no sqrt/division in the loop; NaN fails every comparison
    const double reach = limit * balls.r[i];
    bad |= !(v.squaredNorm() * dt2 <= reach * reach) || !(w.squaredNorm() * dt2 <= 1.0) ||
           !(std::abs(balls.x[i].sum()) < std::numeric_limits<double>::infinity());
  }
  return bad != 0;
}

void System::check_stability() const {
  for (std::size_t i = 0; i < balls.size(); ++i) {
    const double travel = balls.v[i].norm() * dt_ / balls.r[i];
    if (!(travel <= options.max_step_travel) || !(balls.w[i].norm() * dt_ <= 1.0) || !balls.x[i].allFinite()) {
      std::ostringstream s;
      s << "numerical instability at step " << step_ << " (t = " << time_ << " s): ball id " << balls.id[i]
        << " has speed " << balls.v[i].norm() << " m/s, spin " << balls.w[i].norm() << " rad/s (moves "
        << travel << " radii per step, limit " << options.max_step_travel
        << "); the time step " << dt_ << " s is too large for the stiffness, or the input is unphysical";
      throw std::runtime_error(s.str());
    }
  }
  throw std::runtime_error("numerical instability at step " + std::to_string(step_));
}

void System::move_walls() {
  for (auto& w : walls) {
    const bool moving = w.velocity.squaredNorm() > 0.0 || w.angular_velocity.squaredNorm() > 0.0;
    if (moving) {
      w.position += dt_ * w.velocity;
      const double om = w.angular_velocity.norm();
      if (om > 0.0) {
        w.rotation = Eigen::AngleAxisd(om * dt_, w.angular_velocity / om).toRotationMatrix() * w.rotation;
      }
    }
    if (w.kind == WallKind::Mesh && (moving || w.world_vertices.size() != w.mesh.vertices.size())) w.update_world_vertices();
  }
}

bool System::needs_rebuild() const {
  if (rebuild_requested_) return true;
  if (2.0 * max_disp_ > skin_) return true;
  double wd = 0.0;
  for (std::size_t k = 0; k < walls.size(); ++k) {
    const Wall& w = walls[k];
    const auto& ref = wall_ref_[k];
    if (w.kind == WallKind::Plane) {
      // ref = {point, normal, (extent, 0, 0)}
      const Vec3 n = w.normal();
      wd = std::max(wd, std::abs((w.position - ref[0]).dot(n)) + (n - ref[1]).norm() * ref[2].x());
    } else {
      // ref = world vertices at the last rebuild
      for (std::size_t v = 0; v < w.world_vertices.size(); ++v) wd = std::max(wd, (w.world_vertices[v] - ref[v]).norm());
    }
  }
  return max_disp_ + wd > skin_;
}

void System::step() {
  if (!prepared_) prepare();
  for (auto& h : before_) h(*this);
  using clock = std::chrono::steady_clock;
  auto t0 = clock::now();
  const std::function<void(double&)> lap = [&t0](double& acc) {
    const auto t1 = clock::now();
    acc += std::chrono::duration<double>(t1 - t0).count();
    t0 = t1;
  };
  integrate_first_half();
  lap(times_.kick_drift);
  move_walls();
  lap(times_.walls_move);
  if (needs_rebuild()) {
    const bool resort = options.resort_every > 0 && (rebuilds_ % options.resort_every) == 1;
    rebuild(resort);
    rebuild_requested_ = false;
  }
  lap(times_.rebuild);
  compute_forces(&lap, true);
  time_ += dt_;
  ++step_;
  if (unstable_) check_stability();
  for (auto& h : after_) h(*this);
}

void System::run(std::int64_t n) {
  for (std::int64_t k = 0; k < n; ++k) step();
}

void System::compute_forces(const std::function<void(double&)>* lap, bool kick) {
  for (auto& w : walls) {
    w.force.setZero();
    w.torque.setZero();
    w.contacts = 0;
  }
  prepare_wall_forces();
  const int nt = threads();
  if (sink_.threads() > 64) throw std::invalid_argument("options.threads: at most 64");
  if (touching_buf_.size() < static_cast<std::size_t>(nt)) touching_buf_.resize(static_cast<std::size_t>(nt));
  int bad = 0;
  // The region's end: the kick of this thread's balls once every thread's forces are in (`phase`
  // takes the time up to the barrier).
  auto kick_in_region = [&](int tid, int n, double& phase) {
    if (!kick) return;
#pragma omp barrier
#pragma omp master
    if (lap) (*lap)(phase);
    const std::size_t nb = balls.size();
    const std::size_t i0 = nb * static_cast<std::size_t>(tid) / static_cast<std::size_t>(n);
    const std::size_t i1 = nb * static_cast<std::size_t>(tid + 1) / static_cast<std::size_t>(n);
    if (kick_chunk(i0, i1)) {
#pragma omp atomic write
      bad = 1;
    }
  };
  if (parts_.empty()) {
    // One parallel region, no barrier between the ball-ball and ball-wall loops (both only add
    // into the thread's own buffer).
#pragma omp parallel num_threads(nt)
    {
      const int tid = omp_get_thread_num(), n = omp_get_num_threads();
      pair_forces_chunk(tid, n);
      wall_forces_chunk(tid, n);
      kick_in_region(tid, n, times_.pair_forces);
    }
    if (lap) (*lap)(kick ? times_.kick : times_.pair_forces);
  } else {
#pragma omp parallel num_threads(nt)
    pair_forces_chunk(omp_get_thread_num(), omp_get_num_threads());
    if (lap) (*lap)(times_.pair_forces);
    for (auto& p : parts_) p->add_forces(*this, sink_);
    if (lap) (*lap)(times_.parts);
#pragma omp parallel num_threads(nt)
    {
      const int tid = omp_get_thread_num(), n = omp_get_num_threads();
      wall_forces_chunk(tid, n);
      kick_in_region(tid, n, times_.wall_forces);
    }
    if (lap) (*lap)(kick ? times_.kick : times_.wall_forces);
  }
  wall_totals();
  if (lap) (*lap)(times_.wall_forces);
  if (kick) unstable_ = bad != 0;
}

std::size_t System::touching_pairs() const {
  std::size_t n = 0;
  for (auto f : pairs_.flags) n += (f & pair_flag::kTouching) != 0;
  return n;
}

Energy System::energy() const {
  Energy e;
  for (std::size_t i = 0; i < balls.size(); ++i) {
    e.kinetic += 0.5 * balls.m[i] * balls.v[i].squaredNorm();
    if (balls.inv_I[i] > 0.0) e.rotational += 0.5 / balls.inv_I[i] * balls.w[i].squaredNorm();
    e.gravitational -= balls.m[i] * options.gravity.dot(balls.x[i]);
  }
  for (std::size_t p = 0; p < pairs_.size(); ++p) {
    if (!(pairs_.flags[p] & pair_flag::kTouching)) continue;
    const std::uint32_t a = pairs_.a[p], b = pairs_.b[p];
    const double d = balls.r[a] + balls.r[b] - (balls.x[b] - balls.x[a]).norm();
    if (d > 0.0) e.normal_spring += 0.5 * contact.normal_stiffness(balls.r[a], balls.r[b]) * d * d;
    const double ks = contact.shear_stiffness(balls.r[a], balls.r[b]);
    if (ks > 0.0) e.shear_spring += 0.5 * pairs_.fs[p].squaredNorm() / ks;
  }
  const auto& wc = wall_contacts_;
  for (std::size_t k = 0; k < wc.size(); ++k) {
    if (!wc.touching[k] || !(wc.overlap[k] > 0.0)) continue;
    const ContactModel& m = wall_material_[wc.wall[k]];
    const double r = balls.r[wc.ball[k]];
    e.normal_spring += 0.5 * m.normal_stiffness(r, 0.0) * wc.overlap[k] * wc.overlap[k];
    const double ks = m.shear_stiffness(r, 0.0);
    if (ks > 0.0) e.shear_spring += 0.5 * wc.fs[k].squaredNorm() / ks;
  }
  return e;
}

}  // namespace tilth::solver
