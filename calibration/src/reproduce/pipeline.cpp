// The reproduction pipeline: verify → static stage → dynamic baseline → diagnosis → add the
// effect and refit → report. Every stage is an ordinary job of the fitting engine, so what
// `tilth reproduce` does can be redone stage by stage with `tilth fit` and `tilth diagnose`.
#include "tilth/calibration/reproduce/pipeline.hpp"
#include "tilth/calibration/reproduce/refit_restart.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <mutex>
#include <vector>

#include <fmt/format.h>

#include "tilth/calibration/effects/effect.hpp"
#include "tilth/calibration/fit/fit.hpp"
#include "tilth/calibration/reproduce/report.hpp"

namespace tilth::calibration {

namespace fs = std::filesystem;

namespace {

// Counts what actually ran (not cache hits) and its simulator wall time, for the report's
// "wall time per run" beside the paper's 1–28 hours.
class CountingExecutor final : public Executor {
 public:
  explicit CountingExecutor(Executor& inner) : inner_(inner) {}
  std::vector<SimulationResult> run(const std::vector<SimulationRequest>& batch) override {
    auto results = inner_.run(batch);
    std::lock_guard lock(mutex_);
    for (const auto& r : results) {
      if (r.from_cache) {
        ++hits_;
      } else {
        ++runs_;
        wall_ += r.wall_s;
      }
    }
    return results;
  }
  std::size_t simulations_run() const override { return runs_; }
  std::size_t cache_hits() const override { return hits_; }
  double wall() const { return wall_; }

 private:
  Executor& inner_;
  std::mutex mutex_;
  std::size_t runs_ = 0, hits_ = 0;
  double wall_ = 0.0;
};

bool contains(const std::vector<std::string>& v, const std::string& s) { return std::find(v.begin(), v.end(), s) != v.end(); }

double plan_value(const nlohmann::json& v) {
  if (v.is_number()) return v.get<double>();
  if (v.is_object() && v.contains("start")) return v.at("start").get<double>();
  if (v.is_object() && v.contains("value")) return v.at("value").get<double>();
  return 0.0;
}

// priors: name → (mean, sd) attached to parameters free in this stage.
nlohmann::json stage_parameters(const ReproducePlan& plan, const std::vector<std::string>& free, const ParameterMap& held,
                                const std::map<std::string, std::pair<double, double>>& priors = {}) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [name, v] : plan.parameters.items()) {
    if (v.is_object() && v.contains("tie")) {
      out[name] = v;
      continue;
    }
    const auto h = held.find(name);
    if (contains(free, name)) {
      nlohmann::json p = v;
      if (h != held.end()) {
        const double lo = v.at("bounds")[0].get<double>(), hi = v.at("bounds")[1].get<double>();
        p["start"] = std::clamp(h->second, lo, hi);
        p.erase("value");
      }
      const auto pr = priors.find(name);
      if (pr != priors.end()) p["prior"] = {{"mean", pr->second.first}, {"sd", pr->second.second}};
      out[name] = p;
    } else {
      out[name] = h != held.end() ? h->second : plan_value(v);
    }
  }
  return out;
}

nlohmann::json stage_datasets(const ReproducePlan& plan, const std::vector<std::string>& ids) {
  nlohmann::json ds = nlohmann::json::array();
  for (const auto& id : ids) {
    const auto& d = plan.dataset(id);
    nlohmann::json e = {{"id", d.id}, {"file", d.file}, {"simulator", d.simulator}};
    if (!d.scenario.is_null()) e["scenario"] = d.scenario;
    write_specimen_fields(e, d.replicates, d.min_replicates, d.scatter_probes);
    ds.push_back(e);
  }
  return ds;
}

nlohmann::json job_document(const ReproducePlan& plan, const std::string& stage, const PlanStage& s, const ParameterMap& held,
                            const std::map<std::string, std::pair<double, double>>& priors = {}) {
  nlohmann::json j = {{"name", plan.name + ": " + stage},
                      {"description", "stage '" + stage + "' of the reproduction plan " + plan.path},
                      {"datasets", stage_datasets(plan, s.datasets)},
                      {"parameters", stage_parameters(plan, s.free, held, priors)},
                      {"seed", plan.seed}};
  const nlohmann::json& opt = s.optimiser.is_null() ? plan.optimiser : s.optimiser;
  if (!opt.is_null()) j["optimiser"] = opt;
  if (!plan.uncertainty.is_null()) j["uncertainty"] = plan.uncertainty;
  return j;
}

// Runs one job with a progress display; writes its fit directory.
FitResult fit_stage(const Job& job, Executor& exec, const std::string& dir, const ReproduceOptions& o,
                    const std::string& label) {
  Progress progress(o.progress);
  bool started = false;
  FitOptions fo;
  fo.progress = [&](const FitProgress& p) {
    if (!started) {
      progress.start(static_cast<std::size_t>(std::max(0, p.max_evaluations)), label);
      started = true;
    }
    progress.tick(p.best);
  };
  FitResult r = run_fit(job, exec, fo);
  progress.finish();
  write_fit_directory(dir, job, r);
  return r;
}

void say(const ReproduceOptions& o, const std::string& s) {
  if (o.log) o.log(s);
}

}  // namespace

nlohmann::json static_job_document(const ReproducePlan& plan) { return job_document(plan, "static stage", plan.static_stage, {}); }

nlohmann::json dynamic_job_document(const ReproducePlan& plan, const FitResult& static_fit) {
  std::map<std::string, std::pair<double, double>> priors;
  if (plan.dynamic_stage.prior_from_static)
    for (const auto& p : static_fit.parameters)
      if (p.free && contains(plan.dynamic_stage.free, p.name) && std::isfinite(p.se) && p.se > 0.0)
        priors[p.name] = {p.value, p.se};
  return job_document(plan, "dynamic baseline", plan.dynamic_stage, static_fit.values(), priors);
}

nlohmann::json diagnosis_job_document(const ReproducePlan& plan, const FitResult& baseline) {
  std::vector<std::string> ids = plan.static_stage.datasets;
  for (const auto& id : plan.dynamic_stage.datasets)
    if (!contains(ids, id)) ids.push_back(id);
  // Re-tunable: the dynamic stage's free parameters, as in the baseline. The static values stay
  // held as the dynamic stage holds them. Freeing them too was tried on the reduced DEM: their
  // soil-bin sensitivities are differences of chaotic cuts, mostly scatter, and that scatter
  // absorbed the damping line's signature (LM 21 -> 1).
  PlanStage joint = plan.dynamic_stage;  // its optimiser's difference step: the soil-bin columns are cache hits
  joint.datasets = ids;
  // With the static sets' scatter probes: the diagnosis weighs each single-specimen row by its
  // scatter between specimens (tested_rows.cpp, test_scale).
  return job_document(plan, "diagnosis (every data set)", joint, baseline.values());
}

Reproduction run_reproduction(const ReproducePlan& plan, Executor& executor, const ReproduceOptions& options) {
  if (options.out_dir.empty()) throw std::invalid_argument("run_reproduction: no output directory");
  const auto t0 = std::chrono::steady_clock::now();
  verify_plan_files(plan);  // before any simulation
  const auto names = simulator_names();
  for (const auto& d : plan.datasets)
    if (!contains(names, d.simulator)) {
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      throw std::runtime_error("plan '" + plan.path + "': data set '" + d.id + "' needs simulator '" + d.simulator +
                               "', which this build does not provide (registered: " + list + ")");
    }
  CountingExecutor exec(executor);
  Reproduction r;
  r.plan = plan;
  const fs::path out(options.out_dir);
  fs::create_directories(out / "static");
  fs::create_directories(out / "dynamic");

  // 1. Static stage.
  say(options, "static stage: fitting " + std::to_string(plan.static_stage.free.size()) + " parameters on " +
                   std::to_string(plan.static_stage.datasets.size()) + " data sets");
  const nlohmann::json sdoc = static_job_document(plan);
  write_file_atomically((out / "static" / "job_input.json").string(), sdoc.dump(2) + "\n");
  r.static_job = job_from_json(sdoc, (out / "static" / "job_input.json").string());
  r.static_fit = fit_stage(r.static_job, exec, (out / "static").string(), options, "static stage");

  // 2. Dynamic baseline, static values held, no effect.
  say(options, "dynamic baseline: fitting " + std::to_string(plan.dynamic_stage.free.size()) +
                   " parameters on the soil bin, static values held, no damping");
  const nlohmann::json ddoc = dynamic_job_document(plan, r.static_fit);
  write_file_atomically((out / "dynamic" / "job_input.json").string(), ddoc.dump(2) + "\n");
  r.dynamic_job = job_from_json(ddoc, (out / "dynamic" / "job_input.json").string());
  r.baseline = fit_stage(r.dynamic_job, exec, (out / "dynamic").string(), options, "dynamic baseline");

  // 3. Diagnosis. With every data set in view an effect is tested where it acts: rolling
  // resistance also raises the shear-box strength the static stage matched, and the score test
  // charges it for that; the damping line (tool speed) leaves the shear box alone.
  say(options, "diagnosis: testing the registered effects against the baseline's residuals" +
                   std::string(plan.diagnosis_all_datasets ? " on every data set" : " on the dynamic data"));
  if (plan.diagnosis_all_datasets) {
    fs::create_directories(out / "diagnosis");
    const nlohmann::json jdoc = diagnosis_job_document(plan, r.baseline);
    write_file_atomically((out / "diagnosis" / "job_input.json").string(), jdoc.dump(2) + "\n");
    r.diagnosis_job = job_from_json(jdoc, (out / "diagnosis" / "job_input.json").string());
    r.diagnosis_fit = evaluate_fit(r.diagnosis_job, exec);
    write_fit_directory((out / "diagnosis").string(), r.diagnosis_job, r.diagnosis_fit);
  } else {
    r.diagnosis_job = r.dynamic_job;
    r.diagnosis_fit = r.baseline;
  }
  DiagnosisOptions dopt;
  dopt.effects = plan.diagnosis_effects;
  r.diagnosis = diagnose(r.diagnosis_job, r.diagnosis_fit, exec, dopt);
  write_diagnosis((out / (plan.diagnosis_all_datasets ? "diagnosis" : "dynamic")).string(), r.diagnosis);

  // 4. Add the effect and refit: "top" the diagnosis's first significant candidate; "best" that one
  // and every runner-up whose order against it the trials do not settle (Diagnosis::refit_to_settle,
  // trial_step.hpp), each refitted and the best refit kept, as `tilth diagnose DIR --add best`
  // does; otherwise the effect the plan names.
  std::vector<std::string> to_refit;
  if (plan.add_effect == "top" || plan.add_effect == "best") {
    for (const auto& c : r.diagnosis.candidates)
      if (c.rank == 1 && c.significant) to_refit = {c.effect};
    if (plan.add_effect == "best" && !to_refit.empty()) to_refit = r.diagnosis.refit_to_settle;
  } else {
    to_refit = {plan.add_effect};
  }
  std::vector<AddEffectResult> refits;
  for (std::size_t k = 0; k < to_refit.size(); ++k) {
    const std::string& effect = to_refit[k];
    say(options, "adding '" + effect + "' and refitting" +
                     (to_refit.size() > 1 ? fmt::format(" ({} of {}: the order is not settled)", k + 1, to_refit.size())
                                          : std::string()));
    AddEffectResult added = add_effect(r.dynamic_job, r.baseline, effect, exec, dopt);
    // A refit that stopped short of half the predicted drop gets one space-filling restart
    // (refit_restart.hpp): at a clamped law its start can sit on the flat side. The first effect's
    // restart keeps the directory it always had.
    const std::string restart_dir = k == 0 ? "restart" : "restart_" + effect;
    restart_short_refit(
        added, r.baseline, dopt,
        [&](const Job& j) { return fit_stage(j, exec, (out / "dynamic" / restart_dir).string(), options, "refit restart"); },
        [&](const std::string& s) { say(options, s); });
    note_alternative(added, r.diagnosis);  // a refit stretched to its limit names the runner-up
    refits.push_back(std::move(added));
  }
  if (!refits.empty()) {
    std::size_t keep = 0;
    if (refits.size() > 1) {
      const AddedComparison c = compare_added_effects(refits);
      keep = c.order.front();
      r.settle_finding = c.finding;
      say(options, c.finding);
      write_file_atomically((out / "dynamic" / "compare_added.md").string(), c.markdown);
    }
    // The kept refit is written last, so dynamic/before_after.json is its.
    for (std::size_t k = 0; k < refits.size(); ++k)
      if (k != keep) {
        write_add_effect((out / "dynamic").string(), refits[k], r.baseline);
        r.also_refitted.push_back(refits[k].effect);
      }
    write_add_effect((out / "dynamic").string(), refits[keep], r.baseline);
    r.added = std::move(refits[keep]);
    r.effect = r.added.effect;
    r.effect_added = true;
  } else {
    say(options, "no registered effect is significant: nothing added");
  }

  r.simulations = exec.simulations_run();
  r.cache_hits = exec.cache_hits();
  r.simulation_wall_s = exec.wall();
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.report = reproduction_json(r);
  if (options.write_report) {
    write_file_atomically((out / "report.json").string(), r.report.dump(2) + "\n");
    write_reproduction_report(out.string(), r);
  }
  return r;
}

}  // namespace tilth::calibration
