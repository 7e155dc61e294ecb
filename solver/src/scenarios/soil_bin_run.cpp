// The soil bin's cut: the settled specimen, the front wall moved away, the tool placed in front of
// the soil at the working depth and drawn through it at constant speed; observables sampled on the
// way (see soil_bin.hpp).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <set>
#include <stdexcept>
#include <utility>

#include "soil_bin_internal.hpp"
#include "tilth/solver/effect_parts.hpp"
#include "tilth/solver/specimen.hpp"
#include "tilth/solver/tool.hpp"

namespace tilth::solver {

namespace {

void mean_se(const std::vector<double>& v, double& mean, double& se) {
  mean = 0.0;
  se = 0.0;
  if (v.empty()) return;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  if (v.size() < 2) return;
  double s = 0.0;
  for (double x : v) s += (x - mean) * (x - mean);
  se = std::sqrt(s / static_cast<double>(v.size() - 1) / static_cast<double>(v.size()));
}

[[noreturn]] void bad(const SoilBinSpec& s, const std::string& field, const std::string& what) {
  throw std::invalid_argument(s.source + ": " + field + ": " + what);
}

}  // namespace

SoilBinResult run_soil_bin(const SoilBinSpec& spec) {
  validate_soil_bin(spec);
  check_soil_bin_pose(spec);  // the tool's path, start and depth against the bin, before settling
  const TriangleMesh mesh = soil_bin_tool_mesh(spec);
  const Mat3 rot = rotation_from_euler_deg(spec.tool_rotation_deg);
  const MeshBounds body = posed_bounds(mesh, Vec3::Zero(), rot);
  const double ty = std::isnan(spec.tool_y) ? 0.5 * spec.width : spec.tool_y;

  const EffectSet effects(spec.effects, spec.source, "soil_bin");  // built once, before the cut
  const double c_dashpot = effects.dashpot(spec.speed);
  SoilBinResult res;
  detail::Specimen sp;
  detail::build_specimen(spec, sp);
  System& sys = sp.sys;
  res.specimen_from_cache = sp.from_cache;
  res.settle_wall_s = sp.wall_s;
  res.surface_z = sp.surface_z;
  res.balls = sys.balls.size();
  double vs = 0.0, rmax = 0.0;
  for (double r : sys.balls.r) {
    vs += 4.0 / 3.0 * kPi * r * r * r;
    rmax = std::max(rmax, r);
  }
  if (!(spec.depth < sp.surface_z))
    bad(spec, "depth_m", "the tool (" + std::to_string(spec.depth) + " m) would be deeper than the settled soil (" +
                             std::to_string(sp.surface_z) + " m)");

  // Bonds on the settled packing (before the tool exists), with the contacts' dashpot.
  BondPart* bonds = nullptr;
  if (spec.bonds) {
    BondModel bm = spec.bond;
    bm.damping = c_dashpot > 0.0 ? DampingMode::Absolute : DampingMode::None;
    bm.cn = bm.cs = c_dashpot;
    effects.set_bond_model(bm, spec.speed);
    bm.validate(spec.source + ": bonds");
    bonds = &install_bonds(sys, bm);
  }
  // Which bonds lie in the tool's path (the slab the tool body sweeps: its y extent, above its
  // lowest point), by stable ball ids so the count survives re-sorts and rebuilds.
  const double zt = sp.surface_z - spec.depth;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> bonded_ids;
  std::vector<bool> bonded_in_path;
  if (bonds) {
    const PairList& pl = sys.pairs();
    for (std::size_t p = 0; p < pl.size(); ++p) {
      if (!bonds->is_bonded(sys, p)) continue;
      const Vec3 mid = 0.5 * (sys.balls.x[pl.a[p]] + sys.balls.x[pl.b[p]]);
      const std::uint32_t ia = sys.balls.id[pl.a[p]], ib = sys.balls.id[pl.b[p]];
      bonded_ids.emplace_back(std::min(ia, ib), std::max(ia, ib));
      bonded_in_path.push_back(mid.y() >= ty + body.lo.y() && mid.y() <= ty + body.hi.y() && mid.z() >= zt);
    }
  }
  // Cutting set-up: no local damping; front wall away; tool in front of the soil.
  sys.options.threads = spec.threads;
  sys.options.local_damping = 0.0;
  sys.walls[0].position.x() = -100.0;
  // Default: the front clears the soil face by half the largest ball present.
  const double x_front0 = std::isnan(spec.tool_x_start) ? -0.5 * rmax : spec.tool_x_start;
  // The tool's own stiffness (the paper's mesh: Kn 1e9, Ks 0.5e9 N/m, limited by
  // SystemOptions::wall_stiffness_cap, see docs/solver.md) and the ball-ball mu, unless a part changes it.
  ContactModel tool_material;
  tool_material.stiffness = StiffnessMode::Fixed;
  tool_material.kn = spec.tool_kn;
  tool_material.ks = spec.tool_ks;
  tool_material.mu = spec.mu;
  effects.set_tool_material(tool_material);
  Wall tool = Wall::from_mesh("tool", mesh, tool_material, Vec3(x_front0 - body.hi.x(), ty, zt - body.lo.z()));
  tool.rotation = rot;
  const std::size_t tw = sys.add_wall(std::move(tool));
  // The parts' dashpot in every contact and wall contact (the bonds got it above).
  set_absolute_damping(sys.contact, c_dashpot);
  for (Wall& w : sys.walls) set_absolute_damping(w.material, c_dashpot);
  res.c_damping = c_dashpot;
  EffectSite site;
  site.porosity = std::clamp(1.0 - vs / (spec.length * spec.width * sp.surface_z), 0.05, 0.95);
  effects.add_contact_parts(sys, site);
  sys.prepare();
  sys.walls[tw].velocity = Vec3(spec.speed, 0.0, 0.0);
  res.dt = sys.dt();
  res.tool_kn_effective = sys.effective_wall_material(tw).kn;

  const double x_end = spec.length - spec.end_margin;
  const std::int64_t steps = static_cast<std::int64_t>(std::ceil((x_end - x_front0) / (spec.speed * sys.dt())));
  const std::int64_t every = std::max<std::int64_t>(1, steps / std::max(1, spec.samples));
  // Measurement spheres on the tool's path at mid-depth, evenly over the cut.
  const double rs = 0.5 * spec.depth;
  for (int k = 0; k < 4; ++k) {
    const double x = rs + (x_end - 2.0 * rs) * (0.5 + k) / 4.0;
    res.spheres.push_back({Vec3(x, ty, sp.surface_z - rs), rs});
    res.spheres_initial.push_back(measure(sys, res.spheres.back()));
    res.initial_porosity += 0.25 * res.spheres_initial.back().porosity;
  }
  res.spheres_passing.resize(4);
  std::size_t next_sphere = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::int64_t k = 1; k <= steps; ++k) {
    sys.step();
    const double tip = x_front0 + spec.speed * sys.dt() * static_cast<double>(k);
    if (k % every == 0) {
      res.t.push_back(sys.time());
      res.tip_x.push_back(tip);
      res.draft.push_back(-sys.walls[tw].force.x());
      res.vertical.push_back(-sys.walls[tw].force.z());
      if (bonds) res.bonds_broken.push_back(static_cast<double>(bonds->broken()) / static_cast<double>(std::max<std::size_t>(1, bonds->installed())));
    }
    while (next_sphere < 4 && tip >= res.spheres[next_sphere].centre.x()) {
      res.spheres_passing[next_sphere] = measure(sys, res.spheres[next_sphere]);
      ++next_sphere;
    }
  }
  res.cut_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  res.cut_steps = steps;

  // Steady state over the samples once the tool's front is in the soil.
  std::size_t in0 = 0;
  while (in0 < res.tip_x.size() && res.tip_x[in0] < 0.0) ++in0;
  const std::vector<double> d(res.draft.begin() + static_cast<std::ptrdiff_t>(in0), res.draft.end());
  const SteadyWindow w = detect_steady_state(d);
  res.steady = w.steady;
  res.steady_note = w.steady ? "MSER-5 truncation; 10 batch means over the window" : w.note;
  if (w.steady) {
    res.draft_N = w.mean;
    res.draft_se = w.se;
    const std::vector<double> v(res.vertical.begin() + static_cast<std::ptrdiff_t>(in0), res.vertical.end());
    batch_means(v, w.first, 10, res.vertical_N, res.vertical_se);
    res.window_from_m = res.tip_x[in0 + w.first];
    res.window_to_m = res.tip_x.back();
  }
  if (bonds && bonds->installed() > 0) {
    res.bonds_broken_fraction = static_cast<double>(bonds->broken()) / static_cast<double>(bonds->installed());
    std::set<std::pair<std::uint32_t, std::uint32_t>> intact;
    const PairList& pl = sys.pairs();
    for (std::size_t p = 0; p < pl.size(); ++p)
      if (bonds->is_bonded(sys, p)) {
        const std::uint32_t ia = sys.balls.id[pl.a[p]], ib = sys.balls.id[pl.b[p]];
        intact.emplace(std::min(ia, ib), std::max(ia, ib));
      }
    std::size_t in = 0, in_broken = 0, out = 0, out_broken = 0;
    for (std::size_t k = 0; k < bonded_ids.size(); ++k) {
      const bool broke = !intact.count(bonded_ids[k]);
      if (bonded_in_path[k]) {
        ++in;
        in_broken += broke;
      } else {
        ++out;
        out_broken += broke;
      }
    }
    res.bonds_in_path = in;
    res.bonds_outside_path = out;
    if (in > 0) res.bonds_broken_in_path = static_cast<double>(in_broken) / static_cast<double>(in);
    if (out > 0) res.bonds_broken_outside_path = static_cast<double>(out_broken) / static_cast<double>(out);
  }
  std::vector<double> por, coo, sli;
  for (const auto& m : res.spheres_passing) {
    por.push_back(m.porosity);
    coo.push_back(m.coordination_number);
    sli.push_back(m.sliding_fraction);
  }
  mean_se(por, res.porosity, res.porosity_se);
  mean_se(coo, res.coordination, res.coordination_se);
  mean_se(sli, res.sliding, res.sliding_se);

  // Surface profile across the bin at the second sphere's x (passed by the tool), in y bins of r_max.
  res.profile_x = res.spheres[1].centre.x();
  const int ny = std::max(1, static_cast<int>(spec.width / rmax));
  std::vector<double> top(static_cast<std::size_t>(ny), -1e300);
  for (std::size_t i = 0; i < sys.balls.size(); ++i) {
    const Vec3& x = sys.balls.x[i];
    if (std::abs(x.x() - res.profile_x) > 2.0 * rmax || x.y() < 0.0 || x.y() > spec.width) continue;
    const int iy = std::clamp(static_cast<int>(x.y() / spec.width * ny), 0, ny - 1);
    top[static_cast<std::size_t>(iy)] = std::max(top[static_cast<std::size_t>(iy)], x.z() + sys.balls.r[i]);
  }
  for (int iy = 0; iy < ny; ++iy) {
    if (top[static_cast<std::size_t>(iy)] < -1e299) continue;
    res.profile_y.push_back((iy + 0.5) * spec.width / ny);
    res.profile_dz.push_back(top[static_cast<std::size_t>(iy)] - sp.surface_z);
  }
  return res;
}

nlohmann::json SoilBinResult::to_json(bool with_series) const {
  nlohmann::json j;
  j["balls"] = balls;
  j["dt_s"] = dt;
  j["surface_z_m"] = surface_z;
  j["initial_porosity"] = initial_porosity;
  j["tool_kn_effective_N_m"] = tool_kn_effective;
  j["damping_c_Ns_m"] = c_damping;
  j["specimen_from_cache"] = specimen_from_cache;
  j["settle_wall_s"] = settle_wall_s;
  j["cut_wall_s"] = cut_wall_s;
  j["cut_steps"] = cut_steps;
  j["steady"] = steady;
  j["steady_note"] = steady_note;
  if (steady) {
    j["window_tip_x_m"] = {window_from_m, window_to_m};
    j["draft_N"] = {{"value", draft_N}, {"std_error", draft_se}};
    j["vertical_N"] = {{"value", vertical_N}, {"std_error", vertical_se}};
  }
  j["porosity"] = {{"value", porosity}, {"std_error", porosity_se}};
  j["coordination_number"] = {{"value", coordination}, {"std_error", coordination_se}};
  j["sliding_fraction"] = {{"value", sliding}, {"std_error", sliding_se}};
  if (!std::isnan(bonds_broken_fraction)) {
    j["bonds_broken_fraction"] = bonds_broken_fraction;
    j["bonds_in_path"] = bonds_in_path;
    j["bonds_outside_path"] = bonds_outside_path;
    if (!std::isnan(bonds_broken_in_path)) j["bonds_broken_in_path_fraction"] = bonds_broken_in_path;
    if (!std::isnan(bonds_broken_outside_path)) j["bonds_broken_outside_path_fraction"] = bonds_broken_outside_path;
  }
  nlohmann::json sph = nlohmann::json::array();
  for (std::size_t k = 0; k < spheres.size(); ++k)
    sph.push_back({{"centre", {spheres[k].centre.x(), spheres[k].centre.y(), spheres[k].centre.z()}},
                   {"radius", spheres[k].radius},
                   {"initial", {{"porosity", spheres_initial[k].porosity}, {"coordination_number", spheres_initial[k].coordination_number}, {"sliding_fraction", spheres_initial[k].sliding_fraction}}},
                   {"passing", {{"porosity", spheres_passing[k].porosity}, {"coordination_number", spheres_passing[k].coordination_number}, {"sliding_fraction", spheres_passing[k].sliding_fraction}}}});
  j["spheres"] = sph;
  j["profile"] = {{"x_m", profile_x}, {"y_m", profile_y}, {"dz_m", profile_dz}};
  if (with_series) {
    j["series"] = {{"t_s", t}, {"tip_x_m", tip_x}, {"draft_N", draft}, {"vertical_N", vertical}};
    if (!bonds_broken.empty()) j["series"]["bonds_broken_fraction"] = bonds_broken;
  }
  return j;
}

}  // namespace tilth::solver
