#pragma once
// The DEM engine: balls, walls, the contact law, neighbour search and the velocity-Verlet
// integrator. A scenario builds a System, then calls step()/run() with hooks that servo walls and
// sample observables.
//
// One step (velocity Verlet, as LIGGGHTS nve/sphere):
//   v += dt/2 F/m, w += dt/2 T/I, x += dt v        (first half kick and drift)
//   walls move by their prescribed velocity
//   neighbour lists rebuilt if any ball (plus wall) moved more than half the skin
//   forces: linear contact law on every pair, extension parts, ball–wall contacts, gravity,
//           local damping (settling only)
//   v += dt/2 F/m, w += dt/2 T/I                    (second half kick)
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "tilth/solver/balls.hpp"
#include "tilth/solver/contact_model.hpp"
#include "tilth/solver/contact_part.hpp"
#include "tilth/solver/force_sink.hpp"
#include "tilth/solver/pair_list.hpp"
#include "tilth/solver/types.hpp"
#include "tilth/solver/wall.hpp"

#include <omp.h>

namespace tilth::solver {

struct SystemOptions {
  Vec3 gravity = Vec3(0.0, 0.0, -9.81);
  // Time step. 0 = automatic: dt = dt_safety * critical_time_step(). A given step above
  // critical_time_step() is rejected by System::prepare().
  double dt = 0.0;
  double dt_safety = 0.5;
  // Verlet skin [m]; 0 = automatic (0.2 x the smallest radius).
  double skin = 0.0;
  // Local (Cundall) damping alpha; used for settling only (PHYSICS §3).
  double local_damping = 0.0;
  int threads = 1;
  // Re-sort balls spatially every this many neighbour rebuilds (0 = never).
  int resort_every = 20;
  // Wall normal/shear stiffness is limited to this multiple of the largest ball–ball normal
  // stiffness (0 = no limit). A rigid tool (paper: 1e9 N/m) then behaves as rigid (its overlap is
  // 1/cap of a ball's) without forcing a step ~300x smaller; see docs/solver.md.
  double wall_stiffness_cap = 10.0;
  // Instability: a ball moving more than this fraction of its radius in one step, or any NaN.
  double max_step_travel = 0.25;
};

// One ball–wall candidate (built with the neighbour list), with its tangential history.
struct WallContacts {
  std::vector<std::uint32_t> start;  // CSR by ball slot: entries start[i] .. start[i+1]
  std::vector<std::uint32_t> ball, wall;
  std::vector<std::int32_t> tri;     // triangle index, -1 for a plane
  std::vector<Vec3> fs;              // shear spring force on the ball [N]
  std::vector<std::uint8_t> touching;
  // Scratch of the last evaluation: force on the ball and contact point (for wall totals).
  std::vector<Vec3> force, point;
  std::vector<std::uint32_t> feature;  // encoded feature of the closest point (scratch)
  std::vector<double> overlap;         // scratch
  std::size_t size() const { return ball.size(); }
  void resize(std::size_t n);
};

// Wall-clock seconds spent per phase of step() since construction (for benchmarks).
struct PhaseTimes {
  double kick_drift = 0, walls_move = 0, rebuild = 0, pair_forces = 0, parts = 0, wall_forces = 0, kick = 0;
};

struct Energy {
  double kinetic = 0, rotational = 0, normal_spring = 0, shear_spring = 0, gravitational = 0;
  double total() const { return kinetic + rotational + normal_spring + shear_spring + gravitational; }
};

class System {
 public:
  Balls balls;
  std::vector<Wall> walls;
  ContactModel contact;  // ball–ball law
  SystemOptions options;

  using Hook = std::function<void(System&)>;
  // Called at the start of every step (before the first half kick): change wall velocities here.
  void on_before_step(Hook h) { before_.push_back(std::move(h)); }
  // Called at the end of every step (forces and wall totals of the new state are current).
  void on_after_step(Hook h) { after_.push_back(std::move(h)); }
  void clear_hooks() { before_.clear(); after_.clear(); }

  // Adds an extension part (calls part->attach). Parts run in the order added.
  ContactPart& add_part(std::unique_ptr<ContactPart> part);
  const std::vector<std::unique_ptr<ContactPart>>& parts() const { return parts_; }

  std::size_t add_wall(Wall w);
  // Six inward planes of the box [lo, hi] (the top one omitted if open_top); returns first index.
  std::size_t add_box(const Vec3& lo, const Vec3& hi, const ContactModel& material, bool open_top,
                      const std::string& name = "box");

  // Validates, chooses the time step, builds neighbour lists and evaluates forces at the current
  // state. Called by the first step(); call again after adding/removing balls or walls, changing
  // radii or the contact law (it keeps contact history).
  void prepare();
  void step();
  void run(std::int64_t n);
  // Forces the next step to rebuild neighbour lists (e.g. after radius growth).
  void request_rebuild() { rebuild_requested_ = true; }

  double time() const { return time_; }
  std::int64_t step_count() const { return step_; }
  double dt() const { return dt_; }
  // Stable step estimate without safety factor (see docs/solver.md for the formula).
  double critical_time_step() const;
  double skin() const { return skin_; }
  std::int64_t rebuilds() const { return rebuilds_; }
  const PhaseTimes& phase_times() const { return times_; }
  int threads() const { return options.threads < 1 ? 1 : options.threads; }

  // Contact state.
  PairList& pairs() { return pairs_; }
  const PairList& pairs() const { return pairs_; }
  const WallContacts& wall_contacts() const { return wall_contacts_; }
  // Normal stiffness of the ball–ball law between slots i and j, and of a wall for slot i
  // (after the wall stiffness cap).
  double pair_kn(std::size_t i, std::size_t j) const { return contact.normal_stiffness(balls.r[i], balls.r[j]); }
  const ContactModel& effective_wall_material(std::size_t w) const { return wall_material_[w]; }
  bool wall_stiffness_capped(std::size_t w) const;

  // Slot of ball `id` (stable across re-sorts); throws if unknown.
  std::size_t index_of(std::uint32_t id) const;
  Energy energy() const;
  std::size_t touching_pairs() const;

  // Runs body(tid, p) over all pairs with a static OpenMP schedule (for ContactPart).
  template <class F>
  void parallel_for_pairs(F&& body) {
    const std::int64_t n = static_cast<std::int64_t>(pairs_.size());
#pragma omp parallel num_threads(threads())
    {
      const int tid = omp_get_thread_num();
#pragma omp for schedule(static)
      for (std::int64_t p = 0; p < n; ++p) body(tid, static_cast<std::size_t>(p));
    }
  }

  // For checkpoints: everything that determines the future of the run.
  struct Internals;
  friend struct CheckpointAccess;

 private:
  void validate() const;
  void choose_time_step();
  void compute_wall_materials();
  void rebuild(bool resort);
  void build_pairs(const std::vector<std::uint32_t>& old_ida, const std::vector<std::uint32_t>& old_idb);
  void build_wall_candidates();
  // Forces of the current state into the thread buffers; with `kick`, also the second half kick
  // (which takes them out of the buffers).
  void compute_forces(const std::function<void(double&)>* lap = nullptr, bool kick = false);
  void pair_forces_chunk(int tid, int nt);
  void prepare_wall_forces();
  void wall_forces_chunk(int tid, int nt);
  void wall_totals();
  void integrate_first_half();
  bool kick_chunk(std::size_t i0, std::size_t i1);
  bool needs_rebuild() const;
  void move_walls();
  void check_stability() const;
  void rebuild_index();

  std::vector<Hook> before_, after_;
  std::vector<std::unique_ptr<ContactPart>> parts_;
  PairList pairs_;
  WallContacts wall_contacts_;
  ForceSink sink_;
  std::vector<ContactModel> wall_material_;
  std::vector<Vec3> wall_normal_;  // world normals of the walls for this evaluation
  std::vector<Vec3> x_ref_;                         // positions at the last rebuild
  std::vector<std::vector<Vec3>> wall_ref_;         // wall vertices / point at the last rebuild
  std::vector<std::uint32_t> index_of_id_;
  std::vector<std::vector<std::array<std::uint32_t, 2>>> build_buf_;  // per-thread pair buffers
  std::vector<std::vector<TouchingPair>> touching_buf_;               // per-thread force-kernel scratch
  double max_disp_ = 0.0;                           // max ball displacement since rebuild
  double time_ = 0.0, dt_ = 0.0, skin_ = 0.0, range_ = 0.0;
  std::int64_t step_ = 0, rebuilds_ = 0;
  bool prepared_ = false, rebuild_requested_ = false;
  bool unstable_ = false;
  PhaseTimes times_;
};

}  // namespace tilth::solver
