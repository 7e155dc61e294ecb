#include "tilth/calibration/params/laws.hpp"

#include <algorithm>
#include <set>
#include <stdexcept>

#include "tilth/calibration/data/names.hpp"

namespace tilth::calibration {

double Law::evaluate(const ParameterMap& params, const std::map<std::string, double>& covariates) const {
  auto get = [&](const std::string& n) {
    auto it = params.find(n);
    if (it == params.end()) throw std::invalid_argument("law '" + output + "': parameter '" + n + "' has no value");
    return it->second;
  };
  auto cv = covariates.find(covariate);
  if (cv == covariates.end())
    throw std::invalid_argument("law '" + output + "': data point has no covariate '" + covariate + "'");
  const double y = get(intercept) + get(slope) * cv->second;
  return type == "clamped_line" ? std::max(0.0, y) : y;
}

ParameterMap apply_laws(const std::vector<Law>& laws, const ParameterMap& params,
                        const std::map<std::string, double>& covariates) {
  ParameterMap out = params;
  for (const auto& law : laws) {
    // A law acts along its covariate; points without it (a shear box has no speed) are left
    // untouched, so the effect is neutral there.
    if (!covariates.count(law.covariate)) continue;
    out[law.output] = law.evaluate(params, covariates);
    if (law.drop_inputs) {
      out.erase(law.intercept);
      out.erase(law.slope);
    }
  }
  return out;
}

std::vector<Law> parse_laws(const nlohmann::json& j, const std::string& file, std::vector<Fault>& faults) {
  std::vector<Law> laws;
  auto fault = [&](const std::string& field, const std::string& msg) { faults.push_back({file, field, msg}); };
  if (!j.is_array()) {
    fault("laws", "expected an array of laws");
    return laws;
  }
  static const std::set<std::string> keys = {"type", "output", "intercept", "slope", "covariate", "drop_inputs", "note"};
  for (std::size_t i = 0; i < j.size(); ++i) {
    const std::string at = "laws[" + std::to_string(i) + "]";
    const auto& l = j[i];
    if (!l.is_object()) {
      fault(at, "expected an object {type, output, intercept, slope, covariate}");
      continue;
    }
    for (const auto& [k, v] : l.items())
      if (!keys.count(k)) fault(at + "." + k, "unknown field; expected type, output, intercept, slope, covariate, drop_inputs");
    Law law;
    bool ok = true;
    for (auto [key, dst] : {std::pair<const char*, std::string*>{"type", &law.type}, {"output", &law.output},
                            {"intercept", &law.intercept}, {"slope", &law.slope}, {"covariate", &law.covariate}}) {
      if (!l.contains(key) || !l.at(key).is_string()) {
        fault(at + "." + key, "missing; expected a string");
        ok = false;
      } else {
        *dst = l.at(key).get<std::string>();
      }
    }
    if (!ok) continue;
    if (law.type != "line" && law.type != "clamped_line")
      fault(at + ".type", "'" + law.type + "' is not a known law; expected line or clamped_line");
    if (!is_known(NameKind::covariate, law.covariate)) fault(at + ".covariate", "unknown covariate '" + law.covariate + "'");
    if (!is_known(NameKind::parameter, law.output)) fault(at + ".output", "unknown parameter '" + law.output + "'");
    if (l.contains("drop_inputs")) law.drop_inputs = l.value("drop_inputs", false);
    laws.push_back(law);
  }
  return laws;
}

nlohmann::json laws_to_json(const std::vector<Law>& laws) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& l : laws)
    j.push_back({{"type", l.type}, {"output", l.output}, {"intercept", l.intercept}, {"slope", l.slope},
                 {"covariate", l.covariate}, {"drop_inputs", l.drop_inputs}});
  return j;
}

}  // namespace tilth::calibration
