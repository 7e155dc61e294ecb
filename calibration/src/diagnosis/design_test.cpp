#include "tilth/calibration/diagnosis/design_test.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include "tilth/calibration/diagnosis/restriction.hpp"
#include "tilth/calibration/emulator/emulator_stage.hpp"
#include "tilth/calibration/fit/fit.hpp"
#include "tilth/calibration/fit/optimisers.hpp"
#include "tilth/calibration/uncertainty/chi2.hpp"

namespace tilth::calibration {

namespace {

// The face waves (run_design_test): at most this many, each spread ±kFaceWidth of the unit box
// around the nested mode in the re-tuned coordinates (a baseline's intervals span a few hundredths).
constexpr int kFaceWaves = 2;
constexpr double kFaceWidth = 0.1;

// Starts of the nested mode: the design runs the nested likelihood likes best, with the
// candidate's coordinates moved to neutral, and the full mode moved there too.
std::vector<std::vector<double>> nested_starts(const EmulatorStage& es, const EmulatorLikelihood& like,
                                               const std::vector<double>& fixed) {
  auto nested = [&](std::vector<double> u) {
    for (std::size_t j = 0; j < u.size(); ++j)
      if (std::isfinite(fixed[j])) u[j] = fixed[j];
    return u;
  };
  std::vector<std::pair<double, std::vector<double>>> ranked;
  for (const auto& u : es.runs_u) {
    auto v = nested(u);
    ranked.push_back({like.negative_log_posterior(v), v});
  }
  std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::vector<double>> starts = {nested(es.outcome.u)};
  for (std::size_t k = 0; k < std::min<std::size_t>(5, ranked.size()); ++k) starts.push_back(ranked[k].second);
  return starts;
}

// The information about the candidate's coordinates left once the others are re-tuned: the Schur
// complement of the Gauss–Newton information at u.
Eigen::MatrixXd candidate_information(const EmulatorLikelihood& like, const std::vector<double>& u,
                                      const std::vector<std::size_t>& cand) {
  const auto J = like.whitened_jacobian(u);
  const Eigen::Index p = static_cast<Eigen::Index>(u.size());
  Eigen::MatrixXd I = Eigen::MatrixXd::Zero(p, p);
  for (const auto& row : J)
    for (Eigen::Index a = 0; a < p; ++a)
      for (Eigen::Index b = 0; b < p; ++b) I(a, b) += row[static_cast<std::size_t>(a)] * row[static_cast<std::size_t>(b)];
  std::vector<Eigen::Index> rest;
  for (Eigen::Index j = 0; j < p; ++j)
    if (std::find(cand.begin(), cand.end(), static_cast<std::size_t>(j)) == cand.end()) rest.push_back(j);
  const Eigen::Index q = static_cast<Eigen::Index>(cand.size()), m = static_cast<Eigen::Index>(rest.size());
  Eigen::MatrixXd Igg(q, q), Igt(q, m), Itt(m, m);
  for (Eigen::Index a = 0; a < q; ++a) {
    for (Eigen::Index b = 0; b < q; ++b) Igg(a, b) = I(static_cast<Eigen::Index>(cand[a]), static_cast<Eigen::Index>(cand[b]));
    for (Eigen::Index b = 0; b < m; ++b) Igt(a, b) = I(static_cast<Eigen::Index>(cand[a]), rest[b]);
  }
  for (Eigen::Index a = 0; a < m; ++a)
    for (Eigen::Index b = 0; b < m; ++b) Itt(a, b) = I(rest[a], rest[b]);
  if (m == 0) return Igg;
  return Igg - Igt * Itt.completeOrthogonalDecomposition().pseudoInverse() * Igt.transpose();
}

// Σ (y − m)²/(σ² + v + τ²/c): the misfit a fit's points would show at u, m and v the emulator's
// mean and variance, τ² a run's scatter (the nugget) and c the confirmation's sets, so the drop is
// in the units of the fit's own weighted SS (its points are confirmation means).
double expected_weighted_ss(const PointEmulators& em, const std::vector<double>& y, const std::vector<double>& sigma,
                            const std::vector<double>& u, double sets) {
  double ss = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    const auto g = em.predict(i, u);
    ss += (y[i] - g.mean) * (y[i] - g.mean) / (sigma[i] * sigma[i] + g.variance + em.gp(i).nugget_variance() / sets);
  }
  return ss;
}

// The likelihood-ratio statistic of the nested mode against the full one, each point weighed by
// the same variance at both: σ² plus the emulator's variances at the two modes, a bound on the
// variance of the difference of its two means (their errors are correlated). Not the difference
// of the −ln posteriors: their ½ Σ ln(σ² + v) rewards wherever the design put more runs, and the
// waves put them at the full mode, so on null data that term alone made the statistic several
// units too large (measured: raw p < 0.01 in 5 of 24 null tests).
double likelihood_ratio(const PointEmulators& em, const EmulatorLikelihood& like, const std::vector<double>& y,
                        const std::vector<double>& sigma, const std::vector<double>& u_nested,
                        const std::vector<double>& u_full) {
  double t = like.prior_chi2(u_nested) - like.prior_chi2(u_full);
  for (std::size_t i = 0; i < y.size(); ++i) {
    const auto n = em.predict(i, u_nested), f = em.predict(i, u_full);
    const double w = sigma[i] * sigma[i] + n.variance + f.variance;
    t += ((y[i] - n.mean) * (y[i] - n.mean) - (y[i] - f.mean) * (y[i] - f.mean)) / w;
  }
  return std::max(0.0, t);
}

}  // namespace

bool job_uses_emulator(const Job& job) {
  if (job.optimiser.method == "emulator") return true;
  return std::any_of(job.stages.begin(), job.stages.end(), [](const Stage& s) { return s.optimiser.method == "emulator"; });
}

OptimiserOptions design_test_optimiser(const Job& job) {
  if (job.optimiser.method == "emulator") return job.optimiser;
  for (auto it = job.stages.rbegin(); it != job.stages.rend(); ++it)
    if (it->optimiser.method == "emulator") return it->optimiser;
  OptimiserOptions o;
  o.method = "emulator";
  return o;
}

DesignTest run_design_test(const Job& joint_in, const Effect& candidate, Executor& executor) {
  Job joint = joint_in;
  joint.optimiser = design_test_optimiser(joint_in);
  const OptimiserOptions& o = joint.optimiser;
  DesignTest out;
  bool seen = false;
  FitOptions fo;
  fo.emulator_stage = [&](const EmulatorStage& es, StageObjective& obj) {
    seen = true;
    const auto& names = obj.free_names();
    const std::size_t p = names.size();
    std::vector<double> fixed(p, std::numeric_limits<double>::quiet_NaN());
    std::vector<std::size_t> cand;
    Restriction bounds;
    const Eigen::Index q = static_cast<Eigen::Index>(candidate.parameters.size());
    for (std::size_t k = 0; k < candidate.parameters.size(); ++k) {
      const EffectParameter& ep = candidate.parameters[k];
      const auto it = std::find(names.begin(), names.end(), ep.name);
      if (it == names.end()) throw std::logic_error("design test: " + ep.name + " is not free in the joint job");
      const std::size_t j = static_cast<std::size_t>(it - names.begin());
      fixed[j] = obj.space().spec(ep.name).to_unit(ep.neutral);
      if (!std::isfinite(fixed[j]))
        throw std::invalid_argument("design test of '" + candidate.name + "': the neutral value of " + ep.name +
                                    " lies outside what its scale maps into the box (a log scale at 0?)");
      cand.push_back(j);
      // Neutral on a bound of the range: the alternative lives on one side (the chi-bar law).
      Eigen::RowVectorXd g = Eigen::RowVectorXd::Zero(q);
      if (ep.neutral <= ep.lower) {
        g(static_cast<Eigen::Index>(k)) = 1.0;
        bounds.add(g, 0.0, ep.name + " at its lower bound");
      } else if (ep.neutral >= ep.upper) {
        g(static_cast<Eigen::Index>(k)) = -1.0;
        bounds.add(g, 0.0, ep.name + " at its upper bound");
      }
    }
    // The stage's waves gather where the joint posterior is; when the candidate is strong that is
    // far from its neutral face, where the emulator is then least sure and the nested model's
    // misfit is misjudged (measured: a planted damping line's drop predicted at 1/28 of what its
    // refit reached; with face points taken from the best joint runs, nested misfits of the same
    // baseline 600 to 1200 between candidates). So the face gets waves of its own, as the baseline's
    // fit would: the nested mode and points spread around it on the face, until the nested mode
    // stays inside the last wave's span.
    std::uint64_t block = 1;
    for (const auto& jd : joint.datasets) block = std::max<std::uint64_t>(block, static_cast<std::uint64_t>(jd.replicates));
    std::vector<std::vector<double>> runs_u = es.runs_u;
    std::vector<Predictions> runs = es.runs;
    // Past the design's seeds and its confirmation's.
    std::size_t next_seed = es.runs_u.size() + static_cast<std::size_t>(o.confirm_sets);
    auto run_wave = [&](const std::vector<std::vector<double>>& us) {
      std::vector<StageObjective::Evaluation> ev;
      if (o.specimens == "fresh") {
        std::vector<std::uint64_t> seeds;
        for (std::size_t k = 0; k < us.size(); ++k) seeds.push_back(joint.seed + (kDesignSeedBlock + next_seed++) * block);
        ev = obj.evaluate_on(us, seeds);
      } else {
        ev = obj.evaluate(us);
      }
      for (std::size_t k = 0; k < us.size(); ++k) {
        runs_u.push_back(us[k]);
        runs.push_back(ev[k].predictions);
      }
    };
    const auto like0 = stage_likelihood(es);
    const auto starts0 = nested_starts(es, like0, fixed);
    std::vector<double> centre = like0.mode_with_fixed(starts0, fixed);
    std::vector<std::size_t> retuned;
    for (std::size_t j = 0; j < p; ++j)
      if (!std::isfinite(fixed[j])) retuned.push_back(j);
    const std::size_t per_wave = emulator_wave_points(o, p);
    const auto spread = sobol_points(per_wave, std::max<std::size_t>(1, retuned.size()));
    std::unique_ptr<PointEmulators> emulators;
    std::vector<double> u_nested = centre;
    double width = kFaceWidth;
    for (int w = 0; w < kFaceWaves; ++w) {
      std::vector<std::vector<double>> face = {centre};
      for (std::size_t k = 1; k < per_wave; ++k) {
        std::vector<double> u = centre;
        for (std::size_t r = 0; r < retuned.size(); ++r)
          u[retuned[r]] = std::clamp(centre[retuned[r]] + width * (2.0 * spread[k][r] - 1.0), 0.0, 1.0);
        face.push_back(u);
      }
      run_wave(face);
      emulators = std::make_unique<PointEmulators>(
          PointEmulators::fit(runs_u, runs, obj.point_names(), emulators ? emulators.get() : &es.emulators, false));
      const EmulatorLikelihood like(*emulators, es.y, es.sigma, es.priors);
      std::vector<std::vector<double>> nested = face;
      nested.insert(nested.end(), starts0.begin(), starts0.end());
      u_nested = like.mode_with_fixed(nested, fixed);
      bool inside = true;
      for (std::size_t j : retuned) inside = inside && std::fabs(u_nested[j] - centre[j]) <= 0.5 * width;
      if (inside) break;
      centre = u_nested;
    }
    const EmulatorLikelihood like(*emulators, es.y, es.sigma, es.priors);
    std::vector<std::vector<double>> full = {es.outcome.u, u_nested};
    for (const auto& u : es.runs_u) full.push_back(u);
    std::sort(full.begin() + 2, full.end(), [&](const auto& a, const auto& b) {
      return like.negative_log_posterior(a) < like.negative_log_posterior(b);
    });
    full.resize(std::min<std::size_t>(full.size(), 7));
    const auto u_full = like.mode(full);
    const double nlp_full = std::min(like.negative_log_posterior(u_full), like.negative_log_posterior(u_nested));
    const auto& u_best = like.negative_log_posterior(u_full) <= nlp_full ? u_full : u_nested;
    // The unit of the statistic: the full mode's misfit per degree of freedom when it exceeds 1
    // (Birge's ratio). The emulator's mean is off by more than its variance says wherever the
    // runs are sparse, and the candidate's freedom absorbs part of that error as if it were
    // signal: measured on null data, raw p < 0.01 in 4 of 24 tests with the stated σ as the unit,
    // the full modes' misfits 27 to 50 on 34 degrees of freedom.
    const double dof = static_cast<double>(es.y.size()) - static_cast<double>(p);
    out.scale = dof > 0 ? std::max(1.0, like.chi2(u_best) / dof) : 1.0;
    out.statistic = likelihood_ratio(*emulators, like, es.y, es.sigma, u_nested, u_best) / out.scale;
    const double sets = o.specimens == "fresh" ? std::max(1.0, static_cast<double>(o.confirm_sets)) : 1.0;
    out.chi2_nested = expected_weighted_ss(*emulators, es.y, es.sigma, u_nested, sets);
    out.chi2_full = expected_weighted_ss(*emulators, es.y, es.sigma, u_full, sets);
    out.chi_bar_weights = chi_bar_weights(candidate_information(like, u_nested, cand), bounds);
    out.p_value = chi_bar_upper_tail(out.statistic, out.chi_bar_weights);
    out.estimate.clear();
    for (std::size_t j : cand) out.estimate.push_back(obj.space().spec(names[j]).from_unit(u_full[j]));
    out.parameter_sets = runs_u.size();
    out.confirmation_agrees = es.confirmation.agrees;
    out.confirmation_p = es.confirmation.p_value;
    out.findings = es.findings;
  };
  const std::size_t sims0 = executor.simulations_run();
  out.fit = run_fit(joint, executor, fo);
  out.simulations = executor.simulations_run() - sims0;
  if (!seen) throw std::logic_error("design test: the joint job ran no emulator stage");
  return out;
}

}  // namespace tilth::calibration
