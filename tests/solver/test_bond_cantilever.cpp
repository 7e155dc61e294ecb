// A straight chain of bonded balls clamped at one end, loaded at the tip, deflects as an
// Euler–Bernoulli beam: δ = P L³ / (3 E_b I_b), E_b = k̄n (R1 + R2), I_b = Ī (PHYSICS §2).
// For N bonds the discrete chain gives δ (1 − 1/(4N²)) plus a shear term of relative size
// (3/16)(k̄n/k̄s) λ̄²/N², both well under the 5% tolerance for N = 12.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "tilth/solver/bond.hpp"
#include "tilth/solver/system.hpp"

using namespace tilth::solver;

namespace {

// Test-only part: a constant force on one ball (the tip load).
class TipLoad : public ContactPart {
 public:
  TipLoad(std::uint32_t id, Vec3 f) : id_(id), f_(f) {}
  std::string name() const override { return "tip_load"; }
  void add_forces(System& s, ForceSink& sink) override { sink.add_force(0, s.index_of(id_), f_); }

 private:
  std::uint32_t id_;
  Vec3 f_;
};

struct Chain {
  System sys;
  BondPart* bond = nullptr;
  std::uint32_t tip = 0;
  Chain(int bonds, const BondModel& m, double r) {
    sys.options.gravity = Vec3::Zero();
    sys.contact.kn = 1e4;
    sys.contact.ks = 5e3;
    sys.contact.mu = 0.5;
    for (int k = 0; k <= bonds; ++k) sys.balls.add(Vec3(2.0 * r * (1.0 + 1e-7) * k, 0.0, 0.0), r, 1000.0);
    sys.balls.fix_translation(0);
    sys.balls.lock_rotation(0);
    tip = sys.balls.id.back();
    bond = static_cast<BondPart*>(&sys.add_part(std::make_unique<BondPart>(m)));
    sys.prepare();
    EXPECT_EQ(bond->install(sys), static_cast<std::size_t>(bonds));
  }
};

}  // namespace

TEST(BondCantilever, TipDeflectionMatchesEulerBernoulli) {
  const double r = 0.01;
  const int N = 12;
  BondModel m;
  m.kn = 1e8;
  m.ks = 5e7;
  m.lambda = 1.0;
  m.sigma_c = m.tau_c = 1e12;
  Chain c(N, m, r);
  const double P = 1e-3;  // N, small: deflection / length ~ 1e-3 (linear theory)
  c.sys.add_part(std::make_unique<TipLoad>(c.tip, Vec3(0.0, 0.0, -P)));
  c.sys.options.local_damping = 0.7;  // quasi-static: relax to the static deflection
  c.sys.prepare();
  const double L = 2.0 * r * N;
  const double Rb = m.lambda * r;
  const double I = 0.25 * kPi * std::pow(Rb, 4);
  const double E = m.kn * 2.0 * r;
  const double expected = P * L * L * L / (3.0 * E * I);
  double last = 0.0;
  for (int block = 0; block < 100; ++block) {
    c.sys.run(5000);
    const double z = -c.sys.balls.x[c.sys.index_of(c.tip)].z();
    if (block > 4 && std::abs(z - last) < 1e-5 * expected) break;
    last = z;
  }
  const double delta = -c.sys.balls.x[c.sys.index_of(c.tip)].z();
  EXPECT_NEAR(delta, expected, 0.05 * expected) << "δ = " << delta << " m, Euler–Bernoulli " << expected << " m";
  // The discrete chain's own closed form (bending springs k̄n Ī per bond, shear springs k̄s Ā):
  const double discrete = P * std::pow(2.0 * r, 2) / (m.kn * I) * (N * N * N / 3.0 - N / 12.0) +
                          P * N / (m.ks * kPi * Rb * Rb);
  EXPECT_NEAR(delta, discrete, 0.01 * discrete);
  EXPECT_LT(delta / L, 0.01);
  EXPECT_EQ(c.bond->broken(), 0u);
}

TEST(BondCantilever, BondsSurviveNeighbourRebuildsWhileApart) {
  // A chain pulled apart along its axis: its balls move beyond the Verlet range, many rebuilds
  // happen, the bonds stay in the list and hold.
  const double r = 0.01;
  BondModel m;
  m.kn = 1e5;  // soft: large stretch at a moderate force
  m.ks = 5e4;
  m.sigma_c = m.tau_c = 1e12;
  Chain c(4, m, r);
  c.sys.add_part(std::make_unique<TipLoad>(c.tip, Vec3(2.0, 0.0, 0.0)));
  c.sys.options.local_damping = 0.7;
  c.sys.prepare();
  c.sys.run(60000);
  const double gap = (c.sys.balls.x[c.sys.index_of(c.tip)] - c.sys.balls.x[c.sys.index_of(c.tip - 1)]).norm() - 2.0 * r;
  const double stretch = 2.0 / (m.kn * kPi * r * r);
  EXPECT_GT(gap, 2.0 * c.sys.skin()) << "balls are well beyond the list range";
  EXPECT_GT(c.sys.rebuilds(), 3);
  EXPECT_EQ(c.bond->active(c.sys), 4u);
  EXPECT_NEAR(gap, stretch, 0.01 * stretch);
}
