// Job files: parse, validate (every fault, with file and field) and write back resolved.
#include "tilth/calibration/fit/job.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "tilth/calibration/data/names.hpp"
#include "tilth/calibration/simulation.hpp"

namespace tilth::calibration {

namespace fs = std::filesystem;

namespace {

const std::set<std::string> kJobKeys = {"name",   "description", "simulator", "scenario",    "datasets", "parameters",
                                        "laws",   "optimiser",   "loss",      "uncertainty", "seed",     "stages"};
const std::set<std::string> kMethods = {"bobyqa", "sbplx", "lm", "global", "emulator"};

std::set<std::string> allowed_optimiser_keys(const std::string& method) {
  std::set<std::string> k = {"method", "max_evaluations", "diff_step"};
  if (method == "bobyqa" || method == "sbplx") k.insert({"xtol", "ftol", "initial_step"});
  if (method == "lm") k.insert({"xtol", "ftol"});
  if (method == "global") k.insert({"points", "design", "local", "xtol", "ftol", "initial_step"});
  if (method == "emulator")
    k.insert({"design", "design_points", "wave_points", "design_points_per_parameter", "wave_points_per_parameter", "budget_runs",
              "specimens", "confirm_sets", "interval_tolerance"});
  return k;
}

std::string join(const std::set<std::string>& s) {
  std::string out;
  for (const auto& x : s) { if (!out.empty()) out += ", "; out += x; }
  return out;
}

}  // namespace

OptimiserOptions parse_optimiser(const nlohmann::json& j, const std::string& file, const std::string& field,
                                 std::vector<Fault>& faults, const OptimiserOptions& defaults) {
  OptimiserOptions o = defaults;
  auto fault = [&](const std::string& f, const std::string& msg) { faults.push_back({file, field + f, msg}); };
  if (!j.is_object()) {
    fault("", "expected an object {method, ...options}");
    return o;
  }
  if (j.contains("method")) {
    if (!j.at("method").is_string() || !kMethods.count(j.at("method").get<std::string>())) {
      fault(".method", "expected one of " + join(kMethods) + ", got " + j.at("method").dump());
      return o;
    }
    o.method = j.at("method").get<std::string>();
  }
  const auto allowed = allowed_optimiser_keys(o.method);
  for (const auto& [k, v] : j.items())
    if (!allowed.count(k)) fault("." + k, "unknown option for method '" + o.method + "'; allowed: " + join(allowed));
  auto positive = [&](const char* key, double& dst, double max) {
    if (!j.contains(key)) return;
    const auto& v = j.at(key);
    if (!v.is_number() || v.get<double>() <= 0 || v.get<double>() > max)
      fault(std::string(".") + key, "expected a number in (0, " + nlohmann::json(max).dump() + "], got " + v.dump());
    else dst = v.get<double>();
  };
  auto count = [&](const char* key, int& dst) {
    if (!j.contains(key)) return;
    const auto& v = j.at(key);
    if (!v.is_number_integer() || v.get<long long>() < 1 || v.get<long long>() > 10000000)
      fault(std::string(".") + key, "expected a positive integer, got " + v.dump());
    else dst = v.get<int>();
  };
  if (allowed.count("xtol")) positive("xtol", o.xtol, 0.5);
  if (allowed.count("ftol")) positive("ftol", o.ftol, 1.0);
  if (allowed.count("initial_step")) positive("initial_step", o.initial_step, 1.0);
  positive("diff_step", o.diff_step, 0.25);
  count("max_evaluations", o.max_evaluations);
  if (allowed.count("points")) count("points", o.points);
  if (allowed.count("design") && j.contains("design")) {
    if (j.at("design") != "lhs" && j.at("design") != "sobol") fault(".design", "expected \"lhs\" or \"sobol\", got " + j.at("design").dump());
    else o.design = j.at("design").get<std::string>();
  }
  if (allowed.count("design_points")) {
    count("design_points", o.design_points);
    count("wave_points", o.wave_points);
    count("design_points_per_parameter", o.design_points_per_parameter);
    count("wave_points_per_parameter", o.wave_points_per_parameter);
    for (const char* fixed : {"design_points", "wave_points"})
      if (j.contains(fixed) && j.contains(std::string(fixed) + "_per_parameter"))
        fault(std::string(".") + fixed + "_per_parameter",
              std::string("give either ") + fixed + " (a count) or " + fixed + "_per_parameter (a count per free parameter), not both");
    count("budget_runs", o.budget_runs);
    count("confirm_sets", o.confirm_sets);
    positive("interval_tolerance", o.interval_tolerance, 1.0);
    if (j.contains("specimens")) {
      if (j.at("specimens") != "fresh" && j.at("specimens") != "common")
        fault(".specimens", "expected \"fresh\" or \"common\", got " + j.at("specimens").dump());
      else o.specimens = j.at("specimens").get<std::string>();
    }
  }
  if (allowed.count("local") && j.contains("local")) {
    const auto& l = j.at("local");
    if (l != "bobyqa" && l != "sbplx" && l != "lm") fault(".local", "expected bobyqa, sbplx or lm, got " + l.dump());
    else o.local = l.get<std::string>();
  }
  return o;
}

nlohmann::json optimiser_to_json(const OptimiserOptions& o) {
  nlohmann::json j = {{"method", o.method}, {"diff_step", o.diff_step}};
  if (o.max_evaluations) j["max_evaluations"] = o.max_evaluations;
  if (o.method != "lm") j["initial_step"] = o.initial_step;
  j["xtol"] = o.xtol;
  j["ftol"] = o.ftol;
  if (o.method == "global") {
    if (o.points) j["points"] = o.points;
    j["design"] = o.design;
    j["local"] = o.local;
  }
  if (o.method == "emulator") {
    j.erase("initial_step");
    j.erase("xtol");
    j.erase("ftol");
    j["design"] = o.design;
    if (o.design_points) j["design_points"] = o.design_points;
    if (o.wave_points) j["wave_points"] = o.wave_points;
    if (o.design_points_per_parameter) j["design_points_per_parameter"] = o.design_points_per_parameter;
    if (o.wave_points_per_parameter) j["wave_points_per_parameter"] = o.wave_points_per_parameter;
    if (o.budget_runs) j["budget_runs"] = o.budget_runs;
    j["specimens"] = o.specimens;
    j["confirm_sets"] = o.confirm_sets;
    j["interval_tolerance"] = o.interval_tolerance;
  }
  return j;
}

DocumentKind detect_document_kind(const nlohmann::json& doc) {
  if (!doc.is_object()) return DocumentKind::unknown;
  if (doc.contains("datasets") || doc.contains("parameters") || doc.contains("optimiser") || doc.contains("stages"))
    return DocumentKind::job;
  if (doc.contains("points") || doc.contains("provenance") || doc.contains("kind")) return DocumentKind::dataset;
  return DocumentKind::unknown;
}

namespace {

// Parses everything; `faults` collects every problem. Data sets are loaded when their file is valid.
Job parse_job(const nlohmann::json& doc, const std::string& file, std::vector<Fault>& faults) {
  Job job;
  auto fault = [&](const std::string& field, const std::string& msg) { faults.push_back({file, field, msg}); };
  if (!doc.is_object()) {
    fault("", "expected a JSON object (a job)");
    return job;
  }
  std::error_code ec;
  job.path = fs::absolute(file, ec).lexically_normal().string();
  const fs::path base = fs::path(job.path).parent_path();
  job.raw = doc;
  for (const auto& [k, v] : doc.items())
    if (!kJobKeys.count(k)) fault(k, "unknown field; expected " + join(kJobKeys));
  job.name = doc.contains("name") && doc.at("name").is_string() ? doc.at("name").get<std::string>()
                                                                 : fs::path(file).stem().string();
  const auto registered = simulator_names();
  auto check_simulator = [&](const std::string& name, const std::string& field) {
    if (std::find(registered.begin(), registered.end(), name) == registered.end())
      fault(field, "unknown simulator '" + name + "'; registered: " + join({registered.begin(), registered.end()}));
  };
  if (doc.contains("simulator")) {
    if (!doc.at("simulator").is_string()) fault("simulator", "expected a simulator name");
    else {
      job.simulator = doc.at("simulator").get<std::string>();
      check_simulator(job.simulator, "simulator");
    }
  }
  job.scenario = doc.value("scenario", nlohmann::json::object());
  if (!job.scenario.is_object()) fault("scenario", "expected an object");

  // Data sets
  std::set<std::string> ids;
  if (!doc.contains("datasets") || !doc.at("datasets").is_array() || doc.at("datasets").empty()) {
    fault("datasets", "missing; expected a non-empty array of data-set files (paths relative to the job file)");
  } else {
    const auto& ds = doc.at("datasets");
    for (std::size_t i = 0; i < ds.size(); ++i) {
      const std::string at = "datasets[" + std::to_string(i) + "]";
      JobDataSet jd;
      jd.simulator = job.simulator;
      nlohmann::json entry_scenario = nlohmann::json::object();
      std::string rel;
      if (ds[i].is_string()) {
        rel = ds[i].get<std::string>();
      } else if (ds[i].is_object()) {
        for (const auto& [k, v] : ds[i].items())
          if (k != "file" && k != "id" && k != "simulator" && k != "scenario" && k != "replicates" && k != "min_replicates" &&
              k != "scatter_probes")
            fault(at + "." + k, "unknown field; expected file, id, simulator, scenario, replicates, min_replicates, scatter_probes");
        if (!ds[i].contains("file") || !ds[i].at("file").is_string()) {
          fault(at + ".file", "missing; expected the data-set path");
          continue;
        }
        rel = ds[i].at("file").get<std::string>();
        if (ds[i].contains("id")) jd.id = ds[i].at("id").is_string() ? ds[i].at("id").get<std::string>() : "";
        if (ds[i].contains("simulator")) {
          if (!ds[i].at("simulator").is_string()) fault(at + ".simulator", "expected a simulator name");
          else {
            jd.simulator = ds[i].at("simulator").get<std::string>();
            check_simulator(jd.simulator, at + ".simulator");
          }
        }
        if (ds[i].contains("scenario")) {
          if (!ds[i].at("scenario").is_object()) fault(at + ".scenario", "expected an object");
          else entry_scenario = ds[i].at("scenario");
        }
        for (const auto& [field, why] : read_specimen_fields(ds[i], {jd.replicates, jd.min_replicates, jd.scatter_probes}))
          fault(at + "." + field, why);
      } else {
        fault(at, "expected a path or {file, id, simulator, scenario, replicates, min_replicates, scatter_probes}");
        continue;
      }
      if (jd.simulator.empty()) fault(at + ".simulator", "no simulator: give one here or at the job's top level");
      const fs::path p = fs::path(rel).is_absolute() ? fs::path(rel) : base / rel;
      jd.file = p.lexically_normal().string();
      if (jd.id.empty()) jd.id = p.stem().string();
      if (!ids.insert(jd.id).second) fault(at + ".id", "duplicate data-set id '" + jd.id + "'");
      if (!fs::exists(p)) {
        fault(at, "data-set file '" + jd.file + "' does not exist");
        continue;
      }
      try {
        jd.data = load_dataset(jd.file);
      } catch (const InputError& e) {
        faults.insert(faults.end(), e.faults().begin(), e.faults().end());
        continue;
      }
      jd.scenario = job.scenario.is_object() ? job.scenario : nlohmann::json::object();
      jd.scenario.merge_patch(jd.data.scenario);
      jd.scenario.merge_patch(entry_scenario);
      job.datasets.push_back(std::move(jd));
    }
  }

  job.parameters = parse_parameters(doc.value("parameters", nlohmann::json()), file, faults);
  if (doc.contains("laws")) job.laws = parse_laws(doc.at("laws"), file, faults);
  for (std::size_t i = 0; i < job.laws.size(); ++i)
    for (const auto* name : {&job.laws[i].intercept, &job.laws[i].slope})
      if (!job.parameters.has(*name))
        fault("laws[" + std::to_string(i) + "]." + (name == &job.laws[i].intercept ? "intercept" : "slope"),
              "'" + *name + "' is not a parameter of this job");

  if (doc.contains("optimiser")) job.optimiser = parse_optimiser(doc.at("optimiser"), file, "optimiser", faults);

  if (doc.contains("loss")) {
    const auto& l = doc.at("loss");
    const auto type = l.is_string() ? l : (l.is_object() ? l.value("type", nlohmann::json()) : nlohmann::json());
    if (type == "none") job.loss.type = LossType::none;
    else if (type == "huber") job.loss.type = LossType::huber;
    else if (type == "cauchy") job.loss.type = LossType::cauchy;
    else fault(l.is_object() ? "loss.type" : "loss", "expected none, huber or cauchy, got " + type.dump());
    if (l.is_object()) {
      for (const auto& [k, v] : l.items())
        if (k != "type" && k != "scale") fault("loss." + k, "unknown field; expected type, scale");
      if (l.contains("scale")) {
        if (!l.at("scale").is_number() || l.at("scale").get<double>() <= 0) fault("loss.scale", "expected a number > 0 (in σ)");
        else job.loss.scale = l.at("scale").get<double>();
      }
    }
  }
  if (doc.contains("uncertainty"))
    for (const auto& [field, why] : read_uncertainty_fields(doc.at("uncertainty"), job.uncertainty)) fault(field, why);
  if (doc.contains("seed")) {
    if (!doc.at("seed").is_number_unsigned()) fault("seed", "expected a non-negative integer, got " + doc.at("seed").dump());
    else job.seed = doc.at("seed").get<std::uint64_t>();
  }

  // Stages
  if (doc.contains("stages")) {
    const auto& st = doc.at("stages");
    if (!st.is_array() || st.empty()) fault("stages", "expected a non-empty array of stages");
    else
      for (std::size_t i = 0; i < st.size(); ++i) {
        const std::string at = "stages[" + std::to_string(i) + "]";
        const auto& s = st[i];
        if (!s.is_object()) {
          fault(at, "expected an object {name, type, datasets, free, optimiser}");
          continue;
        }
        Stage stage;
        stage.name = s.contains("name") && s.at("name").is_string() ? s.at("name").get<std::string>() : "stage" + std::to_string(i + 1);
        const std::string type = s.value("type", std::string("fit"));
        static const std::set<std::string> fit_keys = {"name", "type", "datasets", "free", "optimiser", "note"};
        static const std::set<std::string> ppl_keys = {"name", "type", "datasets", "intercept", "slope", "covariate", "optimiser", "note"};
        if (type == "fit") stage.type = StageType::fit;
        else if (type == "per_point_then_line") stage.type = StageType::per_point_then_line;
        else {
          fault(at + ".type", "expected fit or per_point_then_line, got \"" + type + "\"");
          continue;
        }
        const auto& keys = stage.type == StageType::fit ? fit_keys : ppl_keys;
        for (const auto& [k, v] : s.items())
          if (!keys.count(k)) fault(at + "." + k, "unknown field for a " + type + " stage; expected " + join(keys));
        if (s.contains("datasets")) {
          if (!s.at("datasets").is_array()) fault(at + ".datasets", "expected an array of data-set ids");
          else
            for (const auto& d : s.at("datasets")) {
              const std::string id = d.is_string() ? d.get<std::string>() : d.dump();
              if (!ids.count(id)) fault(at + ".datasets", "unknown data-set id '" + id + "'");
              stage.datasets.push_back(id);
            }
        }
        auto check_param = [&](const std::string& name, const std::string& field) {
          if (!job.parameters.has(name)) {
            fault(field, "'" + name + "' is not a parameter of this job");
            return;
          }
          const auto& spec = job.parameters.spec(name);
          if (spec.tie) fault(field, "'" + name + "' is tied; fit its target instead");
          else if (!(spec.lower < spec.upper)) fault(field, "'" + name + "' has no bounds; a fitted parameter needs [lower, upper]");
        };
        if (stage.type == StageType::fit) {
          if (!s.contains("free") || !s.at("free").is_array() || s.at("free").empty())
            fault(at + ".free", "missing; expected the names of the parameters this stage fits");
          else
            for (std::size_t k = 0; k < s.at("free").size(); ++k) {
              const auto& n = s.at("free")[k];
              if (!n.is_string()) {
                fault(at + ".free[" + std::to_string(k) + "]", "expected a parameter name");
                continue;
              }
              stage.free.push_back(n.get<std::string>());
              check_param(stage.free.back(), at + ".free[" + std::to_string(k) + "]");
            }
        } else {
          for (auto [key, dst] : {std::pair<const char*, std::string*>{"intercept", &stage.intercept}, {"slope", &stage.slope},
                                  {"covariate", &stage.covariate}}) {
            if (!s.contains(key) || !s.at(key).is_string()) {
              fault(at + "." + key, "missing; expected a name");
              continue;
            }
            *dst = s.at(key).get<std::string>();
          }
          if (!stage.intercept.empty()) check_param(stage.intercept, at + ".intercept");
          if (!stage.slope.empty()) check_param(stage.slope, at + ".slope");
          if (!stage.covariate.empty() && !is_known(NameKind::covariate, stage.covariate))
            fault(at + ".covariate", "unknown covariate '" + stage.covariate + "'");
          stage.free = {stage.intercept, stage.slope};
        }
        stage.optimiser = s.contains("optimiser") ? parse_optimiser(s.at("optimiser"), file, at + ".optimiser", faults, job.optimiser)
                                                  : job.optimiser;
        job.stages.push_back(stage);
      }
  } else if (job.parameters.n_free() == 0 && !job.parameters.specs().empty()) {
    fault("parameters", "no free parameter: nothing to fit (give bounds and leave at least one parameter unfixed)");
  }
  // The emulator's likelihood is Gaussian in the data noise plus its own variance: a robust loss
  // has no place in it, and silently dropping one would fit another problem than the job states.
  bool emulator = job.optimiser.method == "emulator";
  for (const auto& st : job.stages) emulator = emulator || st.optimiser.method == "emulator";
  if (emulator && job.loss.type != LossType::none)
    fault("loss", "the emulator method fits a Gaussian likelihood; expected no loss (or \"none\") with it");
  return job;
}

}  // namespace

std::vector<Fault> validate_job(const nlohmann::json& doc, const std::string& file) {
  std::vector<Fault> faults;
  parse_job(doc, file, faults);
  return faults;
}

Job job_from_json(const nlohmann::json& doc, const std::string& file) {
  std::vector<Fault> faults;
  Job job = parse_job(doc, file, faults);
  throw_if_faults(faults);
  return job;
}

double UncertaintyOptions::covariance_factor(double chi2, int dof) const {
  if (dof <= 0 || !std::isfinite(chi2)) return 1.0;
  if (scale_by_chi2) return chi2 / dof;
  // Birge ratio (the Particle Data Group's scale factor): the stated σ stays the unit, but a
  // misfit beyond it widens the intervals instead of leaving them at the noise the data state.
  if (birge_ratio) return std::max(1.0, chi2 / dof);
  return 1.0;
}

std::vector<std::pair<std::string, std::string>> read_uncertainty_fields(const nlohmann::json& u, UncertaintyOptions& out) {
  std::vector<std::pair<std::string, std::string>> bad;
  if (!u.is_object()) return {{"uncertainty", "expected an object {scale_by_chi2, birge_ratio, rank_tolerance}"}};
  for (const auto& [k, v] : u.items()) {
    if (k == "scale_by_chi2" || k == "birge_ratio") {
      if (!v.is_boolean()) bad.push_back({"uncertainty." + k, "expected true or false"});
      else (k == "scale_by_chi2" ? out.scale_by_chi2 : out.birge_ratio) = v.get<bool>();
    } else if (k == "rank_tolerance") {
      if (!v.is_number() || v.get<double>() <= 0 || v.get<double>() >= 1)
        bad.push_back({"uncertainty.rank_tolerance", "expected a number in (0, 1)"});
      else out.rank_tolerance = v.get<double>();
    } else {
      bad.push_back({"uncertainty." + k, "unknown field; expected scale_by_chi2, birge_ratio, rank_tolerance"});
    }
  }
  if (out.scale_by_chi2 && out.birge_ratio)
    bad.push_back({"uncertainty.birge_ratio", "cannot be true together with scale_by_chi2 (which already scales by chi2/dof, also below 1)"});
  return bad;
}

std::vector<std::pair<std::string, std::string>> read_specimen_fields(const nlohmann::json& entry, SpecimenFields out) {
  std::vector<std::pair<std::string, std::string>> bad;
  auto count = [&](const char* key, long long lo, long long hi, const char* meaning, int& value) {
    if (!entry.contains(key)) return;
    const auto& v = entry.at(key);
    if (v.is_number_integer() && v.get<long long>() >= lo && v.get<long long>() <= hi)
      value = v.get<int>();
    else
      bad.emplace_back(key, "expected an integer from " + std::to_string(lo) + " to " + std::to_string(hi) + " (" + meaning +
                                "), got " + v.dump());
  };
  count("replicates", 1, 1000, "independent specimens per prediction", out.replicates);
  if (entry.contains("min_replicates")) {
    if (out.replicates < 2)
      bad.emplace_back("min_replicates", "needs replicates >= 2 (it says how many of them must succeed)");
    else
      count("min_replicates", 2, out.replicates, "replicates that must succeed for a point; the spread of two or more is its error",
            out.min_replicates);
  }
  count("scatter_probes", 0, 100, "further specimens run at the fitted values", out.scatter_probes);
  return bad;
}

void write_specimen_fields(nlohmann::json& entry, int replicates, int min_replicates, int scatter_probes) {
  if (replicates != 1) entry["replicates"] = replicates;
  if (min_replicates != 0) entry["min_replicates"] = min_replicates;
  if (scatter_probes != 0) entry["scatter_probes"] = scatter_probes;
}

Job load_job(const std::string& path) { return job_from_json(read_json_file(path), path); }

std::size_t Job::n_points() const {
  std::size_t n = 0;
  for (const auto& d : datasets) n += d.data.points.size();
  return n;
}

nlohmann::json Job::to_json() const {
  nlohmann::json j;
  j["name"] = name;
  if (!simulator.empty()) j["simulator"] = simulator;
  j["scenario"] = scenario;
  nlohmann::json ds = nlohmann::json::array();
  for (const auto& d : datasets) {
    nlohmann::json e = {{"file", d.file}, {"id", d.id}, {"simulator", d.simulator}};
    write_specimen_fields(e, d.replicates, d.min_replicates, d.scatter_probes);
    // Only the entry's own scenario needs writing: the job and data-set parts are re-merged on load.
    if (raw.contains("datasets"))
      for (const auto& r : raw.at("datasets"))
        if (r.is_object() && r.value("id", std::string()) == d.id && r.contains("scenario")) e["scenario"] = r.at("scenario");
    ds.push_back(e);
  }
  j["datasets"] = ds;
  j["parameters"] = parameters_to_json(parameters);
  if (!laws.empty()) j["laws"] = laws_to_json(laws);
  j["optimiser"] = optimiser_to_json(optimiser);
  j["loss"] = {{"type", loss.type == LossType::none ? "none" : loss.type == LossType::huber ? "huber" : "cauchy"},
               {"scale", loss.scale}};
  j["uncertainty"] = {{"scale_by_chi2", uncertainty.scale_by_chi2},
                      {"birge_ratio", uncertainty.birge_ratio},
                      {"rank_tolerance", uncertainty.rank_tolerance}};
  j["seed"] = seed;
  if (!stages.empty()) {
    nlohmann::json st = nlohmann::json::array();
    for (const auto& s : stages) {
      nlohmann::json e = {{"name", s.name}, {"datasets", s.datasets}, {"optimiser", optimiser_to_json(s.optimiser)}};
      if (s.type == StageType::fit) {
        e["type"] = "fit";
        e["free"] = s.free;
      } else {
        e["type"] = "per_point_then_line";
        e["intercept"] = s.intercept;
        e["slope"] = s.slope;
        e["covariate"] = s.covariate;
      }
      st.push_back(e);
    }
    j["stages"] = st;
  }
  return j;
}

}  // namespace tilth::calibration
