// The Gaussian-process emulator against functions whose values are known: it interpolates a
// smooth response within its stated uncertainty, learns a noise no run reports as its nugget,
// passes its own leave-one-out check when sound and points at the runs it cannot explain, and
// refuses a design too small for its inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tilth/calibration/emulator/gaussian_process.hpp"
#include "tilth/calibration/fit/optimisers.hpp"

using namespace tilth::calibration;

namespace {

double response(const std::vector<double>& x) { return 100.0 + 30.0 * std::sin(3.0 * x[0]) + 20.0 * x[1] * x[1]; }

struct Design {
  std::vector<std::vector<double>> x;
  std::vector<double> y, noise;
};

Design noisy_design(std::size_t n, double sd, std::uint64_t seed, double stated_sd = 0.0) {
  Design d;
  d.x = latin_hypercube(n, 2, seed);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  for (const auto& x : d.x) {
    d.y.push_back(response(x) + sd * N(rng));
    d.noise.push_back(stated_sd * stated_sd);
  }
  return d;
}

}  // namespace

TEST(GaussianProcess, InterpolatesASmoothResponseWithinItsStatedUncertainty) {
  const Design d = noisy_design(40, 0.0, 3);
  const auto gp = GaussianProcess::fit(d.x, d.y, d.noise);
  int within = 0, total = 0;
  double worst = 0.0;
  for (const auto& x : sobol_points(200, 2)) {
    const auto p = gp.predict(x);
    const double err = std::fabs(p.mean - response(x));
    worst = std::max(worst, err);
    within += err <= 3.0 * std::sqrt(p.variance) + 1e-6;
    ++total;
  }
  // A 40-run design resolves this response to well under 1% of its 50-unit range.
  EXPECT_LT(worst, 0.5);
  EXPECT_GE(within, 0.95 * total);
  // Noise-free runs: no nugget worth the name.
  EXPECT_LT(std::sqrt(gp.nugget_variance()), 0.05);
}

TEST(GaussianProcess, LearnsTheScatterNoRunReportsAsItsNugget) {
  const double sd = 2.0;
  double sum = 0.0;
  const int draws = 6;
  for (int s = 0; s < draws; ++s) {
    const Design d = noisy_design(60, sd, 100 + s);
    const auto gp = GaussianProcess::fit(d.x, d.y, d.noise);
    sum += std::sqrt(gp.nugget_variance());
    const auto loo = gp.leave_one_out();
    EXPECT_TRUE(loo.passed) << "rms " << loo.rms;
    EXPECT_GT(loo.rms, 0.6);
    EXPECT_LT(loo.rms, 1.5);
    // The mean at a fresh point is far closer to the truth than one run is (it averages runs).
    const std::vector<double> x = {0.37, 0.61};
    EXPECT_LT(std::fabs(gp.predict(x).mean - response(x)), 3.0 * std::sqrt(gp.predict(x).variance) + 0.2);
    EXPECT_LT(std::sqrt(gp.predict(x).variance), sd);
  }
  EXPECT_NEAR(sum / draws, sd, 0.4 * sd);
}

TEST(GaussianProcess, StatedNoiseIsNotLearnedAgain) {
  // The runs state their scatter (replicate errors): the nugget stays small beside it.
  const double sd = 2.0;
  const Design d = noisy_design(60, sd, 7, sd);
  const auto gp = GaussianProcess::fit(d.x, d.y, d.noise);
  EXPECT_LT(std::sqrt(gp.nugget_variance()), 0.6 * sd);
  EXPECT_TRUE(gp.leave_one_out().passed);
}

TEST(GaussianProcess, LeaveOneOutPointsAtTheRunsItCannotExplain) {
  // Two runs 200 above a smooth response (a blown-up run that still reported a value): their
  // leave-one-out errors are the largest and beyond 3, every other run's is small.
  Design d = noisy_design(40, 0.5, 11);
  d.y[6] += 200.0;
  d.y[23] += 200.0;
  const auto gp = GaussianProcess::fit(d.x, d.y, d.noise);
  const auto loo = gp.leave_one_out();
  ASSERT_EQ(loo.standardised.size(), d.y.size());
  for (std::size_t j = 0; j < d.y.size(); ++j) {
    if (j == 6 || j == 23) EXPECT_GT(loo.standardised[j], 3.0) << j;
    else EXPECT_LT(std::fabs(loo.standardised[j]), 3.0) << j;
  }
  EXPECT_NEAR(loo.fraction_beyond_3, 2.0 / 40.0, 1e-12);
}

TEST(GaussianProcess, RefusesADesignTooSmallOrNotFinite) {
  const Design d = noisy_design(4, 0.0, 1);
  EXPECT_THROW(GaussianProcess::fit(d.x, d.y, d.noise), std::invalid_argument);  // 2 inputs need 5 runs
  Design e = noisy_design(10, 0.0, 1);
  e.y[3] = std::nan("");
  EXPECT_THROW(GaussianProcess::fit(e.x, e.y, e.noise), std::invalid_argument);
  e = noisy_design(10, 0.0, 1);
  e.noise.pop_back();
  EXPECT_THROW(GaussianProcess::fit(e.x, e.y, e.noise), std::invalid_argument);
}

TEST(GaussianProcess, SameRunsSameEmulator) {
  const Design d = noisy_design(30, 1.0, 5);
  const auto a = GaussianProcess::fit(d.x, d.y, d.noise);
  const auto b = GaussianProcess::fit(d.x, d.y, d.noise);
  const std::vector<double> x = {0.2, 0.9};
  EXPECT_EQ(a.predict(x).mean, b.predict(x).mean);
  EXPECT_EQ(a.predict(x).variance, b.predict(x).variance);
}
