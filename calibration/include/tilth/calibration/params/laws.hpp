#pragma once
// Laws over covariates: a per-point parameter computed from free parameters and a point's
// covariates, e.g. a line y(v) = max(0, a + b v) clamped at zero:
//   {"type": "clamped_line", "output": "y", "intercept": "a", "slope": "b", "covariate": "speed_m_s"}
// (the paper's damping stage writes its damping line this way: docs/job-file.md). The law's
// output is added to the request's parameters for that point; the inputs are passed through too
// (so a simulator that evaluates the law itself still sees a and b), unless "drop_inputs": true.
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
