// Shear-box and triaxial scenario files: strict parsing, the stress x seed series, curves as CSV,
// per-stress summaries and the Mohr–Coulomb line (see static_scenario.hpp).
#include "tilth/solver/scenarios/static_scenario.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>

#include "../json_reader.hpp"

namespace tilth::solver {

namespace {

using nlohmann::json;
using detail::ObjectReader;

// Reads the stress list: either the single field or the list field (not both).
std::vector<double> read_stresses(ObjectReader& r, const std::string& one, const std::string& many) {
  if (r.has(one) && r.has(many)) r.fail(r.field(many), "give either \"" + one + "\" or \"" + many + "\", not both");
  std::vector<double> v;
  if (r.has(one)) {
    v.push_back(r.positive(one));
  } else if (r.has(many)) {
    v = r.numbers(many);
    if (v.empty()) r.fail(r.field(many), "expected at least one stress");
    for (double x : v)
      if (!(x > 0.0)) r.fail(r.field(many), "every stress must be > 0 Pa");
  } else {
    r.fail(r.field(one), "required field is missing (or give \"" + many + "\")");
  }
  return v;
}

std::vector<std::uint64_t> read_seeds(ObjectReader& r) {
  if (r.has("seed") && r.has("seeds")) r.fail(r.field("seeds"), "give either \"seed\" or \"seeds\", not both");
  if (!r.has("seeds")) return {static_cast<std::uint64_t>(r.integer("seed", 1, 0))};
  const json& a = r.array("seeds");
  if (a.empty()) r.fail(r.field("seeds"), "expected at least one seed");
  std::vector<std::uint64_t> out;
  for (const auto& e : a) {
    if (!e.is_number_integer() || e.get<std::int64_t>() < 0) r.fail(r.field("seeds"), "expected non-negative integers");
    const auto s = static_cast<std::uint64_t>(e.get<std::int64_t>());
    for (auto t : out)
      if (t == s) r.fail(r.field("seeds"), "seed " + std::to_string(s) + " is listed twice");
    out.push_back(s);
  }
  return out;
}

void read_physics(ObjectReader& r, StaticTestSpec& s, const std::filesystem::path& base, const std::string& source,
                  const std::string& kind) {
  s.fidelity = r.string("fidelity", s.fidelity);
  if (s.fidelity != "reduced" && s.fidelity != "paper")
    r.fail(r.field("fidelity"), "expected \"reduced\" or \"paper\" (got \"" + s.fidelity + "\")");
  s.threads = static_cast<int>(r.integer("threads", 1, 1));
  if (r.has("contact")) {
    ObjectReader c = r.object("contact");
    s.E_c = c.positive("E_c", s.E_c);
    s.kappa = c.positive("kappa", s.kappa);
    s.mu = c.non_negative("mu", s.mu);
    c.finish();
  }
  if (r.has("soil")) {
    ObjectReader c = r.object("soil");
    if (c.has("porosity")) {
      s.porosity = c.number("porosity");
      if (!(s.porosity > 0.0 && s.porosity < 1.0)) c.fail(c.field("porosity"), "must lie in (0, 1) (got " + std::to_string(s.porosity) + ")");
    }
    s.density = c.positive("density", 0.0) ;
    c.finish();
  }
  if (r.has("bonds")) {
    ObjectReader b = r.object("bonds");
    s.bonded = b.boolean("enabled", true);
    BondModel& m = s.bond;
    if (b.has("E") && (b.has("kn") || b.has("ks")))
      b.fail(b.field("E"), "give the bond stiffness either as \"kn\"/\"ks\" [Pa/m] or as \"E\"/\"kappa\", not both");
    if (b.has("E")) {
      m.stiffness = BondModel::Stiffness::Modulus;
      m.E = b.positive("E");
      m.kappa = b.positive("kappa", 2.0);
    } else {
      m.kn = b.positive("kn", m.kn);
      m.ks = b.positive("ks", m.ks);
    }
    m.sigma_c = b.non_negative("sigma_c", m.sigma_c);
    m.tau_c = b.non_negative("tau_c", m.tau_c);
    m.lambda = b.positive("lambda", m.lambda);
    m.install_gap = b.non_negative("install_gap", m.install_gap);
    b.finish();
  }
  if (r.has("effects")) s.effects = read_effect_blocks(r.raw("effects"), source, kind);
  std::string cache;
  if (r.has("specimen")) {
    ObjectReader p = r.object("specimen");
    s.specimen_method = p.string("method", s.specimen_method);
    if (s.specimen_method != "grow" && s.specimen_method != "pour")
      p.fail(p.field("method"), "expected \"grow\" or \"pour\" (got \"" + s.specimen_method + "\")");
    cache = p.string("cache_dir", "");
    p.finish();
  }
  // Settled specimens are reused by every later run with the same inputs and seed.
  if (!cache.empty())
    s.cache_dir = std::filesystem::path(cache).is_absolute() ? cache : (base / cache).string();
  else if (const char* e = std::getenv("TILTH_SPECIMEN_CACHE"))
    s.cache_dir = e;
  else
    s.cache_dir = (std::filesystem::temp_directory_path() / "tilth-specimens").string();
}

void read_common_test(ObjectReader& t, StaticTestSpec& s) {
  s.consolidation_steps = t.integer("consolidation_steps", s.consolidation_steps, 1);
  s.sample_every = t.integer("sample_every", s.sample_every, 1);
}

std::string stress_tag(double stress) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.0f", stress);
  return buf;
}

struct Summary {
  double mean = 0.0, se = 0.0;
};

// Mean over seeds; SE from the seeds (n >= 2) or the within-run SE of the single run.
Summary summarise(const std::vector<double>& v, const std::vector<double>& within_se) {
  Summary s;
  const auto n = static_cast<double>(v.size());
  for (double x : v) s.mean += x / n;
  if (v.size() == 1) {
    s.se = within_se[0];
    return s;
  }
  double ss = 0.0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.se = std::sqrt(ss / (n - 1.0) / n);
  return s;
}

// τ = c + σ tan φ on (σ, τ ± se): fit_mohr_coulomb plus 95% intervals.
json mohr_coulomb_json(const std::vector<double>& sigma, const std::vector<double>& tau, const std::vector<double>& se) {
  const MohrCoulombFit f = fit_mohr_coulomb(sigma, tau, se);
  const int dof = static_cast<int>(sigma.size()) - 2;
  const double t = student_t95(dof);
  return {{"cohesion_Pa", f.cohesion}, {"cohesion_se_Pa", f.cohesion_se}, {"cohesion_ci95_Pa", t * f.cohesion_se},
          {"phi_deg", f.phi_deg}, {"phi_se_deg", f.phi_se_deg}, {"phi_ci95_deg", t * f.phi_se_deg},
          {"slope", f.slope}, {"points", sigma.size()}, {"dof", dof}, {"t95", t}};
}

// Triaxial peaks: σ1 = σ3 N + 2 c sqrt(N), N = tan²(45° + φ/2); a line σ1(σ3), then c and φ with
// intervals by the delta method.
json triaxial_mohr_coulomb_json(const std::vector<double>& s3, const std::vector<double>& q, const std::vector<double>& se) {
  std::vector<double> s1(s3.size());
  for (std::size_t i = 0; i < s3.size(); ++i) s1[i] = s3[i] + q[i];
  const MohrCoulombFit f = fit_mohr_coulomb(s3, s1, se);  // slope = N, cohesion = intercept
  if (!(f.slope > 1.0)) return {{"note", "σ1/σ3 slope <= 1: no positive friction angle"}, {"slope", f.slope}};
  const double N = f.slope, sq = std::sqrt(N);
  const double phi = 2.0 * std::atan(sq) - 0.5 * kPi;                  // radians
  const double dphi_dN = 1.0 / (sq * (1.0 + N));                        // d(2 atan sqrt N)/dN
  const double c = f.cohesion / (2.0 * sq);
  const double dc_db = 1.0 / (2.0 * sq), dc_dN = -f.cohesion / (4.0 * N * sq);
  const double c_se = std::sqrt(dc_db * dc_db * f.cohesion_se * f.cohesion_se + dc_dN * dc_dN * f.slope_se * f.slope_se);
  const double phi_se = dphi_dN * f.slope_se * 180.0 / kPi;
  const int dof = static_cast<int>(s3.size()) - 2;
  const double t = student_t95(dof);
  return {{"cohesion_Pa", c}, {"cohesion_se_Pa", c_se}, {"cohesion_ci95_Pa", t * c_se}, {"phi_deg", phi * 180.0 / kPi},
          {"phi_se_deg", phi_se}, {"phi_ci95_deg", t * phi_se}, {"points", s3.size()}, {"dof", dof}, {"t95", t},
          {"note", "from the peaks, sigma1 = sigma3 N + 2 c sqrt(N); c's interval ignores the N-intercept covariance"}};
}

void write_csv(const std::string& path, const std::vector<std::string>& names, const std::vector<const std::vector<double>*>& cols) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write " + path);
  for (std::size_t k = 0; k < names.size(); ++k) f << (k ? "," : "") << names[k];
  f << "\n" << std::setprecision(10);
  const std::size_t n = cols.front()->size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < cols.size(); ++k) f << (k ? "," : "") << (*cols[k])[i];
    f << "\n";
  }
  if (!f) throw std::runtime_error("cannot write " + path);
}

}  // namespace

bool is_static_scenario(const json& j) {
  if (!j.is_object() || !j.contains("kind") || !j.at("kind").is_string()) return false;
  const std::string k = j.at("kind").get<std::string>();
  return k == "shear_box" || k == "triaxial";
}

double student_t95(int dof) {
  if (dof <= 0) return boost::math::quantile(boost::math::normal_distribution<double>(), 0.975);
  return boost::math::quantile(boost::math::students_t_distribution<double>(dof), 0.975);
}

StaticScenario parse_static_scenario(const json& j, const std::string& source) {
  StaticScenario sc;
  sc.source = source;
  ObjectReader r(j, source, "");
  sc.kind = r.string("kind");
  if (sc.kind != "shear_box" && sc.kind != "triaxial")
    r.fail("kind", "expected \"shear_box\" or \"triaxial\" (got \"" + sc.kind + "\")");
  sc.name = r.string("name", std::filesystem::path(source).stem().string());
  r.string("description", "");
  const std::filesystem::path base = std::filesystem::path(source).parent_path();
  sc.seeds = read_seeds(r);
  StaticTestSpec* common = nullptr;
  if (sc.kind == "shear_box") {
    common = &sc.shear_box;
    sc.stresses = read_stresses(r, "normal_stress_Pa", "normal_stresses_Pa");
  } else {
    common = &sc.triaxial;
    sc.stresses = read_stresses(r, "confining_Pa", "confining_stresses_Pa");
  }
  read_physics(r, *common, base, source, sc.kind);
  if (r.has("test")) {
    ObjectReader t = r.object("test");
    read_common_test(t, *common);
    if (sc.kind == "shear_box") {
      sc.shear_box.shear_velocity = t.positive("shear_velocity_m_s", sc.shear_box.shear_velocity);
      sc.shear_box.max_displacement = t.positive("max_displacement_m", sc.shear_box.max_displacement);
    } else {
      sc.triaxial.strain_rate = t.positive("strain_rate_1_s", sc.triaxial.strain_rate);
      sc.triaxial.max_axial_strain = t.positive("max_axial_strain", sc.triaxial.max_axial_strain);
    }
    t.finish();
  }
  r.finish();
  // The test's own checks (ranges, the servo limit at every stress), named under the file.
  try {
    for (double s : sc.stresses) {
      if (sc.kind == "shear_box") {
        ShearBoxSpec b = sc.shear_box;
        b.normal_stress = s;
        b.validate();
      } else {
        TriaxialSpec t = sc.triaxial;
        t.confining = s;
        t.validate();
      }
    }
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(source + ": " + e.what());
  }
  return sc;
}

json run_static_scenario(const StaticScenario& sc, const StaticRunSettings& settings, std::ostream* log) {
  const bool shear = sc.kind == "shear_box";
  if (!settings.out_dir.empty()) std::filesystem::create_directories(settings.out_dir);
  json out = {{"scenario", sc.name}, {"kind", sc.kind}, {"source", sc.source}, {"seeds", sc.seeds},
              {"quasi_static_limit", kQuasiStaticInertialLimit}};
  out["fidelity"] = shear ? sc.shear_box.fidelity : sc.triaxial.fidelity;
  out["specimen_method"] = shear ? sc.shear_box.specimen_method : sc.triaxial.specimen_method;
  json runs = json::array(), per_stress = json::array();
  std::vector<double> peaks, peak_ses, residuals, residual_ses;
  double wall = 0.0;
  bool all_quasi_static = true;
  for (double stress : sc.stresses) {
    std::vector<double> pk, pk_se, rs, rs_se, E, nu;
    for (std::uint64_t seed : sc.seeds) {
      json run = {{"stress_Pa", stress}, {"seed", seed}};
      const std::string csv = sc.kind + "_" + stress_tag(stress) + "Pa_seed" + std::to_string(seed) + ".csv";
      // What both tests' results share, and the curve as CSV and (optionally) in the JSON.
      auto record = [&](const auto& res, const std::vector<std::string>& names,
                        const std::vector<const std::vector<double>*>& cols) {
        run.update({{"inertial_number", res.inertial_number}, {"quasi_static", res.quasi_static},
                    {"bonds_broken_fraction", res.bonds_broken_fraction}, {"balls", res.balls}, {"bonds", res.bonds},
                    {"steps", res.steps}, {"dt_s", res.dt}, {"wall_s", res.wall_s},
                    {"specimen_from_cache", res.specimen_from_cache}});
        all_quasi_static = all_quasi_static && res.quasi_static;
        wall += res.wall_s;
        if (!settings.out_dir.empty()) {
          write_csv((std::filesystem::path(settings.out_dir) / csv).string(), names, cols);
          run["curve_csv"] = csv;
        }
        if (settings.with_series)
          for (std::size_t k = 0; k < names.size(); ++k) run["series"][names[k]] = *cols[k];
      };
      auto configure = [&](auto spec) {
        spec.seed = seed;
        if (settings.threads > 0) spec.threads = settings.threads;
        return spec;
      };
      if (shear) {
        ShearBoxSpec s = configure(sc.shear_box);
        s.normal_stress = stress;
        const ShearBoxResult res = run_shear_box(s);
        pk.push_back(res.peak_shear);
        pk_se.push_back(res.peak_shear_se);
        rs.push_back(res.residual_shear);
        rs_se.push_back(res.residual_shear_se);
        run.update({{"peak_shear_Pa", res.peak_shear}, {"peak_shear_se_within_run_Pa", res.peak_shear_se},
                    {"peak_displacement_m", res.peak_displacement}, {"residual_shear_Pa", res.residual_shear},
                    {"residual_shear_se_within_run_Pa", res.residual_shear_se}, {"shear_stiffness_Pa_m", res.shear_stiffness}});
        record(res, {"displacement_m", "shear_stress_Pa", "normal_stress_Pa", "dilation_m"},
               {&res.displacement, &res.shear_stress, &res.normal_stress, &res.dilation});
        if (log)
          *log << sc.name << ": sigma_n " << stress << " Pa, seed " << seed << ": peak tau " << res.peak_shear
               << " Pa at " << res.peak_displacement * 1e3 << " mm, residual " << res.residual_shear << " Pa, I = "
               << res.inertial_number << ", " << res.balls << " balls, " << res.wall_s << " s" << std::endl;
      } else {
        TriaxialSpec s = configure(sc.triaxial);
        s.confining = stress;
        const TriaxialResult res = run_triaxial(s);
        pk.push_back(res.peak_deviator);
        pk_se.push_back(res.peak_deviator_se);
        E.push_back(res.young_modulus);
        nu.push_back(res.poisson_ratio);
        run.update({{"peak_deviator_Pa", res.peak_deviator}, {"peak_deviator_se_within_run_Pa", res.peak_deviator_se},
                    {"peak_axial_strain", res.peak_strain}, {"young_modulus_Pa", res.young_modulus},
                    {"poisson_ratio", res.poisson_ratio}});
        record(res, {"axial_strain", "deviator_Pa", "volumetric_strain", "lateral_stress_Pa"},
               {&res.axial_strain, &res.deviator, &res.volumetric_strain, &res.lateral_stress});
        if (log)
          *log << sc.name << ": sigma_3 " << stress << " Pa, seed " << seed << ": peak q " << res.peak_deviator
               << " Pa at eps_a " << res.peak_strain << ", E50 " << res.young_modulus << " Pa, nu " << res.poisson_ratio
               << ", I = " << res.inertial_number << ", " << res.balls << " balls, " << res.wall_s << " s" << std::endl;
      }
      runs.push_back(run);
    }
    const Summary p = summarise(pk, pk_se);
    json st = {{"stress_Pa", stress}, {"seeds", sc.seeds.size()}, {"se_source", sc.seeds.size() > 1 ? "seeds" : "within_run"}};
    peaks.push_back(p.mean);
    peak_ses.push_back(p.se);
    if (shear) {
      const Summary q = summarise(rs, rs_se);
      residuals.push_back(q.mean);
      residual_ses.push_back(q.se);
      st.update({{"peak_shear_Pa", p.mean}, {"peak_shear_se_Pa", p.se}, {"residual_shear_Pa", q.mean},
                 {"residual_shear_se_Pa", q.se}});
    } else {
      const Summary e = summarise(E, std::vector<double>(E.size(), 0.0));
      const Summary v = summarise(nu, std::vector<double>(nu.size(), 0.0));
      st.update({{"peak_deviator_Pa", p.mean}, {"peak_deviator_se_Pa", p.se}, {"young_modulus_Pa", e.mean},
                 {"young_modulus_se_Pa", e.se}, {"poisson_ratio", v.mean}, {"poisson_ratio_se", v.se},
                 {"young_modulus_over_E_c", e.mean / sc.triaxial.E_c}});
    }
    per_stress.push_back(st);
  }
  out["runs"] = runs;
  out["stresses"] = per_stress;
  out["all_quasi_static"] = all_quasi_static;
  out["wall_s"] = wall;
  if (sc.stresses.size() >= 2) {
    if (shear) {
      out["mohr_coulomb"] = {{"peak", mohr_coulomb_json(sc.stresses, peaks, peak_ses)},
                             {"residual", mohr_coulomb_json(sc.stresses, residuals, residual_ses)}};
    } else {
      out["mohr_coulomb"] = {{"peak", triaxial_mohr_coulomb_json(sc.stresses, peaks, peak_ses)}};
    }
    // With one seed the stated errors are the within-run ones; with two stresses nothing is left
    // to check them against, so the intervals are far too narrow: say so.
    if (sc.seeds.size() == 1 && sc.stresses.size() == 2)
      for (auto& fit : out["mohr_coulomb"])
        fit["warning"] = "one seed and two stresses: the intervals rest on the within-run errors alone, which leave out "
                         "the seed-to-seed noise; list several seeds or more stresses";
    const json& m = out["mohr_coulomb"]["peak"];
    if (log && m.contains("phi_deg"))
      *log << sc.name << ": sigma-tau line (peaks, " << m["points"].get<std::size_t>() << " stresses, "
           << (sc.seeds.size() > 1 ? "seed-to-seed" : "within-run") << " errors): c = " << m["cohesion_Pa"].get<double>()
           << " +/- " << m["cohesion_ci95_Pa"].get<double>() << " Pa, phi = " << m["phi_deg"].get<double>() << " +/- "
           << m["phi_ci95_deg"].get<double>() << " deg (95%)" << (m.contains("warning") ? "; WARNING: " : "")
           << (m.contains("warning") ? m["warning"].get<std::string>() : "") << std::endl;
  }
  if (!settings.out_dir.empty()) {
    const auto path = std::filesystem::path(settings.out_dir) / "result.json";
    std::ofstream f(path);
    f << out.dump(2) << "\n";
    if (!f) throw std::runtime_error("cannot write " + path.string());
  }
  return out;
}

}  // namespace tilth::solver
