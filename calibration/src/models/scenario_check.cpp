// check_job_scenarios: each data set's requests through the simulator's scenario check; a failure
// "<source>: <field>: <what>" becomes a Fault at the file and path where the field was written.
#include "tilth/calibration/models/scenario_check.hpp"

#include <map>
#include <mutex>
#include <stdexcept>

#include "tilth/calibration/models/evaluate.hpp"

namespace tilth::calibration {

namespace {

struct Checks {
  std::mutex mutex;
  std::map<std::string, ScenarioCheck> by_simulator;
};
Checks& checks() {
  static Checks c;
  return c;
}

constexpr const char* kSource = "@scenario";

bool has_key(const nlohmann::json& j, const char* key, const std::string& name) {
  return j.is_object() && j.contains(key) && j.at(key).is_object() && j.at(key).contains(name);
}

// Where the scenario field `field` (a dotted path) of data set `d`'s request `req` was written.
Fault locate(const Job& job, const std::string& job_file, std::size_t d, const SimulationRequest& req, const std::string& field,
             const std::string& message) {
  const std::string top = field.substr(0, field.find('.'));
  const JobDataSet& ds = job.datasets[d];
  const nlohmann::json* entry = nullptr;
  if (job.raw.contains("datasets") && job.raw.at("datasets").is_array() && d < job.raw.at("datasets").size())
    entry = &job.raw.at("datasets")[d];
  if (entry && has_key(*entry, "scenario", top)) return {job_file, "datasets[" + std::to_string(d) + "].scenario." + field, message};
  if (has_key(job.raw, "scenario", top)) return {job_file, "scenario." + field, message};
  if (ds.data.scenario.is_object() && ds.data.scenario.contains(top)) return {ds.file, "scenario." + field, message};
  if (has_key(req.scenario, "covariates", top)) {
    const double v = req.scenario.at("covariates").at(top).get<double>();
    for (std::size_t k = 0; k < ds.data.points.size(); ++k) {
      const auto it = ds.data.points[k].covariates.find(top);
      if (it != ds.data.points[k].covariates.end() && it->second == v)
        return {ds.file, "points[" + std::to_string(k) + "].covariates." + field, message};
    }
  }
  return {ds.file, "scenario." + field, message};
}

}  // namespace

void register_scenario_check(const std::string& simulator, ScenarioCheck check) {
  auto& c = checks();
  std::lock_guard lock(c.mutex);
  c.by_simulator[simulator] = std::move(check);
}

void check_scenario(const SimulationRequest& req, const std::string& source) {
  ScenarioCheck check;
  {
    auto& c = checks();
    std::lock_guard lock(c.mutex);
    const auto it = c.by_simulator.find(req.simulator);
    if (it == c.by_simulator.end()) return;
    check = it->second;
  }
  check(req, source);
}

std::vector<Fault> check_job_scenarios(const Job& job, const std::string& job_file) {
  std::vector<Fault> faults;
  const ParameterMap start = job.parameters.start_values();
  for (std::size_t d = 0; d < job.datasets.size(); ++d) {
    const RequestPlan plan = plan_requests(job, start, {d});
    for (const auto& req : plan.requests) {
      try {
        check_scenario(req, kSource);
      } catch (const std::invalid_argument& e) {
        // "<source>: <field>: <what>"; anything else is reported whole against the data set.
        std::string what = e.what();
        const std::string prefix = std::string(kSource) + ": ";
        if (what.rfind(prefix, 0) == 0) what = what.substr(prefix.size());
        const auto colon = what.find(": ");
        if (colon == std::string::npos)
          faults.push_back({job.datasets[d].file, "scenario", what});
        else
          faults.push_back(locate(job, job_file, d, req, what.substr(0, colon), what.substr(colon + 2)));
        break;  // one fault per data set: its other requests share the cause
      }
    }
  }
  return faults;
}

}  // namespace tilth::calibration
