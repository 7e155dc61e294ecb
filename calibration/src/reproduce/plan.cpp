// Reproduction plans: parsing, validation and the data-file checks that run before any simulation.
#include "tilth/calibration/reproduce/plan.hpp"

#include <filesystem>
#include <fstream>
#include <set>

#include "tilth/calibration/data/dataset.hpp"
#include "tilth/calibration/data/faults.hpp"
#include "tilth/calibration/effects/effect.hpp"
#include "tilth/calibration/fit/fit_result.hpp"
#include "tilth/calibration/fit/job.hpp"
#include "tilth/calibration/reproduce/sha256.hpp"

namespace tilth::calibration {

namespace fs = std::filesystem;

namespace {
const std::set<std::string> kPlanKeys = {"format",     "name",      "description", "fidelity",  "paper_parameters",
                                         "seed",       "datasets",  "parameters",  "optimiser", "uncertainty",
                                         "static",     "dynamic",   "diagnosis",   "compare",   "draft",
                                         "paper_wall_hours_per_run"};

std::vector<std::string> string_list(const nlohmann::json& j, const std::string& field, const std::string& file,
                                     std::vector<Fault>& faults) {
  std::vector<std::string> out;
  if (!j.is_array()) {
    faults.push_back({file, field, "expected an array of names"});
    return out;
  }
  for (const auto& v : j) {
    if (!v.is_string()) faults.push_back({file, field, "expected names (strings), got " + v.dump()});
    else out.push_back(v.get<std::string>());
  }
  return out;
}

PlanStage parse_stage(const nlohmann::json& doc, const char* key, const std::string& file, std::vector<Fault>& faults,
                      const std::set<std::string>& ids) {
  PlanStage s;
  if (!doc.contains(key) || !doc.at(key).is_object()) {
    faults.push_back({file, key, "missing; expected {\"datasets\": [ids], \"free\": [parameters], \"optimiser\": {...}}"});
    return s;
  }
  const auto& j = doc.at(key);
  const std::string k = key;
  for (const auto& [name, v] : j.items())
    if (name != "datasets" && name != "free" && name != "optimiser" && !(k == "dynamic" && name == "prior_from_static"))
      faults.push_back({file, k + "." + name,
                        std::string("unknown field; expected datasets, free, optimiser") + (k == "dynamic" ? ", prior_from_static" : "")});
  if (j.contains("prior_from_static")) {
    if (!j.at("prior_from_static").is_boolean()) faults.push_back({file, k + ".prior_from_static", "expected true or false"});
    else s.prior_from_static = j.at("prior_from_static").get<bool>();
  }
  if (j.contains("datasets")) s.datasets = string_list(j.at("datasets"), k + ".datasets", file, faults);
  if (s.datasets.empty()) faults.push_back({file, k + ".datasets", "missing; expected the ids of the stage's data sets"});
  for (const auto& id : s.datasets)
    if (!ids.count(id)) faults.push_back({file, k + ".datasets", "unknown data-set id '" + id + "'"});
  if (j.contains("free")) s.free = string_list(j.at("free"), k + ".free", file, faults);
  if (s.free.empty()) faults.push_back({file, k + ".free", "missing; expected the parameters the stage fits"});
  if (doc.contains("parameters") && doc.at("parameters").is_object())
    for (const auto& p : s.free) {
      if (!doc.at("parameters").contains(p)) faults.push_back({file, k + ".free", "'" + p + "' is not in \"parameters\""});
      else if (!doc.at("parameters").at(p).is_object() || !doc.at("parameters").at(p).contains("bounds"))
        faults.push_back({file, "parameters." + p, "is free in stage '" + k + "': needs {\"bounds\": [lo, hi], \"start\": x}"});
    }
  if (j.contains("optimiser")) {
    s.optimiser = j.at("optimiser");
    // Checked here, as a job would check it, so a bad field names the plan before any stage runs
    // (at paper fidelity the static stage before the dynamic one takes minutes).
    parse_optimiser(s.optimiser, file, k + ".optimiser", faults);
  }
  return s;
}
}  // namespace

const PlanDataSet& ReproducePlan::dataset(const std::string& id) const {
  for (const auto& d : datasets)
    if (d.id == id) return d;
  throw std::invalid_argument("plan '" + path + "': unknown data-set id '" + id + "'");
}

nlohmann::json json_at_path(const nlohmann::json& doc, const std::string& dotted) {
  const nlohmann::json* cur = &doc;
  std::size_t start = 0;
  while (start <= dotted.size()) {
    const std::size_t dot = dotted.find('.', start);
    const std::string key = dotted.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!cur->is_object() || !cur->contains(key)) return nullptr;
    cur = &cur->at(key);
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return *cur;
}

std::string default_plan_path(const std::string& source_root, const std::string& fidelity) {
  return (fs::path(source_root) / "experiments_data" / "reference" / ("reproduce_" + fidelity + ".json")).string();
}

ReproducePlan load_plan(const std::string& path) {
  const nlohmann::json doc = read_json_file(path);
  std::vector<Fault> faults;
  auto fault = [&](const std::string& field, const std::string& msg) { faults.push_back({path, field, msg}); };
  ReproducePlan p;
  p.raw = doc;
  p.path = fs::absolute(path).lexically_normal().string();
  p.dir = fs::path(p.path).parent_path().string();
  if (!doc.is_object()) {
    fault("", "expected a JSON object (a reproduction plan)");
    throw_if_faults(faults);
  }
  for (const auto& [k, v] : doc.items())
    if (!kPlanKeys.count(k)) fault(k, "unknown field");
  if (doc.value("format", "") != "tilth.reproduce_plan/1") fault("format", "expected \"tilth.reproduce_plan/1\"");
  p.name = doc.value("name", fs::path(path).stem().string());
  p.description = doc.value("description", "");
  if (!doc.contains("fidelity") || !doc.at("fidelity").is_string()) fault("fidelity", "missing; expected \"reduced\" or \"paper\"");
  else p.fidelity = doc.at("fidelity").get<std::string>();
  if (!doc.contains("paper_parameters") || !doc.at("paper_parameters").is_string())
    fault("paper_parameters", "missing; expected the path of experiments_data/paper/parameters.json relative to the plan");
  else p.paper_file = (fs::path(p.dir) / doc.at("paper_parameters").get<std::string>()).lexically_normal().string();
  if (doc.contains("seed")) {
    if (!doc.at("seed").is_number_unsigned()) fault("seed", "expected an integer >= 0");
    else p.seed = doc.at("seed").get<std::uint64_t>();
  }
  std::set<std::string> ids;
  if (!doc.contains("datasets") || !doc.at("datasets").is_array() || doc.at("datasets").empty()) {
    fault("datasets", "missing; expected [{id, file, simulator, sha256}]");
  } else {
    const auto& ds = doc.at("datasets");
    for (std::size_t i = 0; i < ds.size(); ++i) {
      const std::string at = "datasets[" + std::to_string(i) + "]";
      const auto& d = ds[i];
      PlanDataSet e;
      if (!d.is_object()) {
        fault(at, "expected an object {id, file, simulator, sha256}");
        continue;
      }
      for (const auto& [k, v] : d.items())
        if (k != "id" && k != "file" && k != "simulator" && k != "sha256" && k != "scenario" && k != "replicates" &&
            k != "min_replicates" && k != "scatter_probes")
          fault(at + "." + k, "unknown field; expected id, file, simulator, sha256, scenario, replicates, min_replicates, scatter_probes");
      for (const char* k : {"id", "file", "simulator", "sha256"})
        if (!d.contains(k) || !d.at(k).is_string() || d.at(k).get<std::string>().empty())
          fault(at + "." + k, "missing; expected a non-empty string");
      if (!faults.empty() && faults.back().field.rfind(at, 0) == 0) continue;
      e.id = d.at("id").get<std::string>();
      e.file_as_written = d.at("file").get<std::string>();
      e.file = (fs::path(p.dir) / e.file_as_written).lexically_normal().string();
      e.simulator = d.at("simulator").get<std::string>();
      e.sha256 = d.at("sha256").get<std::string>();
      if (e.sha256.size() != 64) fault(at + ".sha256", "expected 64 hex digits (SHA-256 of the file)");
      if (d.contains("scenario")) e.scenario = d.at("scenario");
      for (const auto& [field, why] : read_specimen_fields(d, {e.replicates, e.min_replicates, e.scatter_probes}))
        fault(at + "." + field, why);
      if (!ids.insert(e.id).second) fault(at + ".id", "duplicate id '" + e.id + "'");
      p.datasets.push_back(e);
    }
  }
  if (!doc.contains("parameters") || !doc.at("parameters").is_object()) fault("parameters", "missing; expected the job parameter block");
  else p.parameters = doc.at("parameters");
  p.optimiser = doc.value("optimiser", nlohmann::json());
  if (!p.optimiser.is_null()) parse_optimiser(p.optimiser, path, "optimiser", faults);
  p.uncertainty = doc.value("uncertainty", nlohmann::json());
  if (!p.uncertainty.is_null()) {
    UncertaintyOptions checked;  // checked here so a bad block names the plan, before any stage runs
    for (const auto& [field, why] : read_uncertainty_fields(p.uncertainty, checked)) fault(field, why);
  }
  p.static_stage = parse_stage(doc, "static", path, faults, ids);
  p.dynamic_stage = parse_stage(doc, "dynamic", path, faults, ids);
  if (doc.contains("diagnosis")) {
    const auto& d = doc.at("diagnosis");
    if (!d.is_object()) fault("diagnosis", "expected {\"effects\": [...], \"add\": \"top\" | \"best\" | effect}");
    else {
      for (const auto& [k, v] : d.items())
        if (k != "effects" && k != "add" && k != "datasets")
          fault("diagnosis." + k, "unknown field; expected effects, add, datasets");
      if (d.contains("datasets")) {
        const auto& v = d.at("datasets");
        if (!v.is_string() || (v != "all" && v != "dynamic")) fault("diagnosis.datasets", "expected \"all\" or \"dynamic\"");
        else p.diagnosis_all_datasets = v == "all";
      }
      if (d.contains("effects")) p.diagnosis_effects = string_list(d.at("effects"), "diagnosis.effects", path, faults);
      if (d.contains("add")) {
        if (!d.at("add").is_string()) fault("diagnosis.add", "expected \"top\", \"best\" or an effect name");
        else p.add_effect = d.at("add").get<std::string>();
      }
      // Effect names are checked with the plan, so a misspelt one fails before the stages run (on
      // the DEM, minutes before the diagnosis would have found it).
      register_builtin_effects();
      const auto check_effect = [&](const std::string& field, const std::string& name) {
        try {
          find_effect(name);
        } catch (const std::invalid_argument& e) {
          fault(field, e.what());
        }
      };
      if (p.add_effect != "top" && p.add_effect != "best") check_effect("diagnosis.add", p.add_effect);
      for (std::size_t k = 0; k < p.diagnosis_effects.size(); ++k)
        check_effect("diagnosis.effects[" + std::to_string(k) + "]", p.diagnosis_effects[k]);
    }
  }
  if (doc.contains("compare")) {
    if (!doc.at("compare").is_array()) fault("compare", "expected [{parameter, paper}]");
    else
      for (std::size_t i = 0; i < doc.at("compare").size(); ++i) {
        const auto& c = doc.at("compare")[i];
        if (!c.is_object() || !c.contains("parameter") || !c.at("parameter").is_string() || !c.contains("paper") ||
            !c.at("paper").is_string())
          fault("compare[" + std::to_string(i) + "]", "expected {\"parameter\": name, \"paper\": dotted path}");
        else p.compare.push_back({c.at("parameter").get<std::string>(), c.at("paper").get<std::string>()});
      }
  }
  if (doc.contains("draft")) {
    const auto& d = doc.at("draft");
    if (!d.is_object() || !d.contains("dataset") || !d.at("dataset").is_string()) fault("draft", "expected {dataset, observable, covariate}");
    else {
      p.draft_dataset = d.at("dataset").get<std::string>();
      p.draft_observable = d.value("observable", p.draft_observable);
      p.draft_covariate = d.value("covariate", p.draft_covariate);
      if (!ids.count(p.draft_dataset)) fault("draft.dataset", "unknown data-set id '" + p.draft_dataset + "'");
    }
  }
  if (doc.contains("paper_wall_hours_per_run")) {
    const auto& h = doc.at("paper_wall_hours_per_run");
    if (!h.is_array() || h.size() != 2 || !h[0].is_number() || !h[1].is_number()) fault("paper_wall_hours_per_run", "expected [lo, hi]");
    else p.paper_hours_lo = h[0].get<double>(), p.paper_hours_hi = h[1].get<double>();
  }
  throw_if_faults(faults);
  return p;
}

void verify_plan_files(const ReproducePlan& plan) {
  if (!fs::exists(plan.paper_file))
    throw std::runtime_error("plan '" + plan.path + "': paper parameters file '" + plan.paper_file +
                             "' (field paper_parameters) is missing");
  for (const auto& d : plan.datasets) {
    if (!fs::exists(d.file))
      throw std::runtime_error("data file '" + d.file + "' (data set '" + d.id + "' of plan '" + plan.path +
                               "') is missing; regenerate it with scripts/regenerate_reference.sh");
    std::string actual;
    try {
      actual = sha256_file(d.file);
    } catch (const std::exception& e) {
      throw std::runtime_error("data file '" + d.file + "' (data set '" + d.id + "') cannot be read: " + e.what());
    }
    if (actual != d.sha256)
      throw std::runtime_error("data file '" + d.file + "' (data set '" + d.id +
                               "') was modified: its SHA-256 is " + actual + " but plan '" + plan.path +
                               "' records " + d.sha256 +
                               "; restore it (git checkout) or regenerate it with scripts/regenerate_reference.sh, "
                               "then `tilth reproduce --plan PLAN --refresh-checksums` if the change is intended");
  }
}

int refresh_plan_checksums(const std::string& path) {
  const ReproducePlan plan = load_plan(path);
  nlohmann::json doc = plan.raw;
  int changed = 0;
  for (std::size_t i = 0; i < plan.datasets.size(); ++i) {
    const std::string sum = sha256_file(plan.datasets[i].file);
    if (doc["datasets"][i]["sha256"] != sum) ++changed;
    doc["datasets"][i]["sha256"] = sum;
  }
  write_file_atomically(path, doc.dump(2) + "\n");
  return changed;
}

}  // namespace tilth::calibration
