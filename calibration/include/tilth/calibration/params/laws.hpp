#pragma once
// Laws over covariates: a per-point parameter computed from free parameters and a point's
// covariates, e.g. the paper's damping line c(v) = max(0, c0 + c1 v):
//   {"type": "clamped_line", "output": "damping_c", "intercept": "damping_c0",
//    "slope": "damping_c1", "covariate": "speed_m_s"}
// The law's output is added to the request's parameters for that point; the inputs are passed
// through too (so a simulator that evaluates the law itself, as the DEM does for damping_line,
// still sees c0 and c1), unless "drop_inputs": true.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tilth/calibration/data/faults.hpp"
#include "tilth/calibration/params/parameters.hpp"

namespace tilth::calibration {

struct Law {
  std::string type;        // "line" (a + b x) or "clamped_line" (max(0, a + b x))
  std::string output;      // parameter produced per point
  std::string intercept;   // parameter a
  std::string slope;       // parameter b
  std::string covariate;   // x
  bool drop_inputs = false;

  double evaluate(const ParameterMap& params, const std::map<std::string, double>& covariates) const;
};

std::vector<Law> parse_laws(const nlohmann::json& j, const std::string& file, std::vector<Fault>& faults);
nlohmann::json laws_to_json(const std::vector<Law>& laws);

// params + laws evaluated at one point's covariates → the request's parameter map. A law whose
// covariate the point lacks is skipped (its output stays absent: effect off).
ParameterMap apply_laws(const std::vector<Law>& laws, const ParameterMap& params,
                        const std::map<std::string, double>& covariates);

}  // namespace tilth::calibration
