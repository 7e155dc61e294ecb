// The soil bin's specimen: random insertion at 60 % of the radii, radius growth in the closed bin to
// the target porosity (counting the overlaps, as PFC's growth does), then gravity settling with
// local damping 0.8 (the paper's α, section 3.2) and the lid lifted away; or ("pour") the balls at
// full size dropped from random places in the box and settled the same way. Settled specimens are
// checkpointed in HDF5 under cache_dir, keyed by everything that shapes them (see
// specimen_key), and reused: a calibration never re-settles the same specimen.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "soil_bin_internal.hpp"
#include "tilth/solver/checkpoint.hpp"
#include "tilth/solver/stable_hash.hpp"
#include "tilth/solver/version.hpp"

namespace tilth::solver::detail {

namespace {

constexpr double kInsertScale = 0.6;  // radii at insertion, as a fraction of the final radii
constexpr int kGrowthStages = 8;
constexpr double kGrowthTime = 0.16, kRelaxTime = 0.08;  // simulated seconds

SizeDistribution scaled(SizeDistribution d, double k) {
  d.r_min *= k;
  d.r_max *= k;
  for (double& r : d.radii) r *= k;
  return d;
}

std::int64_t steps_for(double seconds, double dt) { return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(seconds / dt))); }

}  // namespace

ContactModel soil_bin_ball_law(const SoilBinSpec& s) {
  ContactModel c;
  if (s.kn > 0.0) {
    c.stiffness = StiffnessMode::Fixed;
    c.kn = s.kn;
    c.ks = s.ks > 0.0 ? s.ks : s.kn / s.kappa;
  } else {
    c.stiffness = StiffnessMode::Deformability;
    c.E = s.E_c;
    c.kappa = s.kappa;
  }
  c.mu = s.mu;
  c.tension_cutoff = s.tension_cutoff;
  return c;
}

double mean_ball_volume(const SizeDistribution& d) {
  const double f = 4.0 / 3.0 * kPi;
  if (d.kind == SizeDistribution::Kind::Uniform) {
    if (d.r_max == d.r_min) return f * d.r_min * d.r_min * d.r_min;
    return f * (std::pow(d.r_max, 4) - std::pow(d.r_min, 4)) / (4.0 * (d.r_max - d.r_min));
  }
  double inv = 0.0;  // number fraction of size k is prop. to mass_fraction_k / r_k^3
  for (std::size_t k = 0; k < d.radii.size(); ++k) inv += d.mass_fractions[k] / std::pow(d.radii[k], 3);
  double total = 0.0;
  for (double m : d.mass_fractions) total += m;
  return f * total / inv;
}

std::size_t soil_bin_ball_count(const SoilBinSpec& s) {
  if (s.packing == SoilBinSpec::Packing::Pour && s.pour_count > 0) return s.pour_count;
  const double v = (1.0 - s.porosity) * s.length * s.width * s.height / mean_ball_volume(s.sizes);
  return static_cast<std::size_t>(std::llround(v));
}

std::string specimen_key(const SoilBinSpec& s) {
  nlohmann::json j;
  j["v"] = std::string(version()) + "|growth mu ramp";
  j["bin"] = {s.length, s.width, s.height};
  j["sizes"] = {static_cast<int>(s.sizes.kind), s.sizes.r_min, s.sizes.r_max, s.sizes.radii, s.sizes.mass_fractions};
  j["soil"] = {s.density, s.porosity, s.E_c, s.kappa, s.mu, s.kn, s.ks, s.tension_cutoff};
  j["num"] = {s.seed, s.threads, s.dt_safety, s.settle_time_s};
  if (s.packing == SoilBinSpec::Packing::Pour) j["pour"] = soil_bin_ball_count(s);  // grown keys unchanged
  return hex16(fnv1a(j.dump()));
}

double soil_surface_height(const System& sys, double length, double width) {
  double rmax = 0.0;
  for (double r : sys.balls.r) rmax = std::max(rmax, r);
  const double h = 2.0 * rmax;
  const int nx = std::max(1, static_cast<int>(length / h)), ny = std::max(1, static_cast<int>(width / h));
  std::vector<double> top(static_cast<std::size_t>(nx * ny), -1e300);
  for (std::size_t i = 0; i < sys.balls.size(); ++i) {
    const Vec3& x = sys.balls.x[i];
    const int ix = std::clamp(static_cast<int>(x.x() / length * nx), 0, nx - 1);
    const int iy = std::clamp(static_cast<int>(x.y() / width * ny), 0, ny - 1);
    double& t = top[static_cast<std::size_t>(iy * nx + ix)];
    t = std::max(t, x.z() + sys.balls.r[i]);
  }
  std::vector<double> filled;
  for (double t : top)
    if (t > -1e299) filled.push_back(t);
  if (filled.empty()) return 0.0;
  std::nth_element(filled.begin(), filled.begin() + static_cast<std::ptrdiff_t>(filled.size() / 2), filled.end());
  return filled[filled.size() / 2];
}

namespace {

// The spec's balls, drawn from `sizes`, anywhere in the bin box.
InsertionRegion bin_region(const SoilBinSpec& s, const SizeDistribution& sizes) {
  InsertionRegion reg;
  reg.hi = Vec3(s.length, s.width, s.height);
  reg.count = soil_bin_ball_count(s);
  reg.sizes = sizes;
  reg.density = s.density;
  reg.seed = s.seed;
  return reg;
}

// Inserted at 60 % of the radii in the closed bin, grown to the target porosity, then settled.
void grow_and_settle(const SoilBinSpec& s, System& sys) {
  sys.options.threads = s.threads;
  sys.options.dt_safety = s.dt_safety;
  sys.options.gravity = Vec3::Zero();
  sys.options.local_damping = 0.8;
  // Growth friction ramps from 0 for dense targets (<= 36 %: reached by frictionless
  // rearrangement rather than by overlaps that would spring open once the lid is lifted) to the
  // soil's mu for loose targets (>= 42 %: held open by friction instead of collapsing to the
  // frictionless density); full friction comes on for settling.
  const ContactModel law = soil_bin_ball_law(s);
  sys.contact = law;
  sys.contact.mu = law.mu * std::clamp((s.porosity - 0.36) / 0.06, 0.0, 1.0);
  sys.add_box(Vec3::Zero(), Vec3(s.length, s.width, s.height), sys.contact, /*open_top=*/false, "bin");
  insert_random(sys.balls, bin_region(s, scaled(s.sizes, kInsertScale)));
  double vs = 0.0;
  for (double r : sys.balls.r) vs += 4.0 / 3.0 * kPi * r * r * r;
  const double grow = std::cbrt((1.0 - s.porosity) * s.length * s.width * s.height / vs);
  const std::vector<double> r0 = sys.balls.r;
  for (int k = 1; k <= kGrowthStages; ++k) {
    const double f = std::pow(grow, static_cast<double>(k) / kGrowthStages);
    for (std::size_t i = 0; i < sys.balls.size(); ++i) sys.balls.set_radius(i, r0[i] * f);
    sys.prepare();  // the step follows the growing masses
    sys.run(steps_for(kGrowthTime / kGrowthStages, sys.dt()));
  }
  sys.run(steps_for(kRelaxTime, sys.dt()));
  // Gravity on, lid lifted far away: settle.
  sys.options.gravity = Vec3(0.0, 0.0, -9.81);
  sys.contact = law;
  for (auto& w : sys.walls) w.material = law;
  sys.walls[5].position.z() = s.height + 100.0;
  sys.prepare();
  sys.run(steps_for(s.settle_time_s, sys.dt()));
}

// The balls at their final radii placed at random in the whole bin box (lid on, so none starts
// above it), then dropped and settled under gravity with local damping: the packing a pour gives.
void pour_and_settle(const SoilBinSpec& s, System& sys) {
  sys.options.threads = s.threads;
  sys.options.dt_safety = s.dt_safety;
  sys.options.gravity = Vec3(0.0, 0.0, -9.81);
  sys.options.local_damping = 0.8;
  const ContactModel law = soil_bin_ball_law(s);
  sys.contact = law;
  sys.add_box(Vec3::Zero(), Vec3(s.length, s.width, s.height), law, /*open_top=*/false, "bin");
  insert_random(sys.balls, bin_region(s, s.sizes));
  sys.walls[5].position.z() = s.height + 100.0;
  sys.prepare();
  sys.run(steps_for(s.settle_time_s, sys.dt()));
}

}  // namespace

void build_specimen(const SoilBinSpec& s, Specimen& out) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string path;
  if (!s.cache_dir.empty()) {
    std::filesystem::create_directories(s.cache_dir);
    path = (std::filesystem::path(s.cache_dir) / ("soil_bin_" + specimen_key(s) + ".h5")).string();
    if (std::filesystem::exists(path)) {
      load_checkpoint(out.sys, path);
      out.from_cache = true;
    }
  }
  System& sys = out.sys;
  if (!out.from_cache) {
    if (s.packing == SoilBinSpec::Packing::Pour)
      pour_and_settle(s, sys);
    else
      grow_and_settle(s, sys);
    sys.options.local_damping = 0.0;
    if (!path.empty()) {
      const std::string tmp = path + ".tmp" + std::to_string(s.seed) + "_" + std::to_string(reinterpret_cast<std::uintptr_t>(&out));
      save_checkpoint(sys, tmp);
      std::filesystem::rename(tmp, path);
    }
  }
  out.surface_z = soil_surface_height(sys, s.length, s.width);
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace tilth::solver::detail
