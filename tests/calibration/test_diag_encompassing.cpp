// Encompassing (encompassing.hpp) on hand-built linear algebra, where the truth is known.
// The misfit is r = 2·z + ε along a signature z. Candidate "noisy_truth" measures z itself, but
// through a noisy finite difference (its sensitivity noise is stated, so the score test charges
// it); candidate "exact_mimic" measures z + u exactly, u an unrelated pattern of the same size.
// ΔBIC ranks the exact mimic first (the truth pays for its noise), yet with the mimic freed the
// truth still explains a significant part of r, and with the truth freed the mimic explains
// nothing: the truth encompasses the mimic and must move to first. With the roles of noise
// removed (both exact), the truth ranks first by ΔBIC already and nothing moves.
// The numbers (r = 10 z + ε, 60 rows, the truth's difference noise 0.2 per row, the mimic
// z + 1.9 u) make the construction hold; measured: mimic LM 3240 (ΔBIC −3236), truth LM 1380
// (exact 6552), truth beyond mimic p 2e-162, mimic beyond truth p 0.036. That last p counts the
// truth's own noise as residual variance (encompassing.hpp); without that it was 4e-6, and the
// noise of a freed candidate's signature passed for signal.
#include <gtest/gtest.h>

#include <random>

#include "tilth/calibration/diagnosis/encompassing.hpp"

using namespace tilth::calibration;

namespace {

constexpr int kRows = 60;

struct LinearCase {
  TestedRows rows;
  Eigen::VectorXd z, u, noise;
};

LinearCase make_case(unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  LinearCase s;
  s.z.resize(kRows);
  s.u.resize(kRows);
  s.noise.resize(kRows);
  Eigen::VectorXd eps(kRows), offset = Eigen::VectorXd::Ones(kRows);
  for (int k = 0; k < kRows; ++k) {
    s.z(k) = g(rng);
    s.u(k) = g(rng);
    s.noise(k) = g(rng);
    eps(k) = g(rng);
  }
  s.rows.J = offset;  // the fit re-tunes a constant offset
  s.rows.r = 10.0 * s.z + eps;
  // Remove what the fit's offset already absorbed (a fitted model's residual is orthogonal to J).
  s.rows.r.array() -= s.rows.r.mean();
  return s;
}

Candidate candidate_of(const std::string& name, const Eigen::VectorXd& Z, double noise_sd, const LinearCase& s,
                       const ScoreTestOptions& so) {
  Candidate c;
  c.effect = name;
  c.status = "ranked";
  c.Z = Z;
  if (noise_sd > 0) c.Z_noise.assign(kRows, Eigen::MatrixXd::Constant(1, 1, noise_sd * noise_sd));
  c.test = score_test(s.rows.r, ResidualProjector(s.rows.J), c.Z, so, c.Z_noise);
  c.significant = bonferroni(c.test.p_value, 2) < 0.01;
  return c;
}

std::vector<Candidate> ranked_by_bic(std::vector<Candidate> v) {
  std::stable_sort(v.begin(), v.end(), [](const Candidate& a, const Candidate& b) { return a.test.delta_bic < b.test.delta_bic; });
  return v;
}

}  // namespace

TEST(Encompassing, TheNoisyTruthMovesAboveTheExactMimicItExplainsAway) {
  const LinearCase s = make_case(2024);
  const ScoreTestOptions so;
  const double sd = 0.2;  // the truth's difference noise, per row (whitened units)
  auto ranked = ranked_by_bic({candidate_of("noisy_truth", s.z + sd * s.noise, sd, s, so),
                               candidate_of("exact_mimic", s.z + 1.9 * s.u, 0.0, s, so)});
  for (const auto& c : ranked)
    std::cout << c.effect << ": LM " << c.test.LM << " (exact " << c.test.LM_exact << "), delta BIC " << c.test.delta_bic
              << ", significant " << c.significant << "\n";
  ASSERT_TRUE(ranked[0].significant && ranked[1].significant);
  ASSERT_EQ(ranked[0].effect, "exact_mimic") << "the construction: ΔBIC ranks the mimic first";
  const double truth_beyond = conditional_p_value(s.rows, ranked[0], ranked[1], so);
  const double mimic_beyond = conditional_p_value(s.rows, ranked[1], ranked[0], so);
  std::cout << "truth beyond mimic p " << truth_beyond << ", mimic beyond truth p " << mimic_beyond << "\n";
  promote_encompassing(ranked, s.rows, so, 0.01);
  EXPECT_EQ(ranked[0].effect, "noisy_truth");
  EXPECT_EQ(ranked[0].encompasses, "exact_mimic");
  EXPECT_LT(ranked[0].p_encompassing[0], 0.01);
  EXPECT_GE(ranked[0].p_encompassing[1], 0.01);
  EXPECT_TRUE(ranked[1].encompasses.empty());
  compare_with_best(ranked, s.rows, so, 0.01);
  EXPECT_TRUE(ranked[1].tested_against_best);
  EXPECT_FALSE(ranked[1].indistinguishable_from_best);
  EXPECT_GE(ranked[1].p_beyond_best, 0.01) << "the mimic explains nothing beyond the truth";
}

TEST(Encompassing, AnExactTruthIsFirstAlreadyAndNothingMoves) {
  const LinearCase s = make_case(2024);
  const ScoreTestOptions so;
  auto ranked = ranked_by_bic({candidate_of("exact_mimic", s.z + 1.9 * s.u, 0.0, s, so),
                               candidate_of("exact_truth", s.z, 0.0, s, so)});
  ASSERT_EQ(ranked[0].effect, "exact_truth");
  promote_encompassing(ranked, s.rows, so, 0.01);
  EXPECT_EQ(ranked[0].effect, "exact_truth");
  EXPECT_TRUE(ranked[0].encompasses.empty());
}

TEST(Encompassing, TwoCandidatesThatEachExplainBeyondTheOtherKeepTheirOrder) {
  // r carries both z and u: neither candidate explains the other away, nothing moves.
  LinearCase s = make_case(77);
  s.rows.r += 6.0 * s.u;
  s.rows.r.array() -= s.rows.r.mean();
  const ScoreTestOptions so;
  auto ranked = ranked_by_bic({candidate_of("along_z", s.z, 0.0, s, so), candidate_of("along_u", s.u, 0.0, s, so)});
  const std::string first = ranked[0].effect;
  promote_encompassing(ranked, s.rows, so, 0.01);
  EXPECT_EQ(ranked[0].effect, first);
  compare_with_best(ranked, s.rows, so, 0.01);
  EXPECT_LT(ranked[1].p_beyond_best, 0.01);
  EXPECT_LT(ranked[1].p_best_beyond, 0.01);
  EXPECT_FALSE(ranked[1].indistinguishable_from_best);
}

TEST(Encompassing, TheNoisyTruthOutweighsAMimicThatAlsoExplainsSomethingBeyondIt) {
  // r = 10 z + 2.5 u: the noisy truth (along z) misses the u part, which the exact mimic (z + 1.9 u)
  // partly carries, so each explains a significant part beyond the other; but z alone leaves far
  // less unexplained (2.5 u) than the mimic alone does. ΔBIC still ranks the mimic first (the
  // truth pays for its noise); the conditional tests must put the truth first, and the findings
  // that the data may lack both.
  LinearCase s = make_case(2024);
  s.rows.r += 2.5 * s.u;
  s.rows.r.array() -= s.rows.r.mean();
  const ScoreTestOptions so;
  const double sd = 0.2;
  auto ranked = ranked_by_bic({candidate_of("noisy_truth", s.z + sd * s.noise, sd, s, so),
                               candidate_of("exact_mimic", s.z + 1.9 * s.u, 0.0, s, so)});
  for (const auto& c : ranked)
    std::cout << c.effect << ": LM " << c.test.LM << ", delta BIC " << c.test.delta_bic << "\n";
  ASSERT_TRUE(ranked[0].significant && ranked[1].significant);
  ASSERT_EQ(ranked[0].effect, "exact_mimic") << "the construction: ΔBIC ranks the mimic first";
  const double truth_beyond = conditional_p_value(s.rows, ranked[0], ranked[1], so);
  const double mimic_beyond = conditional_p_value(s.rows, ranked[1], ranked[0], so);
  std::cout << "truth beyond mimic p " << truth_beyond << ", mimic beyond truth p " << mimic_beyond << "\n";
  ASSERT_LT(mimic_beyond, 0.01) << "the construction: the mimic explains a part beyond the truth";
  promote_encompassing(ranked, s.rows, so, 0.01);
  EXPECT_EQ(ranked[0].effect, "noisy_truth");
  EXPECT_EQ(ranked[0].encompasses, "exact_mimic");
  EXPECT_LT(ranked[0].p_encompassing[0], ranked[0].p_encompassing[1]);
  EXPECT_LT(ranked[0].p_encompassing[1], 0.01) << "outweighing, not encompassing";
  compare_with_best(ranked, s.rows, so, 0.01);
  EXPECT_FALSE(ranked[1].indistinguishable_from_best);
  EXPECT_LT(ranked[1].p_beyond_best, 0.01) << "the data may lack both";
}

TEST(Encompassing, WherePValuesUnderflowTheEvidenceStillOrdersTheCandidates) {
  // r = 100 z + 60 u with exact signatures along z and along u: each explains a part beyond the
  // other so large that both conditional p-values underflow to 0 in doubles. Their evidence −ln p
  // (asymptotic there) stays finite and ordered: z's part beyond u (≈ 100² × 60) is the larger.
  LinearCase s = make_case(77);
  s.rows.r = 10.0 * s.rows.r + 60.0 * s.u;  // 10 (10 z + ε) + 60 u
  s.rows.r.array() -= s.rows.r.mean();
  const ScoreTestOptions so;
  const Candidate along_z = candidate_of("along_z", s.z, 0.0, s, so);
  const Candidate along_u = candidate_of("along_u", s.u, 0.0, s, so);
  const ConditionalTest z_beyond = conditional_test(s.rows, along_u, along_z, so);
  const ConditionalTest u_beyond = conditional_test(s.rows, along_z, along_u, so);
  std::cout << "-ln p: z beyond u " << z_beyond.minus_log_p << ", u beyond z " << u_beyond.minus_log_p << "\n";
  ASSERT_EQ(z_beyond.p, 0.0) << "the construction: p underflows";
  ASSERT_EQ(u_beyond.p, 0.0) << "the construction: p underflows";
  EXPECT_TRUE(std::isfinite(z_beyond.minus_log_p) && std::isfinite(u_beyond.minus_log_p));
  EXPECT_GT(u_beyond.minus_log_p, 700.0) << "beyond what a double's p can hold";
  EXPECT_GT(z_beyond.minus_log_p, u_beyond.minus_log_p);
  auto ranked = ranked_by_bic({along_u, along_z});
  promote_encompassing(ranked, s.rows, so, 0.01);
  EXPECT_EQ(ranked[0].effect, "along_z");
}

TEST(Encompassing, TheEvidenceOfAConditionalTestIsMinusLnP) {
  // Where p is representable, the evidence is exactly −ln p (the asymptotic branch only takes over
  // where p underflows); checked on the outweighing construction.
  LinearCase s = make_case(2024);
  s.rows.r += 2.5 * s.u;
  s.rows.r.array() -= s.rows.r.mean();
  const ScoreTestOptions so;
  const Candidate truth = candidate_of("noisy_truth", s.z + 0.2 * s.noise, 0.2, s, so);
  const Candidate mimic = candidate_of("exact_mimic", s.z + 1.9 * s.u, 0.0, s, so);
  const ConditionalTest t = conditional_test(s.rows, truth, mimic, so);
  ASSERT_GT(t.p, 0.0);
  EXPECT_NEAR(t.minus_log_p, -std::log(t.p), 1e-9 * std::max(1.0, t.minus_log_p));
  EXPECT_DOUBLE_EQ(conditional_p_value(s.rows, truth, mimic, so), t.p);
}
