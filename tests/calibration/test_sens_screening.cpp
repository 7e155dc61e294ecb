// Local elasticities and Morris screening against closed forms of the Mohr–Coulomb model.
#include <gtest/gtest.h>

#include <cmath>

#include "test_fit_support.hpp"
#include "tilth/calibration/sensitivity/sensitivity.hpp"

using namespace tilth::calibration;
using namespace tilth::calibration::testing;

namespace {
Job shear_job() {
  register_builtin_simulators();
  const auto dir = temp_dir("sens");
  nlohmann::json pts = nlohmann::json::array();
  for (double sn : {1e4, 3e4, 6e4})
    pts.push_back({{"observable", "peak_shear_Pa"}, {"value", 1e4}, {"sigma", 200.0}, {"covariates", {{"normal_stress_Pa", sn}}}});
  write_json(dir / "d.json", {{"kind", "shear_box"}, {"provenance", {{"type", "measured"}, {"source", "lab"}}},
                              {"units", {{"peak_shear_Pa", "Pa"}, {"normal_stress_Pa", "Pa"}}}, {"points", pts}});
  // mu does not enter analytic.shear: screening must find it inert.
  write_json(dir / "job.json", {{"simulator", "analytic.shear"}, {"datasets", {"d.json"}},
                                {"parameters", {{"cohesion_Pa", {{"bounds", {1000, 5000}}, {"start", 3000}}},
                                                {"phi_deg", {{"bounds", {20, 40}}, {"start", 30}}},
                                                {"mu", {{"bounds", {0.2, 0.8}}, {"start", 0.5}}}}}});
  return load_job((dir / "job.json").string());
}
}  // namespace

TEST(Sensitivity, ElasticitiesMatchClosedForm) {
  const Job job = shear_job();
  auto ex = executor();
  const ParameterMap at = {{"cohesion_Pa", 3000}, {"phi_deg", 30}, {"mu", 0.5}};
  const auto e = local_elasticities(job, at, *ex, 0.01);
  ASSERT_EQ(e.parameters, (std::vector<std::string>{"cohesion_Pa", "mu", "phi_deg"}));
  const double t30 = std::tan(M_PI / 6), sec2 = 1 / std::pow(std::cos(M_PI / 6), 2);
  for (std::size_t i = 0; i < 3; ++i) {
    const double sn = std::vector<double>{1e4, 3e4, 6e4}[i], tau = 3000 + sn * t30;
    EXPECT_NEAR(e.values[i][0], 3000 / tau, 1e-12);                              // linear in c: exact
    EXPECT_NEAR(e.values[i][1], 0.0, 1e-15);                                     // inert
    EXPECT_NEAR(e.values[i][2], 30 / tau * sn * sec2 * M_PI / 180, 1e-4);        // O(h²) error
  }
}

TEST(Sensitivity, MorrisRanksAndFlagsInertAndLinearFactors) {
  const Job job = shear_job();
  auto ex = executor();
  const auto m = morris_screening(job, *ex, 10, 4, 123);
  ASSERT_EQ(m.parameters, (std::vector<std::string>{"cohesion_Pa", "mu", "phi_deg"}));
  EXPECT_EQ(m.simulations, 10u * 4u * 3u);  // r (p+1) parameter sets × 3 points
  // Cohesion enters linearly: every elementary effect is (upper − lower)/σ = 4000/200 = 20, σ = 0.
  EXPECT_NEAR(m.mu_star[0], 20.0, 1e-9);
  EXPECT_NEAR(m.sigma[0], 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(m.mu_star[1], 0.0);
  // φ dominates (σ tan φ over 20–40° spans far more than the cohesion range) and is nonlinear.
  EXPECT_GT(m.mu_star[2], m.mu_star[0]);
  EXPECT_GT(m.sigma[2], 0.0);
  // Seeded: the same seed gives the same screening.
  const auto m2 = morris_screening(job, *ex, 10, 4, 123);
  EXPECT_EQ(m.mu_star, m2.mu_star);
}
