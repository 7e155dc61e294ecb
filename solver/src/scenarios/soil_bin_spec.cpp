// Soil-bin scenario files: fidelity defaults, strict JSON reading (every field named in errors,
// unknown fields rejected), validation, and the tool mesh.
#include <cmath>
#include <filesystem>
#include <set>
#include <stdexcept>

#include "soil_bin_internal.hpp"
#include "tilth/solver/tool.hpp"

namespace tilth::solver {

namespace {

using nlohmann::json;

// Paper radii: 10,000 balls filling 1 x 1 x 0.45 m at 37.36 % porosity with r_max/r_min = 1.3
// (the paper's 10-13 mm scaled by 1.6322; see soil_bin.hpp).
constexpr double kPaperRmin = 0.016322, kPaperRmax = 0.021219;
constexpr double kReducedScale = 1.5;

class Reader {
 public:
  Reader(const json& j, std::string source, std::string path) : j_(j), src_(std::move(source)), path_(std::move(path)) {
    if (!j_.is_object()) fail(path_.empty() ? "scenario" : path_, "expected a JSON object");
  }
  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw std::invalid_argument(src_ + ": " + field + ": " + what);
  }
  std::string at(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }
  bool has(const std::string& k) const { return j_.contains(k); }
  const json& raw(const std::string& k) {
    used_.insert(k);
    return j_.at(k);
  }
  void num(const std::string& k, double& out) {
    if (!has(k)) return;
    const json& v = raw(k);
    if (!v.is_number()) fail(at(k), "expected a number");
    out = v.get<double>();
    if (!std::isfinite(out)) fail(at(k), "must be finite");
  }
  void integer(const std::string& k, std::int64_t& out, std::int64_t min) {
    if (!has(k)) return;
    const json& v = raw(k);
    if (!v.is_number_integer()) fail(at(k), "expected an integer");
    out = v.get<std::int64_t>();
    if (out < min) fail(at(k), "must be >= " + std::to_string(min));
  }
  void boolean(const std::string& k, bool& out) {
    if (!has(k)) return;
    const json& v = raw(k);
    if (!v.is_boolean()) fail(at(k), "expected true or false");
    out = v.get<bool>();
  }
  void str(const std::string& k, std::string& out) {
    if (!has(k)) return;
    const json& v = raw(k);
    if (!v.is_string()) fail(at(k), "expected a string");
    out = v.get<std::string>();
  }
  void vec3(const std::string& k, Vec3& out) {
    if (!has(k)) return;
    const json& v = raw(k);
    if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
      fail(at(k), "expected an array of three numbers");
    out = Vec3(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
  }
  std::vector<double> numbers(const std::string& k) {
    const json& v = raw(k);
    if (!v.is_array() || v.empty()) fail(at(k), "expected a non-empty array of numbers");
    std::vector<double> out;
    for (const auto& e : v) {
      if (!e.is_number()) fail(at(k), "expected an array of numbers");
      out.push_back(e.get<double>());
    }
    return out;
  }
  void finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it)
      if (!used_.count(it.key())) fail(at(it.key()), "unknown field");
  }
  const std::string& source() const { return src_; }

 private:
  const json& j_;
  std::string src_, path_;
  std::set<std::string> used_;
};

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
  Reader r(j, source, "");
  std::string fid = "reduced", ignored;
  r.str("fidelity", fid);
  apply_fidelity(s, fid, source);
  r.str("name", ignored);
  r.str("description", ignored);
  r.str("kind", ignored);
  std::int64_t seed = static_cast<std::int64_t>(s.seed), threads = s.threads;
  r.integer("seed", seed, 0);
  r.integer("threads", threads, 1);
  s.seed = static_cast<std::uint64_t>(seed);
  s.threads = static_cast<int>(threads);
  r.num("depth_m", s.depth);
  r.num("speed_m_s", s.speed);
  r.str("cache_dir", s.cache_dir);
  if (r.has("bin")) {
    Reader b(r.raw("bin"), source, "bin");
    b.num("length", s.length);
    b.num("width", s.width);
    b.num("height", s.height);
    b.finish();
  }
  if (r.has("soil")) {
    Reader so(r.raw("soil"), source, "soil");
    so.num("density", s.density);
    so.num("porosity", s.porosity);
    if (so.has("sizes")) {
      Reader z(so.raw("sizes"), source, "soil.sizes");
      std::string kind = "uniform";
      z.str("kind", kind);
      if (kind == "uniform") {
        double a = 0, b = 0;
        z.num("r_min", a);
        z.num("r_max", b);
        if (!z.has("r_min") || !z.has("r_max")) z.fail("soil.sizes", "uniform sizes need r_min and r_max");
        s.sizes = SizeDistribution::uniform(a, b);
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
  if (r.has("contact")) {
    Reader c(r.raw("contact"), source, "contact");
    c.num("E_c", s.E_c);
    c.num("kappa", s.kappa);
    c.num("mu", s.mu);
    c.num("kn", s.kn);
    c.num("ks", s.ks);
    c.boolean("tension_cutoff", s.tension_cutoff);
    c.finish();
  }
  if (r.has("tool")) {
    Reader t(r.raw("tool"), source, "tool");
    if (t.has("generator") && t.has("mesh_file")) t.fail("tool", "give either generator or mesh_file, not both");
    if (t.has("generator")) {
      Reader g(t.raw("generator"), source, "tool.generator");
      std::string kind = "sweep";
      g.str("kind", kind);
      if (kind != "sweep") g.fail("tool.generator.kind", "expected \"sweep\"");
      g.num("width", s.sweep.width);
      g.num("cutting_angle_deg", s.sweep.cutting_angle_deg);
      g.num("rake_deg", s.sweep.rake_deg);
      g.num("wing_chord", s.sweep.wing_chord);
      g.num("wing_thickness", s.sweep.wing_thickness);
      g.num("shank_width", s.sweep.shank_width);
      g.num("shank_thickness", s.sweep.shank_thickness);
      g.num("shank_top", s.sweep.shank_top);
      g.finish();
    }
    if (t.has("mesh_file")) {
      t.str("mesh_file", s.mesh_file);
      std::filesystem::path p(s.mesh_file);
      if (p.is_relative() && source.find('/') != std::string::npos)
        s.mesh_file = (std::filesystem::path(source).parent_path() / p).string();
      s.tool_kind = SoilBinSpec::ToolKind::Mesh;
    }
    t.num("mesh_scale", s.mesh_scale);
    t.vec3("rotation_deg", s.tool_rotation_deg);
    t.num("y", s.tool_y);
    t.num("kn", s.tool_kn);
    t.num("ks", s.tool_ks);
    t.num("mu_ratio", s.tool_mu_ratio);
    t.finish();
  }
  if (r.has("bonds")) {
    Reader b(r.raw("bonds"), source, "bonds");
    b.boolean("enabled", s.bonds);
    b.num("pb_kn", s.bond.kn);
    b.num("pb_ks", s.bond.ks);
    b.num("pb_sigma", s.bond.sigma_c);
    b.num("pb_tau", s.bond.tau_c);
    b.num("pb_lambda", s.bond.lambda);
    b.finish();
  }
  if (r.has("damping")) {
    const json& d = r.raw("damping");
    if (d.is_string()) {
      const std::string v = d.get<std::string>();
      if (v == "paper")
        s.damping = DampingLine::paper();
      else if (v == "off")
        s.damping = DampingLine{};
      else
        r.fail("damping", "expected \"paper\", \"off\" or {\"c0\": .., \"c1\": ..}");
    } else {
      Reader dr(d, source, "damping");
      dr.num("c0", s.damping.c0);
      dr.num("c1", s.damping.c1);
      dr.finish();
    }
  }
  if (r.has("effects")) {
    Reader e(r.raw("effects"), source, "effects");
    e.num("rolling_mu_r", s.rolling_mu_r);
    e.num("capillary_water", s.capillary_water);
    e.num("capillary_surface_tension", s.capillary_surface_tension);
    e.num("tool_mu_ratio", s.tool_mu_ratio);
    e.finish();
  }
  if (r.has("numerics")) {
    Reader n(r.raw("numerics"), source, "numerics");
    n.num("dt_safety", s.dt_safety);
    n.num("settle_time_s", s.settle_time_s);
    n.num("end_margin_m", s.end_margin);
    std::int64_t samples = s.samples;
    n.integer("samples", samples, 40);
    s.samples = static_cast<int>(samples);
    n.finish();
  }
  r.finish();
  validate_soil_bin(s);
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
  if (!(s.tool_mu_ratio >= 0.0)) bad("tool.mu_ratio", "must be >= 0");
  if (!(s.mesh_scale > 0.0)) bad("tool.mesh_scale", "must be > 0");
  if (!std::isnan(s.tool_y) && !(s.tool_y > 0.0 && s.tool_y < s.width)) bad("tool.y", "must lie inside the bin (0, bin.width)");
  if (!(s.rolling_mu_r >= 0.0)) bad("effects.rolling_mu_r", "must be >= 0");
  if (!(s.capillary_water >= 0.0 && s.capillary_water < 0.5)) bad("effects.capillary_water", "must be in [0, 0.5)");
  if (!(s.capillary_surface_tension > 0.0)) bad("effects.capillary_surface_tension", "must be > 0 N/m");
  if (!(s.end_margin >= 0.0 && s.end_margin < 0.8 * s.length)) bad("numerics.end_margin_m", "must be in [0, 0.8 bin.length)");
  if (!(s.settle_time_s > 0.0)) bad("numerics.settle_time_s", "must be > 0 s");
  if (!(s.dt_safety > 0.0 && s.dt_safety <= 1.0)) bad("numerics.dt_safety", "must be in (0, 1]");
  if (s.threads < 1) bad("threads", "must be >= 1");
  if (s.bonds) s.bond.validate(s.source + ": bonds");
  if (2.0 * s.sizes.largest() >= std::min({s.length, s.width, s.height}))
    bad("soil.sizes", "balls are too large for the bin");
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
