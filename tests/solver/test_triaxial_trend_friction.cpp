// Triaxial test at reduced fidelity with Table 2's static parameters: the paper's Fig. 4b trend
// (peak deviator rises as μ goes 0.4 → 0.9) at both confining stresses, on paired seeds beyond the
// seed-to-seed noise of the effect measured here (see triaxial_trend_support.hpp); and halving the
// strain rate moves the peak by less than 10% (quasi-static).
#include <gtest/gtest.h>

#include "triaxial_trend_support.hpp"

using namespace triaxial_trend;

TEST(Triaxial, PeakRisesWithFrictionAtBothConfinementsOnPairedSeeds) {
  const std::string cache = cache_dir("mu");
  for (double conf : kConfining) {
    const Paired p = compare(cache, conf, 1.0, 0.4, 1.0, 0.9);
    for (std::size_t k = 0; k < kSeeds.size(); ++k)
      EXPECT_GT(p.high[k], p.low[k]) << "μ 0.4 → 0.9 at σ3 = " << conf << ", seed " << kSeeds[k];
    EXPECT_GT(p.mean_effect, kT95OneSided2Dof * p.se_effect) << "σ3 = " << conf;
    // The friction effect is large enough to stand out even against unpaired packings.
    EXPECT_GT(p.mean_effect, p.seed_spread) << "σ3 = " << conf;
    std::cout << "[ triaxial σ3 = " << conf << " ] peak q μ 0.4: " << p.low[0] << ", " << p.low[1] << ", " << p.low[2]
              << "; μ 0.9: " << p.high[0] << ", " << p.high[1] << ", " << p.high[2] << " Pa; effect " << p.mean_effect
              << " ± " << p.se_effect << " Pa (paired), packing spread " << p.seed_spread << " Pa" << std::endl;
  }
  std::filesystem::remove_all(cache);
}

// Quasi-static by a second route: halving the strain rate (0.2 → 0.1 /s, inertial number 2.3e-3
// → 1.1e-3) moves the peak deviator by less than 10%.
TEST(Triaxial, HalvingTheStrainRateChangesThePeakByLessThanTenPercent) {
  const std::string cache = cache_dir("rate");
  TriaxialSpec s;
  s.cache_dir = cache;
  const TriaxialResult fast = run_triaxial(s);
  s.strain_rate = 0.1;
  const TriaxialResult slow = run_triaxial(s);
  EXPECT_TRUE(slow.specimen_from_cache);
  EXPECT_NEAR(slow.inertial_number, 0.5 * fast.inertial_number, 1e-12);
  EXPECT_LT(std::abs(fast.peak_deviator - slow.peak_deviator), 0.10 * slow.peak_deviator)
      << "fast " << fast.peak_deviator << " Pa, slow " << slow.peak_deviator << " Pa";
  std::cout << "[ triaxial rate ] peak q at 0.2 /s: " << fast.peak_deviator << " Pa (I = " << fast.inertial_number
            << "), at 0.1 /s: " << slow.peak_deviator << " Pa (I = " << slow.inertial_number << ")" << std::endl;
  std::filesystem::remove_all(cache);
}
