// PHYSICS §5: energy of an undamped, frictionless packing is conserved to O(dt^2); momentum of
// colliding balls is conserved (see also test_impact).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "helpers.hpp"
#include "tilth/solver/insertion.hpp"

using namespace tilth::solver;
using namespace tilth::solver::testing;

namespace {

// A dense random gas of 200 balls bouncing in a closed box, no gravity, no friction, no damping.
// Returns the largest relative energy drift over the run.
double energy_drift(double dt, double duration, std::uint64_t seed) {
  System s;
  s.contact = linear(2e4, 1e4, 0.0);
  s.options.gravity.setZero();
  s.options.dt = dt;
  s.add_box(Vec3(0, 0, 0), Vec3(0.2, 0.2, 0.2), s.contact, false);
  InsertionRegion reg;
  reg.lo = Vec3(0, 0, 0);
  reg.hi = Vec3(0.2, 0.2, 0.2);
  reg.count = 200;
  reg.sizes = SizeDistribution::uniform(0.01, 0.013);
  reg.density = 2000;
  reg.seed = seed;
  insert_random(s.balls, reg);
  std::mt19937_64 rng(seed + 100);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (auto& v : s.balls.v) v = Vec3(u(rng), u(rng), u(rng));
  s.prepare();
  const double e0 = s.energy().total();
  double worst = 0.0;
  const auto steps = static_cast<std::int64_t>(std::llround(duration / dt));
  for (std::int64_t k = 0; k < steps; ++k) {
    s.step();
    worst = std::max(worst, std::abs(s.energy().total() - e0) / e0);
  }
  EXPECT_GT(s.touching_pairs(), 0u);
  return worst;
}

}  // namespace

TEST(Conservation, EnergyDriftShrinksAsDtSquared) {
  // Chaotic trajectories differ between time steps, so the bound is averaged over three packings
  // and the order is the slope of log(drift) against log(dt) over four steps.
  const double dt0 = 1.0e-4;  // m = 0.008 kg, kn = 2e4: sqrt(m/kn) = 6.3e-4 s
  std::vector<double> lx, ly;
  for (double f : {1.0, 0.5, 0.25, 0.125}) {
    double drift = 0.0;
    for (std::uint64_t seed : {7u, 8u, 9u}) drift += energy_drift(dt0 * f, 0.1, seed) / 3.0;
    lx.push_back(std::log(dt0 * f));
    ly.push_back(std::log(drift));
  }
  EXPECT_LT(std::exp(ly[0]), 0.02);
  const double mx = (lx[0] + lx[1] + lx[2] + lx[3]) / 4, my = (ly[0] + ly[1] + ly[2] + ly[3]) / 4;
  double sxy = 0, sxx = 0;
  for (int k = 0; k < 4; ++k) {
    sxy += (lx[k] - mx) * (ly[k] - my);
    sxx += (lx[k] - mx) * (lx[k] - mx);
  }
  const double order = sxy / sxx;
  EXPECT_NEAR(order, 2.0, 0.3);
  // and each halving shrinks the bound (by about 4)
  for (int k = 0; k < 3; ++k) EXPECT_GT(ly[k] - ly[k + 1], std::log(2.5)) << k;
}
