// Direct shear box at reduced fidelity: peak and residual strength rise with the normal stress
// (monotone, and over the series by more than the seed-to-seed noise measured here), the σ–τ line gives a cohesion and
// friction angle with intervals, a halved shear rate changes the peak by less than 10%
// (quasi-static), and bad input is refused with the field named.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "scratch_dir.hpp"
#include "tilth/solver/scenarios/shear_box.hpp"

using namespace tilth::solver;

namespace {

std::string cache_dir() {
  // One cache for the whole process: the second test reuses the first one's specimens.
  static const std::string d = tilth::testing_support::scratch_path("shear_test").string();
  return d;
}

ShearBoxResult run(double sigma, std::uint64_t seed, double velocity = 0.1) {
  ShearBoxSpec s;
  s.normal_stress = sigma;
  s.seed = seed;
  s.shear_velocity = velocity;
  s.cache_dir = cache_dir();
  return run_shear_box(s);
}

}  // namespace

TEST(ShearBox, StrengthRisesWithNormalStressBeyondSeedNoise) {
  const std::vector<double> sigma{20e3, 60e3, 120e3};
  std::vector<ShearBoxResult> r;
  for (double s : sigma) r.push_back(run(s, 1));
  const ShearBoxResult other_seed = run(60e3, 2);
  const double noise_peak = std::abs(other_seed.peak_shear - r[1].peak_shear);
  const double noise_res = std::abs(other_seed.residual_shear - r[1].residual_shear);
  // Monotone over the series, and the rise over the whole range exceeds the seed-to-seed noise
  // (the reduced box has about two ball diameters per half box, so one seed differs from another
  // by ~9 kPa at 60 kPa: measured, not assumed).
  for (std::size_t k = 0; k + 1 < r.size(); ++k) {
    EXPECT_GT(r[k + 1].peak_shear, r[k].peak_shear) << "σ " << sigma[k] << " → " << sigma[k + 1];
    EXPECT_GT(r[k + 1].residual_shear, r[k].residual_shear) << "σ " << sigma[k] << " → " << sigma[k + 1];
  }
  EXPECT_GT(r.back().peak_shear - r.front().peak_shear, noise_peak);
  EXPECT_GT(r.back().residual_shear - r.front().residual_shear, noise_res);
  for (const auto& x : r) {
    EXPECT_GT(x.peak_shear, 0.0);
    EXPECT_GE(x.peak_shear, x.residual_shear);
    EXPECT_GT(x.peak_shear_se, 0.0);
    EXPECT_LT(x.inertial_number, 1e-2) << "quasi-static by the inertial number";
    EXPECT_GT(x.bonds, x.balls) << "bonds installed";
    EXPECT_FALSE(x.displacement.empty());
  }
  // σ–τ line: a positive friction angle with an interval, τ/σ of a frictional granular soil.
  std::vector<double> tau, se;
  for (const auto& x : r) {
    tau.push_back(x.peak_shear);
    se.push_back(std::max(x.peak_shear_se, noise_peak));
  }
  const MohrCoulombFit f = fit_mohr_coulomb(sigma, tau, se);
  EXPECT_GT(f.phi_deg, 10.0);
  EXPECT_LT(f.phi_deg, 45.0);
  EXPECT_GT(f.phi_se_deg, 0.0);
  EXPECT_LT(f.phi_se_deg, 15.0);
  std::cout << "[ shear box ] peaks " << tau[0] << ", " << tau[1] << ", " << tau[2] << " Pa; seed noise " << noise_peak
            << " Pa; c = " << f.cohesion << " ± " << f.cohesion_se << " Pa, φ = " << f.phi_deg << " ± " << f.phi_se_deg
            << " deg; " << r[1].balls << " balls, " << r[1].wall_s << " s per stress" << std::endl;
}

TEST(ShearBox, HalvingTheShearRateChangesThePeakByLessThanTenPercent) {
  const ShearBoxResult fast = run(40e3, 1, 0.1);
  const ShearBoxResult slow = run(40e3, 1, 0.05);
  EXPECT_LT(std::abs(fast.peak_shear - slow.peak_shear), 0.10 * slow.peak_shear)
      << "fast " << fast.peak_shear << " Pa, slow " << slow.peak_shear << " Pa";
  EXPECT_TRUE(slow.specimen_from_cache);
  std::filesystem::remove_all(cache_dir());
}

TEST(ShearBox, BadInputNamesTheField) {
  ShearBoxSpec s;
  s.normal_stress = -5.0;
  try {
    run_shear_box(s);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("shear_box.normal_stress"), std::string::npos) << e.what();
  }
  s.normal_stress = 1e6;  // far beyond what E_c = 2.2e6 Pa contacts can carry
  try {
    run_shear_box(s);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("servo cannot hold"), std::string::npos) << e.what();
  }
  s = ShearBoxSpec{};
  s.bond.tau_c = -1.0;
  EXPECT_THROW(run_shear_box(s), std::invalid_argument);
  s = ShearBoxSpec{};
  s.porosity = 1.5;
  EXPECT_THROW(run_shear_box(s), std::invalid_argument);
  s = ShearBoxSpec{};
  s.fidelity = "huge";
  EXPECT_THROW(run_shear_box(s), std::invalid_argument);
}
