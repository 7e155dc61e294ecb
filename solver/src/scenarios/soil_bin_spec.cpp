// Soil-bin scenario files: fidelity defaults, strict JSON reading (every field named in errors,
// unknown fields rejected, through the solver's one ObjectReader), validation, and the tool mesh.
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "../json_reader.hpp"
#include "soil_bin_internal.hpp"
#include "tilth/solver/memory_budget.hpp"
#include "tilth/solver/tool.hpp"

namespace tilth::solver {

namespace {

using nlohmann::json;

// Paper radii: 10,000 balls filling 1 x 1 x 0.45 m at 37.36 % porosity with r_max/r_min = 1.3
// (the paper's 10-13 mm scaled by 1.6322; see soil_bin.hpp).
constexpr double kPaperRmin = 0.016322, kPaperRmax = 0.021219;
constexpr double kReducedScale = 1.5;

using detail::ObjectReader;

// A number that must also be finite (a JSON overflow such as 1e999 reads as infinity).
double finite(ObjectReader& r, const std::string& k, double def) {
  if (!r.has(k)) return def;
  const double v = r.number(k);
  if (!std::isfinite(v)) r.fail(r.field(k), "must be finite");
  return v;
}

void apply_fidelity(SoilBinSpec& s, const std::string& f, const std::string& source) {
  if (f == "paper") {
    s.length = 1.0;
    s.width = 1.0;
    s.height = 0.45;
    s.sizes = SizeDistribution::uniform(kPaperRmin, kPaperRmax);
  } else if (f == "reduced") {
    // Longer than wide: the draft needs ~0.2 m of travel to become steady; 0.4 m still leaves
    // ~0.09 m of soil beside the 228 mm tool.
    s.length = 1.0;
    s.width = 0.4;
    s.height = 0.35;
    s.sizes = SizeDistribution::uniform(kReducedScale * kPaperRmin, kReducedScale * kPaperRmax);
  } else {
    throw std::invalid_argument(source + ": fidelity: expected \"paper\" or \"reduced\" (got \"" + f + "\")");
  }
  s.fidelity = f;
}

}  // namespace

BondModel paper_soil_bin_bonds() {
  BondModel b;  // section 3.9's final values; lambda 1 as Table 2
  b.kn = 5e6;
  b.ks = 2.5e6;
  b.sigma_c = 2e4;
  b.tau_c = 1e4;
  b.lambda = 1.0;
  return b;
}

SoilBinSpec soil_bin_spec_from_json(const json& j, const std::string& source) {
  SoilBinSpec s;
  s.source = source;
  s.bond = paper_soil_bin_bonds();
  ObjectReader r(j, source, "");
  apply_fidelity(s, r.string("fidelity", "reduced"), source);
  for (const char* label : {"name", "description", "kind"}) r.string(label, "");  // free text, checked as strings
  s.seed = static_cast<std::uint64_t>(r.integer("seed", static_cast<std::int64_t>(s.seed), 0));
  s.threads = static_cast<int>(r.integer("threads", s.threads, 1));
  s.depth = finite(r, "depth_m", s.depth);
  s.speed = finite(r, "speed_m_s", s.speed);
  s.cache_dir = r.string("cache_dir", s.cache_dir);
  if (r.has("bin")) {
    ObjectReader b = r.object("bin");
    s.length = finite(b, "length", s.length);
    s.width = finite(b, "width", s.width);
    s.height = finite(b, "height", s.height);
    b.finish();
  }
  if (r.has("soil")) {
    ObjectReader so = r.object("soil");
    s.density = finite(so, "density", s.density);
    s.porosity = finite(so, "porosity", s.porosity);
    if (so.has("sizes")) {
      ObjectReader z = so.object("sizes");
      const std::string kind = z.string("kind", "uniform");
      if (kind == "uniform") {
        if (!z.has("r_min") || !z.has("r_max")) z.fail("soil.sizes", "uniform sizes need r_min and r_max");
        s.sizes = SizeDistribution::uniform(finite(z, "r_min", 0.0), finite(z, "r_max", 0.0));
      } else if (kind == "discrete") {
        if (!z.has("radii") || !z.has("mass_fractions")) z.fail("soil.sizes", "discrete sizes need radii and mass_fractions");
        s.sizes = SizeDistribution::discrete(z.numbers("radii"), z.numbers("mass_fractions"));
      } else {
        z.fail("soil.sizes.kind", "expected \"uniform\" or \"discrete\"");
      }
      z.finish();
    }
    so.finish();
  }
  if (r.has("packing")) {
    ObjectReader pk = r.object("packing");
    const std::string method = pk.string("method", "grow");
    if (method == "grow")
      s.packing = SoilBinSpec::Packing::Grow;
    else if (method == "pour")
      s.packing = SoilBinSpec::Packing::Pour;
    else
      pk.fail("packing.method", "expected \"grow\" or \"pour\" (got \"" + method + "\")");
    if (pk.has("count")) {
      if (s.packing != SoilBinSpec::Packing::Pour) pk.fail("packing.count", "only a pour takes a ball count (a grown packing's count follows soil.porosity)");
      s.pour_count = static_cast<std::size_t>(pk.integer("count", 0, 1));
    }
    pk.finish();
  }
  if (r.has("contact")) {
    ObjectReader c = r.object("contact");
    s.E_c = finite(c, "E_c", s.E_c);
    s.kappa = finite(c, "kappa", s.kappa);
    s.mu = finite(c, "mu", s.mu);
    s.kn = finite(c, "kn", s.kn);
    s.ks = finite(c, "ks", s.ks);
    s.tension_cutoff = c.boolean("tension_cutoff", s.tension_cutoff);
    c.finish();
  }
  if (r.has("tool")) {
    ObjectReader t = r.object("tool");
    if (t.has("generator") && t.has("mesh_file")) t.fail("tool", "give either generator or mesh_file, not both");
    if (t.has("generator")) {
      ObjectReader g = t.object("generator");
      if (g.string("kind", "sweep") != "sweep") g.fail("tool.generator.kind", "expected \"sweep\"");
      s.sweep.width = finite(g, "width", s.sweep.width);
      s.sweep.cutting_angle_deg = finite(g, "cutting_angle_deg", s.sweep.cutting_angle_deg);
      s.sweep.rake_deg = finite(g, "rake_deg", s.sweep.rake_deg);
      s.sweep.wing_chord = finite(g, "wing_chord", s.sweep.wing_chord);
      s.sweep.wing_thickness = finite(g, "wing_thickness", s.sweep.wing_thickness);
      s.sweep.shank_width = finite(g, "shank_width", s.sweep.shank_width);
      s.sweep.shank_thickness = finite(g, "shank_thickness", s.sweep.shank_thickness);
      s.sweep.shank_top = finite(g, "shank_top", s.sweep.shank_top);
      g.finish();
    }
    if (t.has("mesh_file")) {
      s.mesh_file = t.string("mesh_file");
      std::filesystem::path p(s.mesh_file);
      if (p.is_relative() && source.find('/') != std::string::npos)
        s.mesh_file = (std::filesystem::path(source).parent_path() / p).string();
      s.tool_kind = SoilBinSpec::ToolKind::Mesh;
    }
    s.mesh_scale = finite(t, "mesh_scale", s.mesh_scale);
    s.tool_rotation_deg = t.vec3("rotation_deg", s.tool_rotation_deg);
    s.tool_y = finite(t, "y", s.tool_y);
    s.tool_x_start = finite(t, "x_start", s.tool_x_start);
    s.tool_kn = finite(t, "kn", s.tool_kn);
    s.tool_ks = finite(t, "ks", s.tool_ks);
    t.finish();
  }
  if (r.has("bonds")) {
    ObjectReader b = r.object("bonds");
    s.bonds = b.boolean("enabled", s.bonds);
    s.bond.kn = finite(b, "pb_kn", s.bond.kn);
    s.bond.ks = finite(b, "pb_ks", s.bond.ks);
    s.bond.sigma_c = finite(b, "pb_sigma", s.bond.sigma_c);
    s.bond.tau_c = finite(b, "pb_tau", s.bond.tau_c);
    s.bond.lambda = finite(b, "pb_lambda", s.bond.lambda);
    b.finish();
  }
  if (r.has("effects")) s.effects = read_effect_blocks(r.raw("effects"), source, "soil_bin", s.effects);
  if (r.has("numerics")) {
    ObjectReader n = r.object("numerics");
    s.dt_safety = finite(n, "dt_safety", s.dt_safety);
    s.settle_time_s = finite(n, "settle_time_s", s.settle_time_s);
    s.end_margin = finite(n, "end_margin_m", s.end_margin);
    s.samples = static_cast<int>(n.integer("samples", s.samples, 40));
    n.finish();
  }
  r.finish();
  validate_soil_bin(s);
  check_soil_bin_pose(s);
  return s;
}

void validate_soil_bin(const SoilBinSpec& s) {
  auto bad = [&](const std::string& f, const std::string& w) { throw std::invalid_argument(s.source + ": " + f + ": " + w); };
  if (!(s.length > 0.0)) bad("bin.length", "must be > 0 m");
  if (!(s.width > 0.0)) bad("bin.width", "must be > 0 m");
  if (!(s.height > 0.0)) bad("bin.height", "must be > 0 m");
  s.sizes.validate(s.source + ": soil.sizes");
  if (!(s.density > 0.0)) bad("soil.density", "must be > 0 kg/m3");
  if (!(s.porosity > 0.2 && s.porosity < 0.8)) bad("soil.porosity", "must be in (0.2, 0.8)");
  if (!(s.mu >= 0.0)) bad("contact.mu", "must be >= 0");
  if (s.kn > 0.0) {
    if (s.ks < 0.0) bad("contact.ks", "must be >= 0 N/m");
  } else {
    if (!(s.E_c > 0.0)) bad("contact.E_c", "must be > 0 Pa");
    if (!(s.kappa > 0.0)) bad("contact.kappa", "must be > 0");
  }
  if (!(s.speed > 0.0)) bad("speed_m_s", "must be > 0 m/s (got " + std::to_string(s.speed) + ")");
  if (!(s.depth > 0.0)) bad("depth_m", "must be > 0 m (got " + std::to_string(s.depth) + ")");
  if (!(s.depth < s.height)) bad("depth_m", "the tool (" + std::to_string(s.depth) + " m) would be deeper than the soil (bin.height " + std::to_string(s.height) + " m)");
  if (!(s.tool_kn > 0.0)) bad("tool.kn", "must be > 0 N/m");
  if (!(s.tool_ks >= 0.0)) bad("tool.ks", "must be >= 0 N/m");
  if (!(s.mesh_scale > 0.0)) bad("tool.mesh_scale", "must be > 0");
  if (!std::isnan(s.tool_y) && !(s.tool_y > 0.0 && s.tool_y < s.width)) bad("tool.y", "must lie inside the bin (0, bin.width)");
  validate_effect_blocks(s.effects, s.source, "soil_bin");
  if (!(s.end_margin >= 0.0 && s.end_margin < 0.8 * s.length)) bad("numerics.end_margin_m", "must be in [0, 0.8 bin.length)");
  if (!(s.settle_time_s > 0.0)) bad("numerics.settle_time_s", "must be > 0 s");
  if (!(s.dt_safety > 0.0 && s.dt_safety <= 1.0)) bad("numerics.dt_safety", "must be in (0, 1]");
  if (s.threads < 1) bad("threads", "must be >= 1");
  if (s.bonds) s.bond.validate(s.source + ": bonds");
  if (2.0 * s.sizes.largest() >= std::min({s.length, s.width, s.height}))
    bad("soil.sizes", "balls are too large for the bin");
  {
    // Before the specimen is made, a bin (or a pour's count) too big for the machine is refused
    // (memory_budget.hpp); computed in doubles, as an absurd bin would overflow the integer count.
    const bool poured = s.packing == SoilBinSpec::Packing::Pour && s.pour_count > 0;
    const double balls = poured ? static_cast<double>(s.pour_count)
                                : (1.0 - s.porosity) * s.length * s.width * s.height / detail::mean_ball_volume(s.sizes);
    check_memory_need(s.source,
                      {balls_term(poured ? "packing.count" : "bin", balls, s.threads),
                       insert_grid_term("bin", s.length, s.width, s.height, s.sizes.largest())},
                      available_memory_bytes());
  }
  if (s.packing == SoilBinSpec::Packing::Pour) {
    // Random sequential insertion jams near 38 % solid; past ~35 % it fails after many tries.
    const double solid = static_cast<double>(detail::soil_bin_ball_count(s)) * detail::mean_ball_volume(s.sizes) / (s.length * s.width * s.height);
    if (solid > 0.35)
      bad("packing.count", "the poured balls would fill " + std::to_string(100.0 * solid) +
                               " % of the bin box they are placed in; expected at most 35 % (raise bin.height or lower the count)");
  }
}

double expected_soil_surface(const SoilBinSpec& s) {
  if (s.packing == SoilBinSpec::Packing::Grow) return s.height;
  // A poured, frictional packing settles at 40-47 % porosity (47 % measured in the spheres of the
  // own_bin example, whose walls loosen it); the surface is the median column top, which stands
  // up to a ball diameter above the mean fill.
  constexpr double kLoosestPorosity = 0.5;
  const double solid = static_cast<double>(detail::soil_bin_ball_count(s)) * detail::mean_ball_volume(s.sizes);
  return std::min(s.height, solid / ((1.0 - kLoosestPorosity) * s.length * s.width) + 2.0 * s.sizes.largest());
}

double tool_front_start(const SoilBinSpec& s) { return std::isnan(s.tool_x_start) ? -0.5 * s.sizes.largest() : s.tool_x_start; }

void check_soil_bin_pose(const SoilBinSpec& s) {
  auto bad = [&](const std::string& f, const std::string& w) { throw std::invalid_argument(s.source + ": " + f + ": " + w); };
  auto m = [](double v) { return std::to_string(v) + " m"; };
  const TriangleMesh mesh = soil_bin_tool_mesh(s);
  const MeshBounds body = posed_bounds(mesh, Vec3::Zero(), rotation_from_euler_deg(s.tool_rotation_deg));
  const double ty = std::isnan(s.tool_y) ? 0.5 * s.width : s.tool_y;
  const double y0 = ty + body.lo.y(), y1 = ty + body.hi.y();
  const std::string span = "the tool (y from " + m(y0) + " to " + m(y1) + ")";
  if (y1 <= 0.0 || y0 >= s.width)
    bad("tool.y", span + " misses the bin (y from 0 to " + m(s.width) + "): its path never crosses the soil; expected a y inside the bin");
  if (y0 < 0.0 || y1 > s.width)
    bad("tool.y", span + " crosses a side wall of the bin (y from 0 to " + m(s.width) + "); expected the tool's whole width inside it (check tool.y, tool.rotation_deg, tool.mesh_scale)");
  const double x0 = tool_front_start(s);
  if (x0 > 0.0)
    bad("tool.x_start", "the tool's front starts " + m(x0) + " inside the packing (its face is x = 0); expected x_start <= 0");
  if (x0 < -s.length)
    bad("tool.x_start", "the tool starts " + m(-x0) + " in front of the soil; expected x_start >= -bin.length (" + m(-s.length) + ")");
  const double tall = body.hi.z() - body.lo.z();
  if (s.depth > tall) bad("depth_m", "the tool is only " + m(tall) + " tall, less than the depth " + m(s.depth) + "; expected depth_m <= the tool's height");
  const double surface = expected_soil_surface(s);
  if (!(s.depth < surface))
    bad("depth_m", "the tool's lowest point (" + m(s.depth) + " deep) would lie below the soil, whose surface can settle at most " + m(surface) +
                       " above the floor; expected depth_m < " + m(surface));
}

TriangleMesh soil_bin_tool_mesh(const SoilBinSpec& s) {
  if (s.tool_kind == SoilBinSpec::ToolKind::Sweep) return make_sweep(s.sweep);
  TriangleMesh m;
  try {
    m = load_mesh_file(s.mesh_file);
  } catch (const std::exception& e) {
    throw std::invalid_argument(s.source + ": tool.mesh_file: " + e.what());
  }
  for (auto& v : m.vertices) v *= s.mesh_scale;
  validate_tool_mesh(m, s.source + ": tool.mesh_file '" + s.mesh_file + "'");
  return m;
}

}  // namespace tilth::solver
