#pragma once
// Pre-run checks of a job's scenarios: every request a fit would make first (the start values),
// through its simulator's registered scenario check (simulation.hpp), before any simulation. Bad
// input — a tool that misses the bin, a depth below the soil — is named then, by the file that
// holds the field: the job (its "scenario" or the data-set entry's "scenario") or the data set
// (its "scenario" or a point's covariates).
#include <functional>
#include <string>
#include <vector>

#include "tilth/calibration/data/faults.hpp"
#include "tilth/calibration/fit/job.hpp"
#include "tilth/calibration/simulation.hpp"

namespace tilth::calibration {

// A simulator may register, beside itself, a check of a request's scenario that runs nothing
// (reads files at most). It throws std::invalid_argument "<source>: <field>: <what was expected>",
// the field a path inside the scenario.
using ScenarioCheck = std::function<void(const SimulationRequest&, const std::string& source)>;
void register_scenario_check(const std::string& simulator, ScenarioCheck check);
// Runs the check registered for req.simulator (none registered: nothing to check).
void check_scenario(const SimulationRequest& req, const std::string& source);

// One fault per data set whose requests fail their check (the first failing request); empty: all
// pass, or no simulator of the job registers a check. job_file: the job's path as the user gave it.
std::vector<Fault> check_job_scenarios(const Job& job, const std::string& job_file);

}  // namespace tilth::calibration
