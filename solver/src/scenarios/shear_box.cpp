// Direct shear box scenario (paper Table 1); see the header for the procedure and observables.
#include "tilth/solver/scenarios/shear_box.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "../specimen/servo.hpp"
#include "../specimen/servo_limit.hpp"
#include "../specimen/static_test_setup.hpp"
#include "../specimen/static_test_stats.hpp"
#include "tilth/solver/specimen.hpp"

namespace tilth::solver {

namespace {

constexpr double kL = 0.2;   // box side [m]
constexpr double kH = 0.08;  // two halves of 40 mm

[[noreturn]] void bad(const std::string& field, const std::string& what) {
  throw std::invalid_argument("shear_box." + field + ": " + what);
}

void radii(const std::string& fidelity, double& rmin, double& rmax) {
  if (fidelity == "paper") {
    rmin = 5.156e-3;  // N = round(0.6 x box / mean ball volume) = 2016, the paper's count
    rmax = 6.961e-3;
  } else {
    rmin = 7.5e-3;
    rmax = 10.1e-3;
  }
}

}  // namespace

ShearBoxSpec::ShearBoxSpec() {
  E_c = 2.2e6;
  porosity = 0.40;
  bond = default_bond();
  sample_every = 20;
}

BondModel ShearBoxSpec::default_bond() {
  return per_area_bond(2e6, 1e6, 2e4, 1e4, 0.5);
}

void ShearBoxSpec::validate() const {
  validate_common("shear_box");
  if (!(normal_stress > 0.0)) bad("normal_stress", "must be > 0 Pa");
  detail::check_servo_can_hold("shear_box.normal_stress", normal_stress, E_c);
  if (!(shear_velocity > 0.0)) bad("shear_velocity", "must be > 0 m/s");
  if (!(max_displacement > 0.0 && max_displacement < 0.25 * kL)) bad("max_displacement", "must be in (0, 0.05) m");
}

ShearBoxResult run_shear_box(const ShearBoxSpec& sp) {
  sp.validate();
  const auto t0 = std::chrono::steady_clock::now();
  double r_min = 0.0, r_max = 0.0;
  radii(sp.fidelity, r_min, r_max);
  const SpecimenSpec ss = detail::static_specimen_spec(sp, Vec3(kL, kL, kH), r_min, r_max, 2.2e6);
  Specimen spc = make_specimen(ss);
  System& s = spc.system;
  s.options.threads = sp.threads;
  ShearBoxResult res;
  res.specimen_from_cache = spc.from_cache;
  res.balls = s.balls.size();
  const EffectSet effects(sp.effects, "shear_box", "shear_box");  // built once, before the loading
  const double c = effects.dashpot(sp.shear_velocity);
  const ContactModel wall = detail::set_test_contact_law(s, sp, c);
  detail::add_contact_effects(s, sp, effects);

  // Walls: the lower half (bottom plane + four quads) moves; the upper half and the plate do not
  // (the plate only along z, by its servo).
  s.walls.clear();
  const double e = 0.02 * kL, h = 0.5 * kH;
  auto quad_x = [&](double x, double z0, double z1) {
    return TriangleMesh::quad(Vec3(x, -e, z0), Vec3(x, kL + e, z0), Vec3(x, kL + e, z1), Vec3(x, -e, z1));
  };
  auto quad_y = [&](double y, double z0, double z1) {
    return TriangleMesh::quad(Vec3(-e, y, z0), Vec3(kL + e, y, z0), Vec3(kL + e, y, z1), Vec3(-e, y, z1));
  };
  std::vector<std::size_t> lower, upper;
  lower.push_back(s.add_wall(Wall::plane("lower.bottom", Vec3::Zero(), Vec3::UnitZ(), wall)));
  lower.push_back(s.add_wall(Wall::from_mesh("lower.x0", quad_x(0.0, -e, h), wall)));
  lower.push_back(s.add_wall(Wall::from_mesh("lower.x1", quad_x(kL, -e, h), wall)));
  lower.push_back(s.add_wall(Wall::from_mesh("lower.y0", quad_y(0.0, -e, h), wall)));
  lower.push_back(s.add_wall(Wall::from_mesh("lower.y1", quad_y(kL, -e, h), wall)));
  upper.push_back(s.add_wall(Wall::from_mesh("upper.x0", quad_x(0.0, h, 2.0 * kH), wall)));
  upper.push_back(s.add_wall(Wall::from_mesh("upper.x1", quad_x(kL, h, 2.0 * kH), wall)));
  upper.push_back(s.add_wall(Wall::from_mesh("upper.y0", quad_y(0.0, h, 2.0 * kH), wall)));
  upper.push_back(s.add_wall(Wall::from_mesh("upper.y1", quad_y(kL, h, 2.0 * kH), wall)));
  double ztop = 0.0;
  for (std::size_t i = 0; i < s.balls.size(); ++i) ztop = std::max(ztop, s.balls.x[i].z() + s.balls.r[i]);
  const double rmean = detail::mean_radius(s);
  const std::size_t plate = s.add_wall(Wall::plane("plate", Vec3(0.0, 0.0, std::min(ztop, kH)), -Vec3::UnitZ(), wall));
  upper.push_back(plate);
  const double area = kL * kL;

  // Consolidation under σ_n.
  s.options.local_damping = 0.8;
  s.prepare();
  detail::Servo servo;
  servo.wall = plate;
  servo.inward = -Vec3::UnitZ();
  servo.target = sp.normal_stress;
  servo.k = s.effective_wall_material(plate).normal_stiffness(rmean, 0.0);
  s.on_before_step([&](System& sys) { servo.update(sys, area); });
  std::int64_t settled = 0, k = 0;
  for (; k < sp.consolidation_steps && settled < 200; ++k) {
    s.step();
    const double sig = servo.stress(s, area);
    settled = std::abs(sig - sp.normal_stress) < 0.02 * sp.normal_stress ? settled + 1 : 0;
  }
  if (settled < 200) {
    std::ostringstream m;
    m << "shear_box.normal_stress: the servo cannot hold " << sp.normal_stress << " Pa: the plate carries "
      << servo.stress(s, area) << " Pa after consolidation_steps = " << sp.consolidation_steps << " steps";
    throw std::runtime_error(m.str());
  }
  res.steps = k;

  const BondPart* bonds = detail::start_loading(s, sp, c, effects, sp.shear_velocity, res.bonds);

  // Shear.
  for (std::size_t w : lower) s.walls[w].velocity = Vec3(sp.shear_velocity, 0.0, 0.0);
  const double z0 = s.walls[plate].position.z();
  const double t_start = s.time();
  const auto nsteps = static_cast<std::int64_t>(std::ceil(sp.max_displacement / (sp.shear_velocity * s.dt())));
  for (std::int64_t q = 1; q <= nsteps; ++q) {
    s.step();
    if (q % sp.sample_every != 0) continue;
    double fx = 0.0;
    for (std::size_t w : upper) fx += s.walls[w].force.x();
    res.displacement.push_back(sp.shear_velocity * (s.time() - t_start));
    res.shear_stress.push_back(fx / area);
    res.normal_stress.push_back(servo.stress(s, area));
    res.dilation.push_back(s.walls[plate].position.z() - z0);
  }
  res.steps += nsteps;
  res.dt = s.dt();
  const detail::CurveStats st = detail::curve_stats(res.displacement, res.shear_stress);
  res.peak_shear = st.peak;
  res.peak_shear_se = st.peak_se;
  res.peak_displacement = st.peak_x;
  res.residual_shear = st.residual;
  res.residual_shear_se = st.residual_se;
  res.shear_stiffness = st.secant_half_peak;
  res.inertial_number = sp.shear_velocity / 10.0 * std::sqrt(ss.density / sp.normal_stress);
  res.quasi_static = res.inertial_number < kQuasiStaticInertialLimit;
  res.bonds_broken_fraction = detail::broken_fraction(bonds);
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!sp.keep_series) {
    res.displacement.clear();
    res.shear_stress.clear();
    res.normal_stress.clear();
    res.dilation.clear();
  }
  return res;
}

MohrCoulombFit fit_mohr_coulomb(const std::vector<double>& sigma, const std::vector<double>& tau,
                                const std::vector<double>& tau_se) {
  const std::size_t n = sigma.size();
  if (n < 2 || tau.size() != n || tau_se.size() != n)
    throw std::invalid_argument("fit_mohr_coulomb: need >= 2 points with equal-length sigma, tau, tau_se");
  // Weighted least squares; the weights' scale is set from the scatter (reduced chi^2) when n > 2.
  double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double w = tau_se[i] > 0.0 ? 1.0 / (tau_se[i] * tau_se[i]) : 1.0;
    sw += w;
    sx += w * sigma[i];
    sy += w * tau[i];
    sxx += w * sigma[i] * sigma[i];
    sxy += w * sigma[i] * tau[i];
  }
  const double det = sw * sxx - sx * sx;
  if (!(det > 0.0)) throw std::invalid_argument("fit_mohr_coulomb: the normal stresses must differ");
  MohrCoulombFit f;
  f.slope = (sw * sxy - sx * sy) / det;
  f.cohesion = (sy - f.slope * sx) / sw;
  double chi2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double w = tau_se[i] > 0.0 ? 1.0 / (tau_se[i] * tau_se[i]) : 1.0;
    const double r = tau[i] - f.cohesion - f.slope * sigma[i];
    chi2 += w * r * r;
  }
  const double scale = n > 2 ? std::max(1.0, chi2 / static_cast<double>(n - 2)) : 1.0;
  f.slope_se = std::sqrt(scale * sw / det);
  f.cohesion_se = std::sqrt(scale * sxx / det);
  f.phi_deg = std::atan(f.slope) * 180.0 / kPi;
  f.phi_se_deg = f.slope_se / (1.0 + f.slope * f.slope) * 180.0 / kPi;
  return f;
}

}  // namespace tilth::solver
