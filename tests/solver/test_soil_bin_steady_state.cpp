// Steady-state detection of the soil-bin draft (soil_bin_steady.cpp): its false-alarm rate on
// signals that are steady after a transient, and its power on signals that keep drifting.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "tilth/solver/scenarios/soil_bin.hpp"

using namespace tilth::solver;

namespace {

// A ramp over the first fifth (the tool entering), then a plateau with AR(1) noise of the given
// correlation, plus an optional drift per sample.
std::vector<double> signal(std::mt19937_64& rng, double phi, double drift_per_sample) {
  std::normal_distribution<double> e(0.0, 60.0);
  std::vector<double> y;
  double a = 0.0;
  for (int i = 0; i < 400; ++i) {
    a = phi * a + std::sqrt(1.0 - phi * phi) * e(rng);
    const double rise = i < 80 ? 1000.0 * i / 80.0 : 1000.0;
    y.push_back(rise + a + drift_per_sample * i);
  }
  return y;
}

TEST(SoilBinSteadyState, FalseAlarmsOnSteadySignalsStayRare) {
  // 400 independent steady signals with mildly correlated noise (φ = 0.5, as a DEM force sampled
  // every few hundred steps): the trend test at p < 0.001 per run may flag only a few.
  std::mt19937_64 rng(11);
  int flagged = 0;
  for (int r = 0; r < 400; ++r) flagged += detect_steady_state(signal(rng, 0.5, 0.0)).steady ? 0 : 1;
  // Binomial(400, 0.001) exceeds 4 with probability < 1e-4; allow for the batch means' residual
  // correlation with a bound of 8 (2%).
  EXPECT_LE(flagged, 8);
}

TEST(SoilBinSteadyState, DetectsADriftOfAThirdOverTheRun) {
  // The plateau still rises by about a third of its level over the run: never a mean. (At a
  // quarter, 88 of 100 are flagged: MSER then truncates deep and leaves a shorter window.)
  const double kDrift = 1.2;
  std::mt19937_64 rng(12);
  int flagged = 0;
  for (int r = 0; r < 100; ++r) flagged += detect_steady_state(signal(rng, 0.5, kDrift)).steady ? 0 : 1;
  EXPECT_GE(flagged, 95);
}

}  // namespace
