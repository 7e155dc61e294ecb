#pragma once
// The reproduction's two calibration paths side by side: the finite-difference plan
// (reproduce_<fidelity>.json: LM and BOBYQA on difference quotients of the simulator) and its
// emulator sibling (reproduce_<fidelity>_emulator.json: designs of runs, a Gaussian-process
// emulator with the chaos as its nugget, the diagnosis through designs). `tilth reproduce
// --path both` runs each into OUT/<path>/ and writes OUT/paths.{json,md} from their reports.
//
// paths.json ("format": "tilth.reproduction_paths/1"):
// { "paths": [ {path, plan, simulations, wall_s, top, effect, rms_before, rms_after,
//               planted_inside: [inside, of]} ],
//   "parameters": [ {name, planted, paper, by_path: {PATH: {stage, value, interval, planted_in_interval,
//                    relative_to_planted, half_width_vs_data_only}}} ],
//   "draft": [ {x, measured, by_path: {PATH: {error_after, after_in_noise_units}}} ] }
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace tilth::calibration {

// The emulator sibling of a plan file: "<dir>/<stem>_emulator.json".
std::string emulator_plan_path(const std::string& plan_path);

struct PathReport {
  std::string path;       // "lm" or "emulator"
  nlohmann::json report;  // that path's report.json
};

nlohmann::json compare_paths(const std::vector<PathReport>& reports);
std::string paths_markdown(const nlohmann::json& comparison);

}  // namespace tilth::calibration
