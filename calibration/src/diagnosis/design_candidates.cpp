// The diagnosis's candidates tested through designs (design_test.hpp).
#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "tilth/calibration/diagnosis/design_test.hpp"
#include "tilth/calibration/diagnosis/held_parameters.hpp"
#include "tilth/calibration/diagnosis/joint_job.hpp"
#include "tilth/solver/effect_parts.hpp"

namespace tilth::calibration {

namespace {

// Whether the candidate can change any prediction of the job: a held parameter always may; an
// effect on a DEM data set only where its solver part acts in that scenario kind (a tool's effect
// in a shear box has nothing to act on). Other simulators (analytic surrogates) are not judged.
// A design over a parameter that changes nothing would cost a joint fit and find T = 0.
bool acts_on_job(const Effect& e, const Job& job) {
  if (is_held_candidate(e.name)) return true;
  for (const auto& jd : job.datasets) {
    if (jd.simulator.rfind("dem.", 0) != 0) return true;
    if (e.solver_part.empty()) continue;
    const solver::EffectPartType* part = solver::find_effect_part(e.solver_part);
    if (part && part->can_act_in(jd.data.kind) && e.acts_in_dem(jd.data.kind)) return true;
  }
  return false;
}

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

void fill_candidate(Candidate& c, const Effect& e, const DesignTest& t, int n_rows, const FitResult& baseline) {
  const int q = static_cast<int>(e.parameters.size());
  ScoreTest& s = c.test;
  s.q = s.q_effective = q;
  s.LM = s.LM_exact = s.LM_unrestricted = t.statistic;
  s.S = s.predicted_drop = s.predicted_drop_unrestricted = std::max(0.0, t.chi2_nested - t.chi2_full);
  s.p_value = t.p_value;
  s.chi_bar_weights = t.chi_bar_weights;
  s.nu = s.nu_min = 1.0;  // re-tuning is inside the joint fit: what survives it is the statistic
  s.delta_aic = -t.statistic + 2.0 * q;
  s.delta_bic = -t.statistic + q * std::log(static_cast<double>(std::max(1, n_rows)));
  s.gamma_one_step = Eigen::VectorXd::Zero(q);
  nlohmann::json estimate = nlohmann::json::object();
  for (int j = 0; j < q; ++j) {
    CandidateParameter& cp = c.parameters[static_cast<std::size_t>(j)];
    cp.one_step = cp.start = t.estimate[static_cast<std::size_t>(j)];
    s.gamma_one_step(j) = cp.one_step - cp.neutral;
    const FittedParameter& fp = t.fit.parameter(cp.name);
    estimate[cp.name] = {{"value", num(fp.value)}, {"interval", {num(fp.interval_lo), num(fp.interval_hi)}},
                         {"identified", fp.identified}};
  }
  s.gamma_unrestricted = s.gamma_one_step;
  const ConfirmedDrop confirmed = confirmed_drop(baseline, t.fit);
  c.status = "ranked";
  c.evaluations = t.parameter_sets;
  c.design = {{"parameter_sets", t.parameter_sets},
              {"simulations", t.simulations},
              {"statistic", num(t.statistic)},
              {"statistic_scale", num(t.scale)},
              {"chi2_on_emulator_nested", num(t.chi2_nested)},
              {"chi2_on_emulator_full", num(t.chi2_full)},
              {"estimate", estimate},
              {"confirmation_agrees", t.confirmation_agrees},
              {"confirmation_p_value", num(t.confirmation_p)},
              {"refit_chi2", num(t.fit.chi2)},
              {"confirmed_drop", num(confirmed.drop)},
              {"confirmed_drop_sd", num(confirmed.sd)},
              {"findings", t.findings}};
  std::string said;
  for (const auto& f : t.findings) said += (said.empty() ? "" : "; ") + f;
  if (!said.empty()) c.reason = "its joint fit: " + said;
}

}  // namespace

void test_candidates_by_designs(Diagnosis& d, const std::vector<Effect>& sources, const Job& job, const FitResult& fit,
                                Executor& executor) {
  const std::size_t sims0 = executor.simulations_run();
  for (std::size_t ci = 0; ci < d.candidates.size(); ++ci) {
    Candidate& c = d.candidates[ci];
    if (c.status == "in_model") continue;
    const Effect& e = sources[ci];
    if (!acts_on_job(e, job)) {
      c.status = "no_signature";
      c.reason = "it acts in none of the job's scenarios (its solver part has nothing to act on there)";
      continue;
    }
    std::vector<double> neutral;
    for (const auto& p : e.parameters) neutral.push_back(p.neutral);
    try {
      // The job's emulator options, from a stage when its top level is another method: the same
      // ones `--add` refits with (add_effect.cpp), so its runs come from the store.
      Job joint = joint_job(job, fit, e, neutral);
      joint.optimiser = design_test_optimiser(job);
      const DesignTest t = run_design_test(joint, e, executor);
      fill_candidate(c, e, t, d.n_rows, fit);
    } catch (const std::exception& ex) {
      c.status = "untested";
      c.reason = std::string("its design test failed: ") + ex.what();
    }
  }
  d.simulations += executor.simulations_run() - sims0;
}

ConfirmedDrop confirmed_drop(const FitResult& before, const FitResult& after) {
  ConfirmedDrop out;
  if (before.points.size() != after.points.size()) return out;
  double var = 0.0;
  for (std::size_t i = 0; i < before.points.size(); ++i) {
    const PointResult &b = before.points[i], &a = after.points[i];
    if (!b.ok || !a.ok) continue;
    for (const PointResult* p : {&b, &a}) {
      const double w = p->sigma * p->sigma + p->prediction_se * p->prediction_se;
      const double r2 = (p->measured - p->prediction) * (p->measured - p->prediction) / w;
      const double kappa = p->prediction_se * p->prediction_se / w;
      // E[r²] = μ² + κ: the squared mean misfit is r² − κ (unbiased, floored at 0).
      var += 4.0 * std::max(0.0, r2 - kappa) * kappa + 2.0 * kappa * kappa;
      out.drop += p == &b ? r2 : -r2;
    }
    ++out.points;
  }
  out.sd = std::sqrt(var);
  return out;
}

void require_confirmed_drops(Diagnosis& d) {
  // Measured on the chaotic stand-in (bench_designs_battery, SEED 1798112460): weak planted effects
  // whose baselines fit to RMS 1.04-1.05 were significant on their emulators, and their confirmed
  // refits ended no better than the baselines (drops -0.2 times the predicted).
  for (auto& c : d.candidates) {
    if (!c.significant || c.design.is_null()) continue;
    const double drop = c.design.value("confirmed_drop", 0.0), sd = c.design.value("confirmed_drop_sd", 0.0);
    const bool confirmed = drop > kConfirmZ * sd;
    c.design["confirmed"] = confirmed;
    if (confirmed) continue;
    c.significant = false;
    // The findings list each ranked candidate's reason (diagnosis.cpp).
    const std::string why = fmt::format(
        "significant on its emulator (Bonferroni p = {:.3g}), but its joint fit's confirmation on the model fell by "
        "{:.4g} in weighted SS, within {} times that drop's scatter ({:.3g}): not taken as evidence",
        c.p_bonferroni, drop, kConfirmZ, sd);
    c.reason = c.reason.empty() ? why : c.reason + "; " + why;
  }
}

void settle_by_refits(Diagnosis& d) {
  for (auto& c : d.candidates)
    if (c.significant && std::find(d.refit_to_settle.begin(), d.refit_to_settle.end(), c.effect) == d.refit_to_settle.end())
      d.refit_to_settle.push_back(c.effect);
}

}  // namespace tilth::calibration
