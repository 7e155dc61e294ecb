// Triaxial test at reduced fidelity with Table 2's static parameters: the paper's Fig. 4 trends
// (peak deviator rises as λ̄ goes 0.1 → 1 and as μ goes 0.4 → 0.9) at both confining stresses,
// each by more than the seed-to-seed noise measured here; higher confinement gives a higher peak;
// the sample's Young modulus and Poisson ratio are physical and set beside the paper's E_c.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "tilth/solver/scenarios/triaxial.hpp"

using namespace tilth::solver;

namespace {

std::string cache_dir() {
  static const std::string d =
      (std::filesystem::temp_directory_path() / ("tilth_triax_test_" + std::to_string(::getpid()))).string();
  return d;
}

TriaxialResult run(double confining, double lambda, double mu, std::uint64_t seed = 1) {
  TriaxialSpec s;
  s.confining = confining;
  s.bond.lambda = lambda;
  s.mu = mu;
  s.seed = seed;
  s.cache_dir = cache_dir();
  return run_triaxial(s);
}

}  // namespace

TEST(Triaxial, PeakRisesWithBondRadiusAndFrictionAtBothConfinements) {
  double previous_base = 0.0;
  for (double conf : {48698.0, 79352.0}) {
    const TriaxialResult base = run(conf, 1.0, 0.6);
    const TriaxialResult seed2 = run(conf, 1.0, 0.6, 2);
    const double noise = std::abs(seed2.peak_deviator - base.peak_deviator);
    const TriaxialResult thin = run(conf, 0.1, 0.6);
    const TriaxialResult low_mu = run(conf, 1.0, 0.4);
    const TriaxialResult high_mu = run(conf, 1.0, 0.9);
    EXPECT_GT(base.peak_deviator - thin.peak_deviator, noise) << "λ̄ 0.1 → 1 at σ3 = " << conf;
    EXPECT_GT(high_mu.peak_deviator - low_mu.peak_deviator, noise) << "μ 0.4 → 0.9 at σ3 = " << conf;
    EXPECT_GT(base.peak_deviator, previous_base) << "higher confinement, higher peak";
    previous_base = base.peak_deviator;
    EXPECT_GT(base.young_modulus, 0.0);
    EXPECT_GT(base.poisson_ratio, 0.0);
    EXPECT_LT(base.poisson_ratio, 0.5);
    EXPECT_LT(base.inertial_number, 1e-2);
    EXPECT_GT(base.peak_strain, 0.0);
    EXPECT_LT(base.peak_strain, 0.2) << "a peak inside the loading, not at its end";
    std::cout << "[ triaxial σ3 = " << conf << " ] peak q: λ̄0.1 " << thin.peak_deviator << ", base " << base.peak_deviator
              << " (seed 2: " << seed2.peak_deviator << "), μ0.4 " << low_mu.peak_deviator << ", μ0.9 "
              << high_mu.peak_deviator << " Pa; E50 = " << base.young_modulus << " Pa (paper E_c 1e6 Pa), ν = "
              << base.poisson_ratio << "; " << base.balls << " balls, " << base.wall_s << " s" << std::endl;
  }
  std::filesystem::remove_all(cache_dir());
}

TEST(Triaxial, BadInputNamesTheField) {
  TriaxialSpec s;
  s.confining = 0.0;
  EXPECT_THROW(run_triaxial(s), std::invalid_argument);
  s.confining = 5e5;  // beyond what E_c = 1e6 Pa contacts can carry
  try {
    run_triaxial(s);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("triaxial.confining"), std::string::npos) << e.what();
  }
  s = TriaxialSpec{};
  s.bond.sigma_c = -2.0;
  EXPECT_THROW(run_triaxial(s), std::invalid_argument);
}
