#pragma once
// Shared by the held-parameter tests: a diagnosis job (test_diag_support.hpp) in which some
// parameters are held fixed WITH a stated range ({"value": v, "fixed": true, "bounds": [lo, hi]}),
// which makes each a diagnosis candidate "held:<name>" (held_parameters.hpp).
#include <fstream>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "test_diag_support.hpp"

namespace diagtest {

struct Held {
  double value = 0.0, lower = 0.0, upper = 0.0;
};

// write_job's job with `held` parameters held at their value with their range; returns its path.
inline std::string write_job_holding(const std::filesystem::path& dir, const std::string& data,
                                     const std::vector<std::string>& free, const std::map<std::string, Held>& held) {
  const std::string path = write_job(dir, data, free);
  nlohmann::json job = nlohmann::json::parse(std::ifstream(path));
  for (const auto& [name, h] : held)
    job["parameters"][name] = {{"value", h.value}, {"fixed", true}, {"bounds", {h.lower, h.upper}}};
  std::ofstream(path) << job.dump(2);
  return path;
}

}  // namespace diagtest
