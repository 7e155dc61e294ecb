// Scenario files: parsing (strict), building the System, running the stages.
#include "tilth/solver/scenario.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "json_reader.hpp"
#include "tilth/solver/checkpoint.hpp"
#include "tilth/solver/memory_budget.hpp"
#include "tilth/solver/stl.hpp"
#include "tilth/solver/tool_generator.hpp"
#include "tilth/solver/vtk.hpp"

namespace tilth::solver {

using detail::ObjectReader;
using nlohmann::json;

namespace {

ContactModel parse_material(ObjectReader r) {
  ContactModel c;
  const bool fixed = r.has("kn") || r.has("ks");
  const bool deform = r.has("E_c") || r.has("kappa");
  if (fixed && deform) r.fail(r.path(), "give either kn/ks or E_c/kappa, not both");
  if (deform) {
    c.stiffness = StiffnessMode::Deformability;
    c.E = r.positive("E_c");
    c.kappa = r.positive("kappa", 2.0);
  } else {
    c.kn = r.positive("kn");
    c.ks = r.positive("ks");
  }
  c.mu = r.non_negative("mu", 0.0);
  const bool abs = r.has("cn") || r.has("cs"), ratio = r.has("beta_n") || r.has("beta_s");
  if (abs && ratio) r.fail(r.path(), "give either cn/cs (Ns/m) or beta_n/beta_s (critical ratios), not both");
  if (abs) {
    c.damping = DampingMode::Absolute;
    c.cn = r.non_negative("cn", 0.0);
    c.cs = r.non_negative("cs", c.cn);
  } else if (ratio) {
    c.damping = DampingMode::CriticalRatio;
    c.beta_n = r.non_negative("beta_n", 0.0);
    c.beta_s = r.non_negative("beta_s", c.beta_n);
    if (c.beta_n >= 1.0) r.fail(r.field("beta_n"), "critical damping ratio must be < 1");
    if (c.beta_s >= 1.0) r.fail(r.field("beta_s"), "critical damping ratio must be < 1");
  }
  c.tension_cutoff = r.boolean("tension_cutoff", false);
  r.finish();
  return c;
}

SizeDistribution parse_sizes(ObjectReader r) {
  SizeDistribution d;
  const std::string kind = r.string("kind");
  if (kind == "uniform") {
    d.kind = SizeDistribution::Kind::Uniform;
    d.r_min = r.positive("r_min");
    d.r_max = r.positive("r_max");
    if (d.r_max < d.r_min) r.fail(r.field("r_max"), "must be >= r_min");
  } else if (kind == "discrete") {
    d.kind = SizeDistribution::Kind::Discrete;
    d.radii = r.numbers("radii");
    d.mass_fractions = r.numbers("mass_fractions");
    if (d.radii.empty()) r.fail(r.field("radii"), "needs at least one radius");
    if (d.radii.size() != d.mass_fractions.size()) r.fail(r.field("mass_fractions"), "needs one entry per radius");
    for (std::size_t k = 0; k < d.radii.size(); ++k) {
      if (!(d.radii[k] > 0.0)) r.fail(r.field("radii[" + std::to_string(k) + "]"), "radius must be > 0");
      if (!(d.mass_fractions[k] >= 0.0)) r.fail(r.field("mass_fractions[" + std::to_string(k) + "]"), "must be >= 0");
    }
  } else {
    r.fail(r.field("kind"), "expected \"uniform\" or \"discrete\" (got \"" + kind + "\")");
  }
  r.finish();
  return d;
}

TriangleMesh parse_mesh_source(ObjectReader& r, const std::filesystem::path& base) {
  if (r.has("stl") == r.has("generator")) r.fail(r.path(), "a mesh wall needs exactly one of \"stl\" or \"generator\"");
  if (r.has("stl")) {
    std::filesystem::path p = r.string("stl");
    if (p.is_relative()) p = base / p;
    TriangleMesh m = load_stl(p.string());
    const double scale = r.positive("scale", 1.0);
    for (auto& v : m.vertices) v *= scale;
    return m;
  }
  ObjectReader g = r.object("generator");
  const std::string kind = g.string("kind");
  if (kind != "blade") g.fail(g.field("kind"), "expected \"blade\" (got \"" + kind + "\")");
  BladeTool b;
  b.width = g.positive("width", b.width);
  b.length = g.positive("length", b.length);
  b.rake_deg = g.positive("rake_deg", b.rake_deg);
  b.shank_width = g.positive("shank_width", b.shank_width);
  b.shank_top = g.positive("shank_top", b.shank_top);
  g.finish();
  try {
    return make_blade_tool(b);
  } catch (const std::invalid_argument& e) {
    g.fail(g.path(), e.what());
  }
}

}  // namespace

json read_json_file(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot open file");
  try {
    return json::parse(f);
  } catch (const json::parse_error& e) {
    throw std::runtime_error(path + ": malformed JSON: " + e.what());
  }
}

Scenario parse_scenario(const json& j, const std::string& source) {
  Scenario sc;
  sc.source = source;
  ObjectReader r(j, source, "");
  const std::filesystem::path base = std::filesystem::path(source).parent_path();
  sc.name = r.string("name", "scenario");
  if (r.has("description")) r.string("description");
  sc.seed = static_cast<std::uint64_t>(r.integer("seed", 1, 0));
  SystemOptions& o = sc.options;
  o.threads = static_cast<int>(r.integer("threads", 1, 1));
  o.gravity = r.vec3("gravity", o.gravity);
  o.dt = r.has("dt") ? r.positive("dt") : 0.0;
  o.dt_safety = r.positive("dt_safety", o.dt_safety);
  if (o.dt_safety > 1.0) r.fail("dt_safety", "must be in (0, 1]");
  o.skin = r.positive("skin", 0.0);
  o.resort_every = static_cast<int>(r.integer("resort_every", o.resort_every, 0));
  o.wall_stiffness_cap = r.non_negative("wall_stiffness_cap", o.wall_stiffness_cap);
  sc.vtk_every = r.integer("vtk_every", 0, 0);
  sc.contact = parse_material(r.object("contact"));
  if (r.has("effects")) sc.effects = read_effect_blocks(r.raw("effects"), source, "generic");
  sc.porosity = r.positive("porosity", sc.porosity);
  if (sc.porosity >= 1.0) r.fail("porosity", "must lie in (0, 1)");

  if (r.has("walls")) {
    const json& arr = r.array("walls");
    for (std::size_t k = 0; k < arr.size(); ++k) {
      ObjectReader w(arr[k], source, "walls[" + std::to_string(k) + "]");
      const std::string type = w.string("type");
      const std::string name = w.string("name", type + std::to_string(k));
      const ContactModel mat = w.has("material") ? parse_material(w.object("material")) : sc.contact;
      const std::string stage = w.string("stage", "");
      if (type == "box") {
        const Vec3 lo = w.vec3("lo"), hi = w.vec3("hi");
        if (!((hi - lo).minCoeff() > 0.0)) w.fail(w.field("hi"), "must exceed lo in x, y and z");
        const bool open_top = w.boolean("open_top", true);
        const char* sides[] = {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"};
        const Vec3 nrm[] = {Vec3::UnitX(), -Vec3::UnitX(), Vec3::UnitY(), -Vec3::UnitY(), Vec3::UnitZ(), -Vec3::UnitZ()};
        for (int s = 0; s < (open_top ? 5 : 6); ++s)
          sc.walls.push_back({Wall::plane(name + "." + sides[s], (s % 2 == 0) ? lo : hi, nrm[s], mat), stage});
      } else if (type == "plane") {
        const Vec3 n = w.vec3("normal");
        if (!(n.norm() > 0.0)) w.fail(w.field("normal"), "must be non-zero");
        Wall wall = Wall::plane(name, w.vec3("point"), n, mat);
        wall.velocity = w.vec3("velocity", Vec3::Zero());
        sc.walls.push_back({wall, stage});
      } else if (type == "mesh") {
        TriangleMesh m = parse_mesh_source(w, base);
        Wall wall = Wall::from_mesh(name, std::move(m), mat, w.vec3("position", Vec3::Zero()));
        wall.velocity = w.vec3("velocity", Vec3::Zero());
        wall.angular_velocity = w.vec3("angular_velocity", Vec3::Zero());
        sc.walls.push_back({wall, stage});
      } else {
        w.fail(w.field("type"), "expected \"box\", \"plane\" or \"mesh\" (got \"" + type + "\")");
      }
      w.finish();
    }
  }

  const json& ins = r.array("insert");
  for (std::size_t k = 0; k < ins.size(); ++k) {
    ObjectReader q(ins[k], source, "insert[" + std::to_string(k) + "]");
    InsertionRegion reg;
    reg.lo = q.vec3("lo");
    reg.hi = q.vec3("hi");
    if (!((reg.hi - reg.lo).minCoeff() > 0.0)) q.fail(q.field("hi"), "must exceed lo in x, y and z");
    reg.count = static_cast<std::size_t>(q.integer("count", 0, 1));
    if (!q.has("count")) q.fail(q.field("count"), "required field is missing");
    reg.sizes = parse_sizes(q.object("sizes"));
    reg.density = q.positive("density");
    reg.velocity = q.vec3("velocity", Vec3::Zero());
    reg.seed = static_cast<std::uint64_t>(q.integer("seed", static_cast<std::int64_t>(sc.seed * 1000003ULL + k), 0));
    reg.max_attempts = static_cast<int>(q.integer("max_attempts", reg.max_attempts, 1));
    if (!((reg.hi - reg.lo).minCoeff() > 2.0 * reg.sizes.largest()))
      q.fail(q.field("hi"), "region is smaller than the largest ball diameter");
    q.finish();
    sc.inserts.push_back(reg);
  }

  const json& st = r.array("stages");
  if (st.empty()) r.fail("stages", "needs at least one stage");
  for (std::size_t k = 0; k < st.size(); ++k) {
    ObjectReader q(st[k], source, "stages[" + std::to_string(k) + "]");
    StageSpec s;
    s.name = q.string("name", "stage" + std::to_string(k));
    s.steps = q.integer("steps", 0, 0);
    if (!q.has("steps")) q.fail(q.field("steps"), "required field is missing");
    s.local_damping = q.non_negative("local_damping", 0.0);
    if (s.local_damping >= 1.0) q.fail(q.field("local_damping"), "must be < 1");
    if (q.has("wall_velocity")) {
      ObjectReader wv = q.object("wall_velocity");
      const json& raw = q.raw("wall_velocity");
      for (auto it = raw.begin(); it != raw.end(); ++it) s.wall_velocity[it.key()] = wv.vec3(it.key());
      wv.finish();
    }
    s.record_wall = q.string("record_wall", "");
    s.mean_window_m = q.non_negative("mean_window_m", 0.0);
    s.sample_every = q.integer("sample_every", 100, 1);
    q.finish();
    sc.stages.push_back(s);
  }
  // Cross-references.
  auto wall_known = [&](const std::string& n) {
    for (const auto& w : sc.walls)
      if (w.wall.name == n) return true;
    return false;
  };
  for (std::size_t k = 0; k < sc.stages.size(); ++k) {
    const auto& s = sc.stages[k];
    for (const auto& [n, v] : s.wall_velocity)
      if (!wall_known(n)) r.fail("stages[" + std::to_string(k) + "].wall_velocity." + n, "no wall of that name");
    if (!s.record_wall.empty() && !wall_known(s.record_wall))
      r.fail("stages[" + std::to_string(k) + "].record_wall", "no wall named \"" + s.record_wall + "\"");
  }
  for (std::size_t k = 0; k < sc.walls.size(); ++k) {
    const auto& ws = sc.walls[k];
    if (ws.stage.empty()) continue;
    bool found = false;
    for (const auto& s : sc.stages) found = found || s.name == ws.stage;
    if (!found) r.fail("walls (" + ws.wall.name + ").stage", "no stage named \"" + ws.stage + "\"");
  }
  r.finish();
  // Refused here, before any loader allocates, so `tilth validate` says so too.
  check_scenario_memory(sc, sc.options.threads, available_memory_bytes());
  return sc;
}

Scenario load_scenario(const std::string& path) { return parse_scenario(read_json_file(path), path); }

System build_system(const Scenario& sc, int threads_override) {
  System s;
  s.options = sc.options;
  if (threads_override > 0) s.options.threads = threads_override;
  // Again at the thread count the run uses: every thread keeps its own force buffers.
  check_scenario_memory(sc, s.options.threads, available_memory_bytes());
  s.contact = sc.contact;
  for (const auto& ws : sc.walls)
    if (ws.stage.empty()) s.add_wall(ws.wall);
  for (const auto& reg : sc.inserts) insert_random(s.balls, reg);
  EffectSite site;
  site.porosity = sc.porosity;
  EffectSet(sc.effects, sc.source, "generic").add_contact_parts(s, site);
  try {
    s.prepare();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(sc.source + ": " + e.what());
  }
  return s;
}

namespace {
std::size_t wall_index(const System& s, const std::string& name) {
  for (std::size_t k = 0; k < s.walls.size(); ++k)
    if (s.walls[k].name == name) return k;
  throw std::invalid_argument("no wall named \"" + name + "\"");
}
}  // namespace

ScenarioResult run_scenario(const Scenario& sc, const RunSettings& settings) {
  System s = build_system(sc, settings.threads);
  ScenarioResult res;
  res.name = sc.name;
  res.balls = s.balls.size();
  res.dt = s.dt();
  res.threads = s.threads();
  res.seed = sc.seed;
  const std::int64_t vtk_every = settings.vtk_every >= 0 ? settings.vtk_every : sc.vtk_every;
  std::filesystem::path out;
  if (!settings.out_dir.empty()) {
    out = settings.out_dir;
    std::filesystem::create_directories(out / "vtk");
  }
  auto snapshot = [&](const System& sys) {
    if (out.empty() || vtk_every <= 0) return;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%09lld", static_cast<long long>(sys.step_count()));
    write_vtk_balls(sys, (out / "vtk" / (std::string("balls_") + buf + ".vtk")).string());
    write_vtk_walls(sys, (out / "vtk" / (std::string("walls_") + buf + ".vtk")).string());
  };
  snapshot(s);
  for (const auto& st : sc.stages) {
    for (const auto& ws : sc.walls)
      if (ws.stage == st.name) s.add_wall(ws.wall);
    for (const auto& [n, v] : st.wall_velocity) s.walls[wall_index(s, n)].velocity = v;
    s.options.local_damping = st.local_damping;
    StageResult r;
    r.name = st.name;
    r.steps = st.steps;
    r.record_wall = st.record_wall;
    const bool rec = !st.record_wall.empty();
    const std::size_t rw = rec ? wall_index(s, st.record_wall) : 0;
    const double speed = rec ? s.walls[rw].velocity.norm() : 0.0;
    const double total_travel = speed * s.dt() * static_cast<double>(st.steps);
    const double window = st.mean_window_m > 0.0 ? std::min(st.mean_window_m, total_travel) : total_travel;
    Vec3 sum = Vec3::Zero();
    std::int64_t nsum = 0;
    double first_in_window = -1.0;
    const PhaseTimes ph0 = s.phase_times();
    const std::int64_t rb0 = s.rebuilds();
    const auto t0 = std::chrono::steady_clock::now();
    for (std::int64_t k = 1; k <= st.steps; ++k) {
      s.step();
      if (rec) {
        const double travel = speed * s.dt() * static_cast<double>(k);
        const Vec3 F = s.walls[rw].force;
        if (travel >= total_travel - window - 1e-12) {
          if (first_in_window < 0.0) first_in_window = travel;
          sum += F;
          ++nsum;
        }
        if (k % st.sample_every == 0) {
          r.t.push_back(s.time());
          r.travel.push_back(travel);
          r.fx.push_back(F.x());
          r.fy.push_back(F.y());
          r.fz.push_back(F.z());
        }
      }
      if (vtk_every > 0 && s.step_count() % vtk_every == 0) snapshot(s);
    }
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const PhaseTimes& ph1 = s.phase_times();
    r.phases = {ph1.kick_drift - ph0.kick_drift, ph1.walls_move - ph0.walls_move, ph1.rebuild - ph0.rebuild,
                ph1.pair_forces - ph0.pair_forces, ph1.parts - ph0.parts, ph1.wall_forces - ph0.wall_forces,
                ph1.kick - ph0.kick};
    r.rebuilds = s.rebuilds() - rb0;
    r.pairs = s.pairs().size();
    r.touching = s.touching_pairs();
    r.particle_steps_per_second = r.wall_s > 0.0 ? static_cast<double>(s.balls.size()) * static_cast<double>(st.steps) / r.wall_s : 0.0;
    if (nsum > 0) {
      r.mean_force = sum / static_cast<double>(nsum);
      r.window_travel_m = total_travel - first_in_window + speed * s.dt();
    }
    if (!settings.quiet)
      std::cerr << "stage " << st.name << ": " << st.steps << " steps in " << r.wall_s << " s\n";
    res.stages.push_back(std::move(r));
  }
  if (!out.empty()) {
    write_vtk_balls(s, (out / "vtk" / "balls_final.vtk").string());
    write_vtk_walls(s, (out / "vtk" / "walls_final.vtk").string());
  }
  if (!settings.checkpoint_path.empty()) save_checkpoint(s, settings.checkpoint_path);
  return res;
}

json ScenarioResult::to_json(bool with_series) const {
  json j;
  j["scenario"] = name;
  j["balls"] = balls;
  j["dt_s"] = dt;
  j["threads"] = threads;
  j["seed"] = seed;
  j["stages"] = json::array();
  for (const auto& s : stages) {
    json o;
    o["name"] = s.name;
    o["steps"] = s.steps;
    o["wall_s"] = s.wall_s;
    o["particle_steps_per_second"] = s.particle_steps_per_second;
    o["rebuilds"] = s.rebuilds;
    o["pairs"] = s.pairs;
    o["touching_pairs"] = s.touching;
    o["phase_s"] = {{"kick_drift", s.phases.kick_drift}, {"walls_move", s.phases.walls_move},
                    {"rebuild", s.phases.rebuild}, {"pair_forces", s.phases.pair_forces}, {"parts", s.phases.parts},
                    {"wall_forces", s.phases.wall_forces}, {"kick", s.phases.kick}};
    if (!s.record_wall.empty()) {
      o["record_wall"] = s.record_wall;
      o["mean_force_N"] = {s.mean_force.x(), s.mean_force.y(), s.mean_force.z()};
      o["mean_window_m"] = s.window_travel_m;
      if (with_series) o["series"] = {{"t_s", s.t}, {"travel_m", s.travel}, {"fx_N", s.fx}, {"fy_N", s.fy}, {"fz_N", s.fz}};
    }
    j["stages"].push_back(o);
  }
  return j;
}

}  // namespace tilth::solver
