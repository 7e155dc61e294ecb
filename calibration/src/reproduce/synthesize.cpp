// Synthetic data sets: the spec is turned into a skeleton data set (σ = 1 placeholders), the
// engine's own request planning runs the model once per (covariates, model seed), and measurement
// noise is drawn in data order from one seeded generator, so the file depends on nothing else.
#include "tilth/calibration/reproduce/synthesize.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <set>

#include "tilth/calibration/data/dataset.hpp"
#include "tilth/calibration/data/names.hpp"
#include "tilth/calibration/effects/effect.hpp"
#include "tilth/calibration/fit/job.hpp"
#include "tilth/calibration/models/evaluate.hpp"

namespace tilth::calibration {

namespace {

const std::set<std::string> kSpecKeys = {"format", "name", "description", "kind", "simulator", "scenario",
                                         "parameters", "points", "noise", "seed", "model_seeds", "min_replicates"};

struct Spec {
  std::string name, description, kind, simulator;
  nlohmann::json scenario = nlohmann::json::object();
  std::map<std::string, double> parameters;
  nlohmann::json points;  // as written
  double relative = 0.0;
  std::map<std::string, double> absolute;
  // Whether a point's σ also carries the simulation's own standard error (default). Off: σ is the
  // measurement noise alone, as for a laboratory value; a fit adds the model's standard error to
  // each point itself (σ² + se², models/evaluate.cpp), so a DEM stand-in generated on the fit's
  // own specimen (common random numbers) would otherwise count that error twice.
  bool sigma_includes_model_se = true;
  std::uint64_t seed = 0;
  std::vector<std::uint64_t> model_seeds;
  // Model seeds that must succeed for a point; 0 = all (a fit's data-set entry has the same field).
  int min_replicates = 0;
};

bool finite_number(const nlohmann::json& v) { return v.is_number() && std::isfinite(v.get<double>()); }

Spec parse_spec(const nlohmann::json& j, const std::string& file) {
  std::vector<Fault> faults;
  auto fault = [&](const std::string& field, const std::string& msg) { faults.push_back({file, field, msg}); };
  Spec s;
  if (!j.is_object()) {
    fault("", "expected a JSON object (a synthesis spec)");
    throw_if_faults(faults);
  }
  for (const auto& [k, v] : j.items())
    if (!kSpecKeys.count(k)) fault(k, "unknown field; expected one of format, name, description, kind, simulator, scenario, parameters, points, noise, seed, model_seeds, min_replicates");
  if (j.contains("format") && j.at("format") != "tilth.synthesis_spec/1")
    fault("format", "expected \"tilth.synthesis_spec/1\", got " + j.at("format").dump());
  s.name = std::filesystem::path(file).stem().string();
  if (j.contains("name")) {
    if (!j.at("name").is_string() || j.at("name").get<std::string>().empty()) fault("name", "expected a non-empty string");
    else s.name = j.at("name").get<std::string>();
  }
  if (j.contains("description")) {
    if (!j.at("description").is_string()) fault("description", "expected a string");
    else s.description = j.at("description").get<std::string>();
  }
  auto required_string = [&](const char* key, std::string& out, const std::string& what) {
    if (!j.contains(key) || !j.at(key).is_string() || j.at(key).get<std::string>().empty()) fault(key, "missing; expected " + what);
    else out = j.at(key).get<std::string>();
  };
  required_string("kind", s.kind, "the data-set kind (shear_box, triaxial, soil_bin or points)");
  required_string("simulator", s.simulator, "a registered simulator name");
  if (!s.simulator.empty()) {
    const auto names = simulator_names();
    if (std::find(names.begin(), names.end(), s.simulator) == names.end()) {
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      fault("simulator", "unknown simulator '" + s.simulator + "'; registered: " + list);
    }
  }
  if (j.contains("scenario")) {
    if (!j.at("scenario").is_object()) fault("scenario", "expected an object");
    else s.scenario = j.at("scenario");
  }
  if (!j.contains("parameters") || !j.at("parameters").is_object() || j.at("parameters").empty()) {
    fault("parameters", "missing; expected an object of parameter name -> value");
  } else {
    for (const auto& [k, v] : j.at("parameters").items()) {
      if (!finite_number(v)) fault("parameters." + k, "expected a finite number, got " + v.dump());
      else if (!is_known(NameKind::parameter, k) && !effect_owning(k))
        fault("parameters." + k, "unknown parameter name (not in NAMES.md nor a registered effect)");
      else s.parameters[k] = v.get<double>();
    }
  }
  if (!j.contains("points") || !j.at("points").is_array() || j.at("points").empty()) {
    fault("points", "missing; expected a non-empty array of {covariates, observables} or {covariates, series}");
  } else {
    s.points = j.at("points");
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      const auto& p = s.points[i];
      const std::string at = "points[" + std::to_string(i) + "]";
      if (!p.is_object()) {
        fault(at, "expected an object");
        continue;
      }
      for (const auto& [k, v] : p.items())
        if (k != "covariates" && k != "observables" && k != "series") fault(at + "." + k, "unknown field; expected covariates, observables or series");
      if (p.contains("covariates")) {
        if (!p.at("covariates").is_object()) fault(at + ".covariates", "expected an object");
        else
          for (const auto& [k, v] : p.at("covariates").items()) {
            if (!is_known(NameKind::covariate, k)) fault(at + ".covariates." + k, "unknown covariate (NAMES.md)");
            if (!finite_number(v)) fault(at + ".covariates." + k, "expected a finite number");
          }
      }
      const bool has_obs = p.contains("observables"), has_series = p.contains("series");
      if (has_obs == has_series) {
        fault(at, "expected exactly one of \"observables\" (scalar points) or \"series\"");
        continue;
      }
      if (has_obs) {
        if (!p.at("observables").is_array() || p.at("observables").empty()) fault(at + ".observables", "expected a non-empty array of observable names");
        else
          for (const auto& o : p.at("observables"))
            if (!o.is_string() || !is_known(NameKind::observable, o.get<std::string>()))
              fault(at + ".observables", "unknown observable " + o.dump() + " (NAMES.md)");
      } else {
        const auto& ser = p.at("series");
        if (!ser.is_object() || !ser.contains("axis") || !ser.at("axis").is_string() || !ser.contains("x") ||
            !ser.at("x").is_array() || ser.at("x").empty() || !ser.contains("observable") || !ser.at("observable").is_string()) {
          fault(at + ".series", "expected {\"axis\": covariate, \"x\": [numbers], \"observable\": name}");
        } else {
          if (!is_known(NameKind::covariate, ser.at("axis").get<std::string>())) fault(at + ".series.axis", "unknown covariate");
          if (!is_known(NameKind::observable, ser.at("observable").get<std::string>())) fault(at + ".series.observable", "unknown observable");
          for (const auto& x : ser.at("x"))
            if (!finite_number(x)) fault(at + ".series.x", "expected finite numbers");
        }
      }
    }
  }
  if (!j.contains("noise") || !j.at("noise").is_object()) {
    fault("noise", "missing; expected {\"relative\": fraction, \"absolute\": {observable: σ}}");
  } else {
    const auto& n = j.at("noise");
    for (const auto& [k, v] : n.items())
      if (k != "relative" && k != "absolute" && k != "sigma_includes_model_se")
        fault("noise." + k, "unknown field; expected relative, absolute, sigma_includes_model_se");
    if (n.contains("sigma_includes_model_se")) {
      if (!n.at("sigma_includes_model_se").is_boolean()) fault("noise.sigma_includes_model_se", "expected true or false");
      else s.sigma_includes_model_se = n.at("sigma_includes_model_se").get<bool>();
    }
    if (n.contains("relative")) {
      if (!finite_number(n.at("relative")) || n.at("relative").get<double>() < 0) fault("noise.relative", "expected a number >= 0 (e.g. 0.02 for 2%)");
      else s.relative = n.at("relative").get<double>();
    }
    if (n.contains("absolute")) {
      if (!n.at("absolute").is_object()) fault("noise.absolute", "expected an object observable -> σ");
      else
        for (const auto& [k, v] : n.at("absolute").items()) {
          if (!is_known(NameKind::observable, k)) fault("noise.absolute." + k, "unknown observable");
          if (!finite_number(v) || v.get<double>() < 0) fault("noise.absolute." + k, "expected a number >= 0");
          else s.absolute[k] = v.get<double>();
        }
    }
  }
  // A non-negative integer: parsed from a file it is unsigned, built in code it may be signed.
  auto non_negative_integer = [](const nlohmann::json& v) {
    return v.is_number_unsigned() || (v.is_number_integer() && v.get<std::int64_t>() >= 0);
  };
  if (!j.contains("seed")) fault("seed", "missing; expected an integer >= 0");
  else if (!non_negative_integer(j.at("seed"))) fault("seed", "expected an integer >= 0, got " + j.at("seed").dump());
  else s.seed = j.at("seed").get<std::uint64_t>();
  if (j.contains("model_seeds")) {
    if (!j.at("model_seeds").is_array() || j.at("model_seeds").empty()) fault("model_seeds", "expected a non-empty array of integers");
    else
      for (const auto& v : j.at("model_seeds")) {
        if (!non_negative_integer(v)) fault("model_seeds", "expected integers >= 0, got " + v.dump());
        else s.model_seeds.push_back(v.get<std::uint64_t>());
      }
  } else {
    s.model_seeds = {s.seed};
  }
  if (j.contains("min_replicates") && !s.model_seeds.empty()) {  // (bad model_seeds are reported above)
    // The rule of a fit's data-set entry (read_specimen_fields), with the model seeds as its replicates.
    int replicates = static_cast<int>(s.model_seeds.size()), unused = 0;
    const nlohmann::json entry = {{"replicates", replicates}, {"min_replicates", j.at("min_replicates")}};
    for (const auto& [field, why] : read_specimen_fields(entry, {replicates, s.min_replicates, unused}))
      fault(field, why + "; here the replicates are the " + std::to_string(s.model_seeds.size()) + " model_seeds");
  }
  throw_if_faults(faults);
  return s;
}

// The specimens a point's mean left out (min_replicates), one entry per data-set point as written:
// a series' samples share their run, so its entry is named once, not once per sample.
struct DroppedSpecimens {
  nlohmann::json entries = nlohmann::json::array();  // for provenance.replicates_dropped
  std::vector<std::string> lines;                    // for the user (stderr)
  std::map<std::string, std::size_t> by_point;       // "points[i]" → index in entries

  void add(const DataPoint& p, const std::vector<std::string>& why) {
    if (why.empty()) return;
    const std::string point = p.label.substr(0, p.label.find(".series"));
    if (by_point.count(point)) return;
    by_point[point] = entries.size();
    auto covariates = p.covariates;
    if (!p.series_axis.empty()) covariates.erase(p.series_axis);
    entries.push_back({{"point", point}, {"observable", p.observable}, {"covariates", covariates}, {"dropped", why}});
    std::string line = point + " (" + p.observable;
    for (const auto& [k, v] : covariates) line += ", " + k + " " + nlohmann::json(v).dump();
    line += "): the mean of the model seeds that succeeded, without ";
    for (std::size_t i = 0; i < why.size(); ++i) line += (i ? "; " : "") + why[i];
    lines.push_back(line);
  }
};

std::string unit_of(NameKind kind, const std::string& name) { return canonical_unit(kind, name).value_or("-"); }

// The data set with placeholder values (0, σ = 1): what plan_requests needs to build the requests.
nlohmann::json skeleton(const Spec& s, const nlohmann::json& provenance) {
  nlohmann::json units = nlohmann::json::object();
  nlohmann::json points = nlohmann::json::array();
  for (const auto& p : s.points) {
    const nlohmann::json cov = p.value("covariates", nlohmann::json::object());
    for (const auto& [k, v] : cov.items()) units[k] = unit_of(NameKind::covariate, k);
    if (p.contains("observables")) {
      for (const auto& o : p.at("observables")) {
        const std::string obs = o.get<std::string>();
        units[obs] = unit_of(NameKind::observable, obs);
        nlohmann::json q = {{"observable", obs}, {"value", 0.0}, {"sigma", 1.0}};
        if (!cov.empty()) q["covariates"] = cov;
        points.push_back(q);
      }
    } else {
      const auto& ser = p.at("series");
      const std::string obs = ser.at("observable").get<std::string>(), axis = ser.at("axis").get<std::string>();
      units[obs] = unit_of(NameKind::observable, obs);
      units[axis] = unit_of(NameKind::covariate, axis);
      nlohmann::json q = {{"observable", obs},
                          {"series", {{"axis", axis}, {"x", ser.at("x")}, {"values", std::vector<double>(ser.at("x").size(), 0.0)}, {"sigma", 1.0}}}};
      if (!cov.empty()) q["covariates"] = cov;
      points.push_back(q);
    }
  }
  nlohmann::json doc = {{"kind", s.kind}, {"name", s.name}, {"provenance", provenance}, {"units", units}, {"points", points}};
  if (!s.description.empty()) doc["description"] = s.description;
  if (!s.scenario.empty()) doc["scenario"] = s.scenario;
  return doc;
}

}  // namespace

std::string dataset_file_text(const nlohmann::json& dataset) { return dataset.dump(2) + "\n"; }

SynthesisResult synthesize(const nlohmann::json& spec_json, const std::string& spec_file, const std::string& command,
                           Executor& executor) {
  register_builtin_effects();  // effect parameter names are checked against the registry
  const Spec s = parse_spec(spec_json, spec_file);

  nlohmann::json provenance = {
      {"type", "synthetic"},
      {"source", "tilth synthesize: generated by the simulator '" + s.simulator +
                     "' at the stated parameters with added noise. A stand-in for a measurement, NOT a measurement."},
      {"command", command},
      {"spec", spec_json},
      {"simulator", s.simulator},
      {"parameters", s.parameters},
      {"seed", s.seed},
      {"model_seeds", s.model_seeds},
      {"noise", s.relative},
      {"noise_absolute", s.absolute},
      {"solver_version", TILTH_VERSION}};
  if (!s.sigma_includes_model_se) provenance["sigma_includes_model_se"] = false;  // (absent = true, as before)
  if (s.min_replicates) provenance["min_replicates"] = s.min_replicates;
  nlohmann::json doc = skeleton(s, provenance);
  const DataSet data = dataset_from_json(doc, spec_file);

  // One job per model seed; all requests in ONE executor batch.
  Job job;
  job.path = spec_file;
  job.name = s.name;
  job.simulator = s.simulator;
  JobDataSet jd;
  jd.id = s.name;
  jd.file = spec_file;
  jd.simulator = s.simulator;
  jd.scenario = s.scenario;
  jd.data = data;
  job.datasets = {jd};
  std::vector<RequestPlan> plans;
  std::vector<SimulationRequest> batch;
  for (std::uint64_t ms : s.model_seeds) {
    job.seed = ms;
    plans.push_back(plan_requests(job, s.parameters));
    batch.insert(batch.end(), plans.back().requests.begin(), plans.back().requests.end());
  }
  const std::vector<SimulationResult> results = executor.run(batch);
  std::set<std::string> versions;
  std::vector<Predictions> per_seed;
  std::size_t offset = 0;
  for (const auto& plan : plans) {
    std::vector<SimulationResult> part(results.begin() + static_cast<std::ptrdiff_t>(offset),
                                       results.begin() + static_cast<std::ptrdiff_t>(offset + plan.requests.size()));
    offset += plan.requests.size();
    for (std::size_t i = 0; i < part.size(); ++i) {
      // With min_replicates a failed specimen is judged per point below (the mean of the rest).
      if (!part[i].ok && s.min_replicates == 0)
        throw std::runtime_error(spec_file + ": simulation " + std::to_string(i) + " (" + plan.requests[i].scenario.dump() +
                                 ", seed " + std::to_string(plan.requests[i].seed) + ") failed: " + part[i].error);
      if (part[i].ok) versions.insert(part[i].solver_version);
    }
    per_seed.push_back(read_predictions(plan, part));
  }

  // Noise in data order, one generator.
  std::mt19937_64 rng(s.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const std::size_t n = per_seed.front().points.size();
  std::vector<double> values(n), sigmas(n);
  DroppedSpecimens dropped;
  for (std::size_t i = 0; i < n; ++i) {
    const DataPoint& p = data.points[i];
    // The mean over the model seeds, with the fit's rule for replicates (models/evaluate.hpp), so
    // data and model state their scatter the same way.
    std::vector<Prediction> reps;
    for (const auto& pr : per_seed) reps.push_back(pr.points[i]);
    const Prediction mean = combine_replicates(reps, static_cast<std::size_t>(s.min_replicates), s.model_seeds);
    if (!mean.ok) {
      const auto ok = std::count_if(reps.begin(), reps.end(), [](const Prediction& r) { return r.ok; });
      throw std::runtime_error(spec_file + ": point " + p.label + " (" + p.observable + "): " +
                               (s.min_replicates ? std::to_string(ok) + " of " + std::to_string(reps.size()) +
                                                       " model seeds succeeded, min_replicates " + std::to_string(s.min_replicates) + "; "
                                                 : std::string()) +
                               mean.error);
    }
    dropped.add(p, mean.dropped);
    const double f = mean.value;
    const double se_model = mean.std_error;
    const auto abs_it = s.absolute.find(p.observable);
    const double a = abs_it == s.absolute.end() ? 0.0 : abs_it->second;
    const double sigma_noise = std::hypot(s.relative * std::fabs(f), a);
    const double sigma = s.sigma_includes_model_se ? std::hypot(sigma_noise, se_model) : sigma_noise;
    if (!(sigma > 0) || !std::isfinite(sigma))
      throw std::runtime_error(spec_file + ": noise: gives sigma = 0 for point " + p.label + " (" + p.observable +
                               " = " + std::to_string(f) + "); give noise.relative > 0 or noise.absolute." + p.observable);
    values[i] = f + sigma_noise * normal(rng);
    sigmas[i] = sigma;
  }
  // Write the values back into the document, in the same (file) order as the expansion.
  std::size_t idx = 0;
  for (auto& q : doc["points"]) {
    if (q.contains("series")) {
      const std::size_t m = q["series"]["x"].size();
      std::vector<double> v(values.begin() + static_cast<std::ptrdiff_t>(idx), values.begin() + static_cast<std::ptrdiff_t>(idx + m));
      std::vector<double> sg(sigmas.begin() + static_cast<std::ptrdiff_t>(idx), sigmas.begin() + static_cast<std::ptrdiff_t>(idx + m));
      q["series"]["values"] = v;
      q["series"]["sigma"] = sg;
      idx += m;
    } else {
      q["value"] = values[idx];
      q["sigma"] = sigmas[idx];
      ++idx;
    }
  }
  doc["provenance"]["simulator_versions"] = std::vector<std::string>(versions.begin(), versions.end());
  if (!dropped.entries.empty()) doc["provenance"]["replicates_dropped"] = dropped.entries;
  dataset_from_json(doc, spec_file);  // the result must itself be a valid data set
  return {doc, batch.size(), dropped.lines};
}

}  // namespace tilth::calibration
