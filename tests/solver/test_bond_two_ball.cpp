// Parallel bond between two balls (PHYSICS §2 analytic checks): breaking in pure tension, shear,
// bending and twist within 1%, exact axial stiffness, a load just below strength that never
// breaks, and elastic energy returned on unloading.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "tilth/solver/bond.hpp"
#include "tilth/solver/system.hpp"

using namespace tilth::solver;

namespace {

constexpr double kR = 0.01;

BondModel stiff_bond() {
  BondModel m;
  m.kn = 1e9;
  m.ks = 5e8;
  m.sigma_c = 1e5;
  m.tau_c = 6e4;
  m.lambda = 0.8;
  return m;
}

// Two balls along x, a at the origin, b at 2R (touching, no overlap). Both prescribed (inv_m = 0,
// inv_I = 0) so the test drives their relative motion exactly.
struct Pair {
  System sys;
  BondPart* bond = nullptr;
  explicit Pair(const BondModel& m, bool prescribed = true) {
    sys.options.gravity = Vec3::Zero();
    sys.contact.kn = 1e4;
    sys.contact.ks = 1e4;
    sys.contact.mu = 0.5;
    sys.balls.add(Vec3::Zero(), kR, 2650.0);
    sys.balls.add(Vec3(2.0 * kR, 0.0, 0.0), kR, 2650.0);
    if (prescribed) {
      for (std::size_t i = 0; i < 2; ++i) {
        sys.balls.fix_translation(i);
        sys.balls.lock_rotation(i);
      }
      sys.options.dt = 1e-5;
    }
    bond = static_cast<BondPart*>(&sys.add_part(std::make_unique<BondPart>(m)));
    sys.prepare();
    EXPECT_EQ(bond->install(sys), 1u);
    sys.prepare();  // the time step now includes the bond stiffness
  }
  std::size_t pair() const {
    for (std::size_t p = 0; p < sys.pairs().size(); ++p)
      if (bond->is_bonded(sys, p)) return p;
    return sys.pairs().size();
  }
};

struct Peak {
  double value = 0.0;
  bool broke = false;
  std::int64_t steps = 0;
};

// Steps until the bond breaks; returns the largest `measure(loads)` seen while intact.
template <class Measure>
Peak drive_to_break(Pair& s, Measure measure, std::int64_t limit) {
  Peak pk;
  for (std::int64_t k = 0; k < limit; ++k) {
    s.sys.step();
    ++pk.steps;
    const std::size_t p = s.pair();
    if (p == s.sys.pairs().size()) {
      pk.broke = true;
      break;
    }
    pk.value = std::max(pk.value, measure(s.bond->loads(s.sys, p)));
  }
  return pk;
}

double bond_radius(const BondModel& m) { return m.lambda * kR; }
double area(const BondModel& m) { return kPi * std::pow(bond_radius(m), 2); }
double inertia(const BondModel& m) { return 0.25 * kPi * std::pow(bond_radius(m), 4); }

}  // namespace

TEST(BondTwoBall, TensionBreaksAtStrengthTimesAreaWithExactAxialStiffness) {
  const BondModel m = stiff_bond();
  Pair s(m);
  const double v = 1e-3;  // m/s: 1e-8 m per step against a breaking stretch of 1e-4 m
  s.sys.balls.v[1] = Vec3(v, 0.0, 0.0);
  double worst = 0.0;
  const Peak pk = drive_to_break(
      s,
      [&](const BondLoads& L) {
        const double stretch = s.sys.balls.x[1].x() - s.sys.balls.x[0].x() - 2.0 * kR;
        const double expected = -m.kn * area(m) * stretch;
        worst = std::max(worst, std::abs(L.fn - expected) / std::abs(expected));
        return -L.fn;
      },
      100000);
  ASSERT_TRUE(pk.broke);
  EXPECT_NEAR(pk.value, m.sigma_c * area(m), 0.01 * m.sigma_c * area(m));
  EXPECT_LT(worst, 1e-9) << "axial stiffness is k̄n Ā exactly";
  EXPECT_EQ(s.bond->broken(), 1u);
  // Broken for good: pushing the balls back together gives only the linear contact.
  s.sys.balls.v[1] = Vec3(-v, 0.0, 0.0);
  s.sys.run(30000);
  EXPECT_EQ(s.bond->active(s.sys), 0u);
}

TEST(BondTwoBall, ShearBreaksAtShearStrengthTimesArea) {
  const BondModel m = stiff_bond();
  Pair s(m);
  s.sys.balls.v[1] = Vec3(0.0, 1e-3, 0.0);
  const Peak pk = drive_to_break(s, [](const BondLoads& L) { return L.fs.norm(); }, 100000);
  ASSERT_TRUE(pk.broke);
  EXPECT_NEAR(pk.value, m.tau_c * area(m), 0.01 * m.tau_c * area(m));
}

TEST(BondTwoBall, BendingBreaksAtSigmaTimesIOverR) {
  const BondModel m = stiff_bond();
  Pair s(m);
  // Opposite spins about y: pure relative rotation, no shear at the contact point.
  s.sys.balls.w[0] = Vec3(0.0, -0.05, 0.0);
  s.sys.balls.w[1] = Vec3(0.0, 0.05, 0.0);
  const Peak pk = drive_to_break(s, [](const BondLoads& L) { return L.bending.norm(); }, 200000);
  ASSERT_TRUE(pk.broke);
  const double expected = m.sigma_c * inertia(m) / bond_radius(m);
  EXPECT_NEAR(pk.value, expected, 0.01 * expected);
}

TEST(BondTwoBall, TwistBreaksAtTauTimesJOverR) {
  const BondModel m = stiff_bond();
  Pair s(m);
  s.sys.balls.w[0] = Vec3(-0.05, 0.0, 0.0);
  s.sys.balls.w[1] = Vec3(0.05, 0.0, 0.0);
  const Peak pk = drive_to_break(s, [](const BondLoads& L) { return L.twist.norm(); }, 200000);
  ASSERT_TRUE(pk.broke);
  const double expected = m.tau_c * 2.0 * inertia(m) / bond_radius(m);
  EXPECT_NEAR(pk.value, expected, 0.01 * expected);
}

// A ball hanging from a fixed ball by its bond; gravity ramped up to a load of `fraction` of the
// tensile strength, then held. Bond damping (β = 0.7) keeps the ramp quasi-static.
static bool hanging_ball_breaks(double fraction, double& final_fn, double& load) {
  BondModel m = stiff_bond();
  m.kn = 1e8;
  m.ks = 5e7;
  m.sigma_c = 1e3;
  m.damping = DampingMode::CriticalRatio;
  m.beta_n = m.beta_s = 0.7;
  System sys;
  sys.options.gravity = Vec3::Zero();
  sys.contact.kn = 1e4;
  sys.contact.ks = 1e4;
  sys.balls.add(Vec3(0.0, 0.0, 2.0 * kR), kR, 2650.0);  // slot 0, fixed, above
  sys.balls.add(Vec3::Zero(), kR, 2650.0);
  sys.balls.fix_translation(0);
  sys.balls.lock_rotation(0);
  auto* bond = static_cast<BondPart*>(&sys.add_part(std::make_unique<BondPart>(m)));
  sys.prepare();
  bond->install(sys);
  sys.prepare();
  load = fraction * m.sigma_c * kPi * std::pow(m.lambda * kR, 2);
  const double g = load / sys.balls.m[1];
  const std::int64_t ramp = 20000, hold = 20000;
  for (std::int64_t k = 0; k < ramp + hold; ++k) {
    sys.options.gravity = Vec3(0.0, 0.0, -g * std::min(1.0, static_cast<double>(k + 1) / ramp));
    sys.step();
  }
  final_fn = 0.0;
  for (std::size_t p = 0; p < sys.pairs().size(); ++p)
    if (bond->is_bonded(sys, p)) final_fn = bond->loads(sys, p).fn;
  return bond->broken() > 0;
}

TEST(BondTwoBall, LoadJustBelowStrengthNeverBreaksJustAboveDoes) {
  double fn = 0.0, load = 0.0;
  EXPECT_FALSE(hanging_ball_breaks(0.99, fn, load));
  EXPECT_NEAR(-fn, load, 1e-3 * load) << "the bond carries the weight in tension";
  EXPECT_TRUE(hanging_ball_breaks(1.01, fn, load));
}

TEST(BondTwoBall, ElasticEnergyIsReturnedOnUnloading) {
  BondModel m = stiff_bond();
  m.kn = 1e8;
  m.ks = 5e7;
  m.sigma_c = m.tau_c = 1e12;  // never breaks here
  Pair s(m, /*prescribed=*/false);
  s.sys.contact.mu = 0.0;  // frictionless contact: conservative if it ever touches
  // Separating along n plus a sideways slip and opposite spins: every mode of the bond loads.
  s.sys.balls.v[0] = Vec3(-0.01, -0.004, 0.0);
  s.sys.balls.v[1] = Vec3(0.01, 0.004, 0.002);
  s.sys.balls.w[0] = Vec3(0.3, 0.0, -0.5);
  s.sys.balls.w[1] = Vec3(-0.3, 0.2, 0.5);
  // Velocity Verlet's energy error is O(dt^2) and bounded (measured: 4e-3 at the default safety
  // 0.5, 1.6e-4 at 0.1); a smaller step makes the check sharp.
  s.sys.options.dt_safety = 0.1;
  s.sys.prepare();
  const double e0 = s.sys.energy().total() + s.bond->elastic_energy(s.sys);
  const double k0 = s.sys.energy().kinetic + s.sys.energy().rotational;
  double max_bond = 0.0, worst = 0.0;
  for (int k = 0; k < 20000; ++k) {
    s.sys.step();
    const double eb = s.bond->elastic_energy(s.sys);
    max_bond = std::max(max_bond, eb);
    worst = std::max(worst, std::abs(s.sys.energy().total() + eb - e0) / e0);
  }
  EXPECT_GT(max_bond, 0.5 * k0) << "the bond stored a good part of the kinetic energy";
  EXPECT_LT(worst, 5e-4) << "kinetic + bond + contact energy conserved without damping";
  EXPECT_EQ(s.bond->broken(), 0u);
}

TEST(BondTwoBall, BadParametersAreRejectedWithTheirName) {
  BondModel m = stiff_bond();
  m.sigma_c = -1.0;
  try {
    BondPart part(m);
    FAIL() << "negative strength accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("pb_sigma"), std::string::npos) << e.what();
  }
  m = stiff_bond();
  m.tau_c = -5.0;
  EXPECT_THROW(BondPart{m}, std::invalid_argument);
  m = stiff_bond();
  m.lambda = 0.0;
  EXPECT_THROW(BondPart{m}, std::invalid_argument);
}
