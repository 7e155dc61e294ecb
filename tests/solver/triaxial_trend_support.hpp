#pragma once
// Shared by the triaxial Fig. 4 trend tests: runs at reduced fidelity with Table 2's static
// parameters, and the paired-seed comparison of two settings.
//
// Why paired: at reduced fidelity (378 balls) one packing differs from another by up to ~15 kPa in
// peak deviator at 79352 Pa, more than the whole λ̄ 0.1 → 1 effect. The two settings are therefore
// compared on the same three packings (common random numbers): the effect is the mean of the
// per-seed differences and its noise the standard error of those differences (seed-to-seed
// noise of the effect, measured here). The trend holds when every seed shows it and the mean
// exceeds t(0.95, 2 dof) = 2.92 standard errors (one-sided 95%).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <unistd.h>

#include "scratch_dir.hpp"
#include "tilth/solver/scenarios/triaxial.hpp"

namespace triaxial_trend {

using namespace tilth::solver;

inline const std::vector<double> kConfining{48698.0, 79352.0};
inline const std::vector<std::uint64_t> kSeeds{1, 2, 3};

inline std::string cache_dir(const std::string& tag) {
  return tilth::testing_support::scratch_path("triax_" + tag).string();
}

inline TriaxialResult run(const std::string& cache, double confining, double lambda, double mu, std::uint64_t seed) {
  TriaxialSpec s;
  s.confining = confining;
  s.bond.lambda = lambda;
  s.mu = mu;
  s.seed = seed;
  s.cache_dir = cache;
  return run_triaxial(s);
}

struct Paired {
  std::vector<double> low, high;  // peak deviator per seed
  double mean_effect = 0.0, se_effect = 0.0, seed_spread = 0.0;
};

// Peak deviator of (λ̄_lo, μ_lo) and (λ̄_hi, μ_hi) on the same packings.
inline Paired compare(const std::string& cache, double confining, double lambda_lo, double mu_lo, double lambda_hi,
                      double mu_hi) {
  Paired p;
  std::vector<double> d;
  for (auto seed : kSeeds) {
    p.low.push_back(run(cache, confining, lambda_lo, mu_lo, seed).peak_deviator);
    p.high.push_back(run(cache, confining, lambda_hi, mu_hi, seed).peak_deviator);
    d.push_back(p.high.back() - p.low.back());
  }
  const double n = static_cast<double>(d.size());
  for (double x : d) p.mean_effect += x / n;
  double ss = 0.0;
  for (double x : d) ss += (x - p.mean_effect) * (x - p.mean_effect);
  p.se_effect = std::sqrt(ss / (n - 1.0) / n);
  p.seed_spread = *std::max_element(p.high.begin(), p.high.end()) - *std::min_element(p.high.begin(), p.high.end());
  return p;
}

inline constexpr double kT95OneSided2Dof = 2.920;

}  // namespace triaxial_trend
