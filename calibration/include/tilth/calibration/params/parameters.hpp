#pragma once
// Parameter space of a job: bounds, linear or log scale, optional normal prior, fixed or free,
// ties (name = k * other). Optimisers work in the unit box u ∈ [0,1]^p of the FREE parameters:
// linear: u = (θ − lo)/(hi − lo); log: u = (ln θ − ln lo)/(ln hi − ln lo).
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tilth/calibration/data/faults.hpp"

namespace tilth::calibration {

using ParameterMap = std::map<std::string, double>;  // physical values, SI, by NAMES.md name

enum class Scale { linear, log };

struct NormalPrior {
  double mean = 0.0;
  double sd = 1.0;
};

struct Tie {
  double factor = 1.0;   // name = factor * target
  std::string target;
};

struct ParameterSpec {
  std::string name;
  std::string unit;
  double lower = 0.0, upper = 0.0;
  Scale scale = Scale::linear;
  double start = 0.0;            // start value (free) or the value (fixed)
  bool fixed = false;
  std::optional<NormalPrior> prior;
  std::optional<Tie> tie;        // a tied parameter is neither free nor fixed: it follows its target

  bool free() const { return !fixed && !tie; }
  double to_unit(double theta) const;
  double from_unit(double u) const;
  double dtheta_du(double theta) const;  // derivative of from_unit at the u of θ
};

class ParameterSpace {
 public:
  ParameterSpace() = default;
  explicit ParameterSpace(std::vector<ParameterSpec> specs);

  const std::vector<ParameterSpec>& specs() const { return specs_; }
  const ParameterSpec& spec(const std::string& name) const;  // throws if unknown
  bool has(const std::string& name) const;

  std::vector<std::string> free_names() const;
  std::size_t n_free() const { return free_names().size(); }

  // Current values of all specs (free = start, fixed = value, ties resolved).
  ParameterMap start_values() const;
  // Fix a parameter at a value / free a fixed one (used by staged jobs).
  void set_value(const std::string& name, double value);
  void set_fixed(const std::string& name, bool fixed);

  // free unit vector → full physical map (fixed values, ties applied). `base` supplies extra
  // pass-through parameters (effect parameters) not in the space.
  ParameterMap expand(const std::vector<double>& u_free, const ParameterMap& base = {}) const;
  std::vector<double> to_unit(const ParameterMap& values) const;  // free params only
  ParameterMap resolve_ties(ParameterMap values) const;           // applies ties in place order

 private:
  std::vector<ParameterSpec> specs_;
};

// Parses the job's "parameters" object. Faults are appended with fields "parameters.<name>.<key>".
ParameterSpace parse_parameters(const nlohmann::json& j, const std::string& file,
                                std::vector<Fault>& faults);
nlohmann::json parameters_to_json(const ParameterSpace& space);

// "2*pb_tau", "pb_tau", "0.5 * pb_tau" → Tie; nullopt if the text is not of that form.
std::optional<Tie> parse_tie(const std::string& text);
std::string tie_text(const Tie& t);  // "2*pb_tau" (inverse of parse_tie)

}  // namespace tilth::calibration
