// The diagnosis's candidates tested through designs (design_test.hpp).
#include <algorithm>
#include <cmath>

#include "tilth/calibration/diagnosis/design_test.hpp"
#include "tilth/calibration/diagnosis/joint_job.hpp"

namespace tilth::calibration {

namespace {

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

void fill_candidate(Candidate& c, const Effect& e, const DesignTest& t, int n_rows) {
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
    std::vector<double> neutral;
    for (const auto& p : e.parameters) neutral.push_back(p.neutral);
    try {
      const DesignTest t = run_design_test(joint_job(job, fit, e, neutral), e, executor);
      fill_candidate(c, e, t, d.n_rows);
    } catch (const std::exception& ex) {
      c.status = "untested";
      c.reason = std::string("its design test failed: ") + ex.what();
    }
  }
  d.simulations += executor.simulations_run() - sims0;
}

void settle_by_refits(Diagnosis& d) {
  for (auto& c : d.candidates)
    if (c.significant && std::find(d.refit_to_settle.begin(), d.refit_to_settle.end(), c.effect) == d.refit_to_settle.end())
      d.refit_to_settle.push_back(c.effect);
}

}  // namespace tilth::calibration
