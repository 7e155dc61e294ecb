// Triaxial test scenario (paper Table 2, static); see the header.
#include "tilth/solver/scenarios/triaxial.hpp"

#include <algorithm>
#include <array>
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

[[noreturn]] void bad(const std::string& field, const std::string& what) {
  throw std::invalid_argument("triaxial." + field + ": " + what);
}

}  // namespace

TriaxialSpec::TriaxialSpec() {
  E_c = 1e6;
  porosity = 0.3736;
  bond = default_bond();
  sample_every = 10;
}

BondModel TriaxialSpec::default_bond() {
  return per_area_bond(5e6, 2.5e6, 2e4, 1e4, 1.0);
}

void TriaxialSpec::validate() const {
  validate_common("triaxial");
  if (!(confining > 0.0)) bad("confining", "must be > 0 Pa");
  detail::check_servo_can_hold("triaxial.confining", confining, E_c);
  if (!(strain_rate > 0.0)) bad("strain_rate", "must be > 0 1/s");
  if (!(max_axial_strain > 0.0 && max_axial_strain < 0.3)) bad("max_axial_strain", "must be in (0, 0.3)");
}

TriaxialResult run_triaxial(const TriaxialSpec& sp) {
  sp.validate();
  const auto t0 = std::chrono::steady_clock::now();
  const double W = sp.fidelity == "paper" ? 0.4 : 0.25, H = 2.0 * W;
  const SpecimenSpec ss = detail::static_specimen_spec(sp, Vec3(W, W, H), 0.020, 0.026, 1e6);
  Specimen spc = make_specimen(ss);
  System& s = spc.system;
  s.options.threads = sp.threads;
  TriaxialResult res;
  res.specimen_from_cache = spc.from_cache;
  res.balls = s.balls.size();

  // No gravity in the test (as PFC triaxial tests): the self-weight (about 9 kPa over 0.5 m) would
  // otherwise make the bottom platen carry more than the top and the stress state non-uniform.
  s.options.gravity = Vec3::Zero();
  const double strain_v = sp.strain_rate * 0.5 * H;  // speed of each axial wall
  const EffectSet effects(sp.effects, "triaxial", "triaxial");  // built once, before the loading
  const double c = effects.dashpot(strain_v);
  const ContactModel wall = detail::set_test_contact_law(s, sp, c);
  detail::add_contact_effects(s, sp, effects);

  // Walls: x0, x1, y0, y1 (lateral), z0, z1 (axial). The container's planes are replaced.
  s.walls.clear();
  const std::array<Vec3, 6> inward{Vec3::UnitX(), -Vec3::UnitX(), Vec3::UnitY(), -Vec3::UnitY(), Vec3::UnitZ(), -Vec3::UnitZ()};
  const std::array<const char*, 6> names{"x0", "x1", "y0", "y1", "z0", "z1"};
  for (int k = 0; k < 6; ++k) s.add_wall(Wall::plane(names[k], (k % 2 == 0) ? Vec3::Zero() : Vec3(W, W, H), inward[k], wall));
  const double rmean = detail::mean_radius(s);
  auto extent = [&](int axis) {
    return (s.walls[2 * axis + 1].position - s.walls[2 * axis].position)[axis];
  };
  auto area = [&](int k) {
    const int axis = k / 2;
    return extent((axis + 1) % 3) * extent((axis + 2) % 3);
  };
  std::array<detail::Servo, 6> servo;
  s.options.local_damping = 0.8;
  s.prepare();
  for (int k = 0; k < 6; ++k) {
    servo[k].wall = static_cast<std::size_t>(k);
    servo[k].inward = inward[k];  // a wall moves along its ball-side normal to raise the stress
    servo[k].target = sp.confining;
    servo[k].k = s.effective_wall_material(k).normal_stiffness(rmean, 0.0);
  }
  bool axial_servo = true;
  s.on_before_step([&](System& sys) {
    for (int k = 0; k < (axial_servo ? 6 : 4); ++k) servo[k].update(sys, area(k));
  });
  auto stress = [&](int k) { return servo[k].stress(s, area(k)); };
  std::int64_t settled = 0, n = 0;
  for (; n < sp.consolidation_steps && settled < 200; ++n) {
    s.step();
    bool ok = true;
    for (int k = 0; k < 6; ++k) ok = ok && std::abs(stress(k) - sp.confining) < 0.02 * sp.confining;
    settled = ok ? settled + 1 : 0;
  }
  if (settled < 200) {
    std::ostringstream m;
    m << "triaxial.confining: the servos cannot hold " << sp.confining << " Pa: wall stresses";
    for (int k = 0; k < 6; ++k) m << ' ' << names[k] << '=' << stress(k);
    m << " Pa after consolidation_steps = " << sp.consolidation_steps << " steps";
    throw std::runtime_error(m.str());
  }
  res.steps = n;

  const BondPart* bonds = detail::start_loading(s, sp, c, effects, strain_v, res.bonds);

  // Axial loading.
  axial_servo = false;
  s.walls[4].velocity = Vec3(0.0, 0.0, strain_v);
  s.walls[5].velocity = Vec3(0.0, 0.0, -strain_v);
  const double H0 = extent(2);
  const double V0 = extent(0) * extent(1) * H0;
  const auto nsteps = static_cast<std::int64_t>(std::ceil(sp.max_axial_strain * H0 / (2.0 * strain_v * s.dt())));
  for (std::int64_t q = 1; q <= nsteps; ++q) {
    s.step();
    if (q % sp.sample_every != 0) continue;
    const double lateral = 0.25 * (stress(0) + stress(1) + stress(2) + stress(3));
    const double axial = 0.5 * (stress(4) + stress(5));
    res.axial_strain.push_back(1.0 - extent(2) / H0);
    res.deviator.push_back(axial - lateral);
    res.volumetric_strain.push_back(1.0 - extent(0) * extent(1) * extent(2) / V0);
    res.lateral_stress.push_back(lateral);
  }
  res.steps += nsteps;
  res.dt = s.dt();
  const detail::CurveStats st = detail::curve_stats(res.axial_strain, res.deviator);
  res.peak_deviator = st.peak;
  res.peak_deviator_se = st.peak_se;
  res.peak_strain = st.peak_x;
  res.young_modulus = st.secant_half_peak;
  for (std::size_t i = 0; i < res.deviator.size(); ++i) {
    if (res.deviator[i] >= 0.5 * st.peak && res.axial_strain[i] > 0.0) {
      res.poisson_ratio = (res.axial_strain[i] - res.volumetric_strain[i]) / (2.0 * res.axial_strain[i]);
      break;
    }
  }
  res.inertial_number = sp.strain_rate * 2.0 * rmean * std::sqrt(ss.density / sp.confining);
  res.quasi_static = res.inertial_number < kQuasiStaticInertialLimit;
  res.bonds_broken_fraction = detail::broken_fraction(bonds);
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!sp.keep_series) {
    res.axial_strain.clear();
    res.deviator.clear();
    res.volumetric_strain.clear();
    res.lateral_stress.clear();
  }
  return res;
}

}  // namespace tilth::solver
