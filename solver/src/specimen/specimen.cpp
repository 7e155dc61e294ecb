// Specimen generation: insertion at reduced radius, growth to the target porosity, equilibrium,
// HDF5 cache keyed by the inputs.
#include "tilth/solver/specimen.hpp"

#include <algorithm>
#include <memory>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <thread>
#include <sstream>
#include <stdexcept>

#include <unistd.h>

#include "tilth/solver/checkpoint.hpp"
#include "tilth/solver/measure.hpp"
#include "tilth/solver/stable_hash.hpp"
#include "tilth/solver/version.hpp"

namespace tilth::solver {

namespace {

[[noreturn]] void bad(const std::string& field, const std::string& what) {
  throw std::invalid_argument("specimen." + field + ": " + what);
}

constexpr int kGrowthIncrements = 40;
constexpr std::int64_t kCheckEvery = 200;

}  // namespace

void SpecimenSpec::validate() const {
  if (!(porosity > 0.0 && porosity < 1.0)) bad("porosity", "must lie in (0, 1) (got " + std::to_string(porosity) + ")");
  if (!(r_min > 0.0)) bad("r_min", "must be > 0");
  if (!(r_max >= r_min)) bad("r_max", "must be >= r_min");
  if (!(density > 0.0)) bad("density", "must be > 0 kg/m^3");
  if (!(E_gen > 0.0)) bad("E_gen", "must be > 0 Pa");
  const Vec3 ext = hi - lo;
  if (!(ext.minCoeff() > 2.0 * r_max))
    bad("box", "container " + std::to_string(ext.x()) + " x " + std::to_string(ext.y()) + " x " + std::to_string(ext.z()) +
                   " m is smaller than the largest ball (diameter " + std::to_string(2.0 * r_max) + " m)");
  if (!(local_damping >= 0.0 && local_damping < 1.0)) bad("local_damping", "must be in [0, 1)");
  if (!(equilibrium_ratio > 0.0)) bad("equilibrium_ratio", "must be > 0");
  if (growth_steps < kGrowthIncrements) bad("growth_steps", "must be >= 40");
  if (max_steps <= 0) bad("max_steps", "must be > 0");
  if (method != "grow" && method != "pour") bad("method", "expected \"grow\" or \"pour\" (got \"" + method + "\")");
  if (method == "pour" && !(gravity.z() < 0.0)) bad("gravity", "pouring needs gravity along -z");
}

std::string specimen_hash(const SpecimenSpec& s) {
  std::ostringstream o;
  o.precision(17);
  o << "specimen-v1|" << version() << '|' << s.lo.transpose() << '|' << s.hi.transpose() << '|' << s.r_min << '|'
    << s.r_max << '|' << s.porosity << '|' << s.density << '|' << s.E_gen << '|' << s.local_damping << '|'
    << s.equilibrium_ratio << '|' << s.growth_steps << '|' << s.max_steps << '|' << s.max_mean_overlap << '|'
    << s.porosity_tolerance << '|' << s.gravity.transpose() << '|' << s.seed << '|' << s.threads;
  if (s.method != "grow") o << "|method=" << s.method;  // grown specimens keep their earlier hashes
  return hex16(fnv1a(o.str()));
}

double unbalanced_force_ratio(const System& s) {
  const Balls& B = s.balls;
  const PairList& P = s.pairs();
  std::vector<Vec3> F(B.size(), Vec3::Zero());
  double sum_contact = 0.0;
  std::size_t n_contact = 0;
  for (std::size_t p = 0; p < P.size(); ++p) {
    if (!(P.flags[p] & pair_flag::kTouching)) continue;
    const Vec3 n = (B.x[P.b[p]] - B.x[P.a[p]]).normalized();
    const Vec3 f = P.fn[p] * n + P.fs[p];  // on b (generation has no dashpot)
    F[P.b[p]] += f;
    F[P.a[p]] -= f;
    sum_contact += f.norm();
    ++n_contact;
  }
  const WallContacts& W = s.wall_contacts();
  for (std::size_t k = 0; k < W.size(); ++k) {
    if (!W.touching[k]) continue;
    F[W.ball[k]] += W.force[k];
    sum_contact += W.force[k].norm();
    ++n_contact;
  }
  if (n_contact == 0 || sum_contact == 0.0) return 1.0;
  double sum_unbal = 0.0;
  std::size_t movable = 0;
  for (std::size_t i = 0; i < B.size(); ++i) {
    if (B.inv_m[i] == 0.0) continue;
    sum_unbal += (F[i] + B.m[i] * s.options.gravity).norm();
    ++movable;
  }
  if (movable == 0) return 0.0;
  return (sum_unbal / static_cast<double>(movable)) / (sum_contact / static_cast<double>(n_contact));
}

double mean_overlap_fraction(const System& s) {
  const Balls& B = s.balls;
  const PairList& P = s.pairs();
  double sum = 0.0, rsum = 0.0;
  std::size_t n = 0;
  for (std::size_t p = 0; p < P.size(); ++p) {
    if (!(P.flags[p] & pair_flag::kTouching)) continue;
    const double d = (B.x[P.b[p]] - B.x[P.a[p]]).norm();
    sum += std::max(0.0, B.r[P.a[p]] + B.r[P.b[p]] - d);
    ++n;
  }
  for (double r : B.r) rsum += r;
  if (n == 0) return 0.0;
  return (sum / static_cast<double>(n)) / (rsum / static_cast<double>(B.size()));
}

namespace {

// Runs until the mean unbalanced force ratio is below spec.equilibrium_ratio (checked every
// kCheckEvery steps); `steps` counts every generation step and is held to spec.max_steps (error).
double cycle_to_equilibrium(System& s, const SpecimenSpec& spec, std::int64_t& steps) {
  for (;;) {
    const double ratio = unbalanced_force_ratio(s);
    if (ratio < spec.equilibrium_ratio) return ratio;
    if (steps >= spec.max_steps) {
      std::ostringstream m;
      m << "specimen: no equilibrium within the step limit max_steps = " << spec.max_steps
        << " (mean unbalanced force ratio " << ratio << ", required < " << spec.equilibrium_ratio << ", method "
        << spec.method << ")";
      throw std::runtime_error(m.str());
    }
    s.run(kCheckEvery);
    steps += kCheckEvery;
  }
}

// N = round((1 − n) V / mean ball volume) for the uniform radius distribution.
std::size_t ball_count(const SpecimenSpec& spec) {
  const double volume = (spec.hi - spec.lo).prod();
  const double a = spec.r_min, b = spec.r_max;
  const double mean_r3 = a == b ? a * a * a : (std::pow(b, 4) - std::pow(a, 4)) / (4.0 * (b - a));
  const auto count = static_cast<std::size_t>(std::llround((1.0 - spec.porosity) * volume / (4.0 / 3.0 * kPi * mean_r3)));
  if (count < 1) bad("porosity", "the container holds no ball at this porosity");
  return count;
}

// The generation system: gravity, local damping, the frictionless generation law, a closed box
// [spec.lo, top] of the same law.
System generation_system(const SpecimenSpec& spec, const Vec3& top) {
  System s;
  s.options.gravity = spec.gravity;
  s.options.threads = spec.threads;
  s.options.local_damping = spec.local_damping;
  s.contact.stiffness = StiffnessMode::Deformability;
  s.contact.E = spec.E_gen;
  s.contact.kappa = 2.0;
  s.contact.mu = 0.0;
  s.add_box(spec.lo, top, s.contact, /*open_top=*/false, "container");
  return s;
}

// Inserts ball_count(spec) balls of radii uniform in scale x [r_min, r_max] into [spec.lo, top];
// returns the factor f that makes the nominal porosity exact (final radius = f x inserted radius).
double insert_balls(System& s, const SpecimenSpec& spec, const Vec3& top, double scale) {
  const std::size_t count = ball_count(spec);
  InsertionRegion reg;
  reg.lo = spec.lo;
  reg.hi = top;
  reg.count = count;
  reg.sizes = SizeDistribution::uniform(scale * spec.r_min, scale * spec.r_max);
  reg.density = spec.density;
  reg.seed = spec.seed;
  try {
    insert_random(s.balls, reg);
  } catch (const std::exception& e) {
    bad("porosity", "target " + std::to_string(spec.porosity) + " unreachable: cannot place " + std::to_string(count) +
                        " balls (" + e.what() + ")");
  }
  double vins = 0.0;
  for (double r : s.balls.r) vins += 4.0 / 3.0 * kPi * r * r * r;
  return std::cbrt((1.0 - spec.porosity) * (spec.hi - spec.lo).prod() / vins);
}

System generate(const SpecimenSpec& spec, Specimen& out) {
  System s = generation_system(spec, spec.hi);
  // Insert at a radius scale giving a 25% solid fraction, which random insertion reaches easily.
  const double s0 = std::min(1.0, std::cbrt(0.25 / (1.0 - spec.porosity)));
  const double f = insert_balls(s, spec, spec.hi, s0);
  // Inserted radii by stable id (slots are permuted by the spatial re-sort).
  std::vector<double> r0(s.balls.next_id, 0.0);
  for (std::size_t i = 0; i < s.balls.size(); ++i) r0[s.balls.id[i]] = s.balls.r[i];
  const std::int64_t per = spec.growth_steps / kGrowthIncrements;
  std::int64_t steps = 0;
  for (int k = 1; k <= kGrowthIncrements; ++k) {
    const double scale = 1.0 + (f - 1.0) * static_cast<double>(k) / kGrowthIncrements;
    for (std::size_t i = 0; i < s.balls.size(); ++i) s.balls.set_radius(i, scale * r0[s.balls.id[i]]);
    s.prepare();  // time step and lists follow the new radii and masses
    s.run(per);
    steps += per;
  }
  out.unbalanced_ratio = cycle_to_equilibrium(s, spec, steps);
  out.steps = steps;
  return s;
}

// Pour and settle: the balls, at their final radii, are dropped from a column above the container
// (the container's side walls extended upward) and settle under gravity with local damping; at
// equilibrium the lid comes down to the container's top in growth_steps steps (compacting the
// packing if it stands higher) and the specimen is cycled to equilibrium again. The nominal
// porosity is exact (ball count and one common radius factor, as for growth); the porosity the
// pour actually gives is checked against the target by check_reachable.
System pour(const SpecimenSpec& spec, Specimen& out) {
  const Vec3 ext = spec.hi - spec.lo;
  const double solid = (1.0 - spec.porosity) * ext.prod();
  // Column tall enough to hold the balls at a 25% solid fraction.
  const double column = std::max(ext.z(), solid / (0.25 * ext.x() * ext.y()));
  const Vec3 top(spec.hi.x(), spec.hi.y(), spec.lo.z() + column);
  System s = generation_system(spec, top);
  const std::size_t lid = 5;  // container.zmax
  const double f = insert_balls(s, spec, top, 1.0);  // |f − 1| ~ 1/sqrt(N)
  for (std::size_t i = 0; i < s.balls.size(); ++i) s.balls.set_radius(i, f * s.balls.r[i]);
  s.prepare();
  std::int64_t steps = 0;
  cycle_to_equilibrium(s, spec, steps);
  // Close the lid: from just above the packing down to the container's top.
  double ztop = spec.lo.z();
  for (std::size_t i = 0; i < s.balls.size(); ++i) ztop = std::max(ztop, s.balls.x[i].z() + s.balls.r[i]);
  Wall& w = s.walls[lid];
  w.position.z() = std::max(ztop, spec.hi.z());
  const double travel = w.position.z() - spec.hi.z();
  if (travel > 0.0) {
    w.velocity = Vec3(0.0, 0.0, -travel / (static_cast<double>(spec.growth_steps) * s.dt()));
    s.prepare();
    s.run(spec.growth_steps);
    steps += spec.growth_steps;
  }
  s.walls[lid].velocity = Vec3::Zero();
  s.walls[lid].position.z() = spec.hi.z();
  s.prepare();
  out.unbalanced_ratio = cycle_to_equilibrium(s, spec, steps);
  out.steps = steps;
  return s;
}

void check_reachable(const SpecimenSpec& spec, Specimen& sp) {
  sp.mean_overlap = mean_overlap_fraction(sp.system);
  // Porosity in a central sphere over the lower 80% of the container (the top may be loose).
  const Vec3 ext = spec.hi - spec.lo;
  const double R = 0.4 * std::min({ext.x(), ext.y(), 0.8 * ext.z()});
  const Vec3 c(0.5 * (spec.lo.x() + spec.hi.x()), 0.5 * (spec.lo.y() + spec.hi.y()), spec.lo.z() + 0.4 * ext.z());
  sp.measured_porosity = measure(sp.system, MeasureSphere{c, R}).porosity;
  std::ostringstream m;
  if (sp.mean_overlap > spec.max_mean_overlap) {
    m << "specimen.porosity: target " << spec.porosity << " unreachable: the settled packing needs a mean overlap of "
      << 100.0 * sp.mean_overlap << "% of the radius (limit " << 100.0 * spec.max_mean_overlap
      << "%), i.e. it is denser than random close packing";
    throw std::invalid_argument(m.str());
  }
  // Too loose: the balls settle into the lower part of the container; the porosity of the filled
  // height (up to the highest ball top) is then well below the target.
  double top = spec.lo.z(), solid = 0.0;
  for (std::size_t i = 0; i < sp.system.balls.size(); ++i) {
    top = std::max(top, sp.system.balls.x[i].z() + sp.system.balls.r[i]);
    solid += 4.0 / 3.0 * kPi * std::pow(sp.system.balls.r[i], 3);
  }
  const double filled = 1.0 - solid / (ext.x() * ext.y() * (std::min(top, spec.hi.z()) - spec.lo.z()));
  if (spec.porosity - filled > spec.porosity_tolerance) {
    m << "specimen.porosity: target " << spec.porosity << " unreachable: the packing settles to porosity " << filled
      << " under gravity, filling " << 100.0 * (top - spec.lo.z()) / ext.z() << "% of the container height (tolerance "
      << spec.porosity_tolerance << ")";
    throw std::invalid_argument(m.str());
  }
}

}  // namespace

Specimen make_specimen(const SpecimenSpec& spec) {
  spec.validate();
  Specimen sp;
  sp.hash = specimen_hash(spec);
  if (!spec.cache_dir.empty()) {
    sp.cache_file = (std::filesystem::path(spec.cache_dir) / ("specimen-" + sp.hash + ".h5")).string();
    if (std::filesystem::exists(sp.cache_file)) {
      sp.system.options.threads = spec.threads;
      load_checkpoint(sp.system, sp.cache_file);
      sp.system.options.threads = spec.threads;
      sp.from_cache = true;
      sp.unbalanced_ratio = unbalanced_force_ratio(sp.system);
      sp.mean_overlap = mean_overlap_fraction(sp.system);
      check_reachable(spec, sp);
      return sp;
    }
  }
  sp.system = spec.method == "pour" ? pour(spec, sp) : generate(spec, sp);
  check_reachable(spec, sp);
  if (!sp.cache_file.empty()) {
    std::filesystem::create_directories(spec.cache_dir);
    // Write to a temporary name and rename: a reader never sees a half-written specimen. The name
    // is per process AND thread: the requests of one batch that share a seed make the same
    // specimen at once in different threads of one process.
    const std::string tmp = sp.cache_file + ".tmp" + std::to_string(::getpid()) + "-" +
                            std::to_string(std::hash<std::thread::id>{}(std::this_thread::get_id()));
    save_checkpoint(sp.system, tmp);
    std::filesystem::rename(tmp, sp.cache_file);
  }
  return sp;
}

BondPart& install_bonds(System& system, const BondModel& model) {
  auto& part = static_cast<BondPart&>(system.add_part(std::make_unique<BondPart>(model)));
  system.prepare();
  part.install(system);
  system.options.local_damping = 0.0;
  system.prepare();
  return part;
}

}  // namespace tilth::solver
