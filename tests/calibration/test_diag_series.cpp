// Time series are autocorrelated: testing their samples one by one inflates the statistic.
// Aggregated per test (steady-state mean, correlation-aware error) the false-positive rate returns
// to the level. Built on hand-made fit results (no simulator involved): shear-stress series at six
// normal stresses, AR(1) noise with correlation ρ whose marginal σ is what the data state.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "tilth/calibration/diagnosis/score_test.hpp"
#include "tilth/calibration/diagnosis/tested_rows.hpp"

using namespace tilth::calibration;

namespace {
// A fitted cohesion-like parameter shifts every sample equally; the candidate acts ∝ σ_n.
FitResult make_fit(std::mt19937_64& rng, bool as_series, double rho = 0.9) {
  std::normal_distribution<double> N(0.0, 1.0);
  const double sigma = 1.0;
  FitResult f;
  f.free_parameters = {"cohesion_Pa"};
  for (double sn : {10e3, 20e3, 30e3, 40e3, 50e3, 60e3}) {
    double e = sigma * N(rng);
    for (int k = 0; k < 200; ++k) {
      e = rho * e + sigma * std::sqrt(1 - rho * rho) * N(rng);
      PointResult p;
      p.dataset = "box";
      p.observable = "shear_stress_Pa";
      p.covariates = {{"normal_stress_Pa", sn}, {"displacement_m", 1e-4 * k}};
      p.series_axis = as_series ? "displacement_m" : "";
      p.sigma = sigma;
      p.residual = e / sigma;
      p.prediction = 1000.0;
      f.points.push_back(p);
      f.jacobian.push_back({1.0 / sigma});
    }
  }
  return f;
}

// Share of replicates whose score test rejects at each level of `alphas` (the null holds: no
// effect in the data).
std::vector<double> rejection_rates(bool as_series, int reps, double rho, const std::vector<double>& alphas) {
  std::mt19937_64 rng(31337);
  std::vector<int> rejections(alphas.size(), 0);
  for (int k = 0; k < reps; ++k) {
    const FitResult f = make_fit(rng, as_series, rho);
    const TestedRows rows = build_tested_rows(f);
    Eigen::MatrixXd raw(static_cast<Eigen::Index>(f.points.size()), 1);
    for (std::size_t i = 0; i < f.points.size(); ++i) raw(static_cast<Eigen::Index>(i), 0) = f.points[i].covariates.at("normal_stress_Pa") * 1e-4;
    const ScoreTest t = score_test(rows.r, rows.J, rows.whiten(raw));
    for (std::size_t a = 0; a < alphas.size(); ++a)
      if (t.p_value < alphas[a]) ++rejections[a];
  }
  std::vector<double> out;
  for (int r : rejections) out.push_back(static_cast<double>(r) / reps);
  return out;
}
double rejection_rate(bool as_series, int reps) { return rejection_rates(as_series, reps, 0.9, {0.01}).front(); }
}  // namespace

TEST(DiagnosisSeries, SeriesBecomeOneRowEach) {
  std::mt19937_64 rng(1);
  const FitResult f = make_fit(rng, true);
  const TestedRows rows = build_tested_rows(f);
  ASSERT_EQ(rows.rows.size(), 6u);
  EXPECT_EQ(rows.n_series, 6u);
  std::size_t tested = 0;
  for (const auto& row : rows.rows) {
    tested += row.members.size();
    EXPECT_NEAR(static_cast<double>(row.members.size()), 100.0, 1.0);  // the steady half of 200
    EXPECT_EQ(row.covariates.count("displacement_m"), 0u);
    EXPECT_GE(row.scale, row.independent_se);
  }
  EXPECT_EQ(tested + rows.n_transient_points, 1200u);
  // Scalar points pass through unchanged.
  const FitResult g = make_fit(rng, false);
  EXPECT_EQ(build_tested_rows(g).rows.size(), g.points.size());
}

TEST(DiagnosisSeries, AggregationRemovesTheAutocorrelationInflation) {
  const double raw = rejection_rate(false, 300);
  const double agg = rejection_rate(true, 300);
  std::cout << "false-positive rate at 1%: raw samples " << raw << ", aggregated " << agg << "\n";
  EXPECT_GT(raw, 0.3);  // ρ = 0.9 inflates the variance of a sum by ≈ (1+ρ)/(1−ρ) = 19
  EXPECT_LT(agg, raw / 10);
}

// The null case over many AR(1) replicates: the aggregated test must hold its level. Upper bounds:
// the nominal rate + 3 binomial sd, per ρ (never anti-conservative). The row error is the larger of
// two estimates, so the test is conservative by design; lower bound, pooled over ρ: half the
// nominal rate − 3 sd (a test that never rejects would be useless). Windows of 100 samples hold
// only ~5 correlation times at ρ = 0.9 and ~2 at ρ = 0.97: the error estimate is itself uncertain
// there, which is what the Student-t normal scores account for.
TEST(DiagnosisSeries, NullFalsePositiveRateIsNearNominalOverManyReplicates) {
  const int reps = 1000;
  const std::vector<double> alphas = {0.01, 0.05};
  const std::vector<double> rhos = {0.0, 0.9, 0.97};
  std::vector<double> pooled(alphas.size(), 0.0);
  for (double rho : rhos) {
    const std::vector<double> rates = rejection_rates(true, reps, rho, alphas);
    for (std::size_t a = 0; a < alphas.size(); ++a) {
      const double alpha = alphas[a], sd = std::sqrt(alpha * (1 - alpha) / reps);
      std::cout << "rho " << rho << ": false-positive rate at " << alpha << " = " << rates[a] << " (upper bound "
                << alpha + 3 * sd << ")\n";
      EXPECT_LE(rates[a], alpha + 3 * sd) << "rho " << rho << " alpha " << alpha;
      pooled[a] += rates[a] / static_cast<double>(rhos.size());
    }
  }
  for (std::size_t a = 0; a < alphas.size(); ++a) {
    const double half = alphas[a] / 2, n = reps * static_cast<double>(rhos.size());
    EXPECT_GE(pooled[a], half - 3 * std::sqrt(half * (1 - half) / n)) << "alpha " << alphas[a];
  }
}

TEST(DiagnosisSeries, InconsistentFitIsRejected) {
  std::mt19937_64 rng(2);
  FitResult f = make_fit(rng, true);
  f.jacobian.pop_back();
  EXPECT_THROW(build_tested_rows(f), std::invalid_argument);
  f = make_fit(rng, true);
  f.points[3].sigma = 0.0;
  EXPECT_THROW(build_tested_rows(f), std::invalid_argument);
  EXPECT_THROW(build_tested_rows(FitResult{}), std::invalid_argument);
}

TEST(DiagnosisRows, ProbedScatterBetweenSpecimensSetsTheScaleOfASingleSpecimenRow) {
  // A single-specimen prediction (se 0.5, σ 2) whose scatter between specimens was measured at
  // 6 (JobDataSet::scatter_probes): its raw miss y − f = 8 is a 4σ residual to the fit but only
  // 8/√(2² + 6²) = 1.26 to the diagnosis, and its sensitivities are whitened alike.
  FitResult f;
  f.free_parameters = {"E_c"};
  for (int k = 0; k < 2; ++k) {
    PointResult p;
    p.dataset = "box";
    p.observable = "peak_shear_Pa";
    p.covariates = {{"normal_stress_Pa", 1e4 * (k + 1)}};
    p.sigma = 2.0;
    p.prediction_se = 0.5;
    p.prediction = 100.0;
    p.residual = 8.0 / std::sqrt(4.0 + 0.25);
    if (k == 1) p.scatter_se = 6.0;
    f.points.push_back(p);
    f.jacobian.push_back({3.0 / std::sqrt(4.0 + 0.25)});
  }
  const TestedRows rows = build_tested_rows(f);
  ASSERT_EQ(rows.rows.size(), 2u);
  EXPECT_NEAR(rows.r(0), 8.0 / std::sqrt(4.25), 1e-12);  // not probed: the fit's own scale
  EXPECT_NEAR(rows.r(1), 8.0 / std::sqrt(40.0), 1e-12);
  EXPECT_NEAR(rows.J(1, 0), 3.0 / std::sqrt(40.0), 1e-12);
  Eigen::MatrixXd raw(2, 1);
  raw << 6.0, 6.0;
  EXPECT_NEAR(rows.whiten(raw)(1, 0), 6.0 / std::sqrt(40.0), 1e-12);
  // A scatter below the run's own error changes nothing.
  f.points[1].scatter_se = 0.1;
  EXPECT_NEAR(build_tested_rows(f).r(1), 8.0 / std::sqrt(4.25), 1e-12);
}
