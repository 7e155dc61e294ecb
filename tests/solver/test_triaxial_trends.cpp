// Triaxial test at reduced fidelity with Table 2's static parameters: the paper's Fig. 4a trend
// (peak deviator rises as λ̄ goes 0.1 → 1) at both confining stresses, on paired seeds beyond the
// seed-to-seed noise of the effect measured here (see triaxial_trend_support.hpp); higher
// confinement gives a higher peak; the sample's Young modulus and Poisson ratio are physical and
// set beside the paper's E_c; bad input is refused with the field named.
#include <gtest/gtest.h>

#include "triaxial_trend_support.hpp"

using namespace triaxial_trend;

TEST(Triaxial, PeakRisesWithBondRadiusAtBothConfinementsOnPairedSeeds) {
  const std::string cache = cache_dir("lambda");
  double previous_mean = 0.0;
  for (double conf : kConfining) {
    const Paired p = compare(cache, conf, 0.1, 0.6, 1.0, 0.6);
    for (std::size_t k = 0; k < kSeeds.size(); ++k)
      EXPECT_GT(p.high[k], p.low[k]) << "λ̄ 0.1 → 1 at σ3 = " << conf << ", seed " << kSeeds[k];
    EXPECT_GT(p.mean_effect, kT95OneSided2Dof * p.se_effect) << "σ3 = " << conf;
    double mean = 0.0;
    for (double q : p.high) mean += q / 3.0;
    EXPECT_GT(mean, previous_mean) << "higher confinement, higher peak";
    previous_mean = mean;
    std::cout << "[ triaxial σ3 = " << conf << " ] peak q λ̄ 0.1: " << p.low[0] << ", " << p.low[1] << ", " << p.low[2]
              << "; λ̄ 1: " << p.high[0] << ", " << p.high[1] << ", " << p.high[2] << " Pa; effect " << p.mean_effect
              << " ± " << p.se_effect << " Pa (paired), packing spread " << p.seed_spread << " Pa" << std::endl;
  }
  // The sample's stiffness beside the paper's E_c, from the cached seed-1 packing.
  for (double conf : kConfining) {
    const TriaxialResult base = run(cache, conf, 1.0, 0.6, 1);
    EXPECT_TRUE(base.specimen_from_cache);
    EXPECT_GT(base.young_modulus, 0.0);
    EXPECT_GT(base.poisson_ratio, 0.0);
    EXPECT_LT(base.poisson_ratio, 0.5);
    EXPECT_TRUE(base.quasi_static) << "I = " << base.inertial_number;
    EXPECT_GT(base.peak_strain, 0.0);
    EXPECT_LT(base.peak_strain, 0.2) << "a peak inside the loading, not at its end";
    std::cout << "[ triaxial σ3 = " << conf << " ] E50 = " << base.young_modulus << " Pa (paper E_c 1e6 Pa: ratio "
              << base.young_modulus / 1e6 << "), ν = " << base.poisson_ratio << ", I = " << base.inertial_number << "; "
              << base.balls << " balls" << std::endl;
  }
  std::filesystem::remove_all(cache);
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
