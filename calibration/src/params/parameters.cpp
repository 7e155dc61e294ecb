// Parameter specs and the unit-box mapping the optimisers work in.
#include "tilth/calibration/params/parameters.hpp"

#include <cmath>
#include <cstdio>
#include <regex>
#include <set>
#include <stdexcept>

#include "tilth/calibration/data/names.hpp"

namespace tilth::calibration {

double ParameterSpec::to_unit(double theta) const {
  if (scale == Scale::log) return (std::log(theta) - std::log(lower)) / (std::log(upper) - std::log(lower));
  return (theta - lower) / (upper - lower);
}

double ParameterSpec::from_unit(double u) const {
  if (scale == Scale::log) return std::exp(std::log(lower) + u * (std::log(upper) - std::log(lower)));
  return lower + u * (upper - lower);
}

double ParameterSpec::dtheta_du(double theta) const {
  if (scale == Scale::log) return theta * (std::log(upper) - std::log(lower));
  return upper - lower;
}

ParameterSpace::ParameterSpace(std::vector<ParameterSpec> specs) : specs_(std::move(specs)) {}

bool ParameterSpace::has(const std::string& name) const {
  for (const auto& s : specs_)
    if (s.name == name) return true;
  return false;
}

const ParameterSpec& ParameterSpace::spec(const std::string& name) const {
  for (const auto& s : specs_)
    if (s.name == name) return s;
  throw std::invalid_argument("unknown parameter '" + name + "' (not in the job's parameters)");
}

std::vector<std::string> ParameterSpace::free_names() const {
  std::vector<std::string> out;
  for (const auto& s : specs_)
    if (s.free()) out.push_back(s.name);
  return out;
}

ParameterMap ParameterSpace::resolve_ties(ParameterMap values) const {
  for (const auto& s : specs_)
    if (s.tie) values[s.name] = s.tie->factor * values.at(s.tie->target);
  return values;
}

ParameterMap ParameterSpace::start_values() const {
  ParameterMap m;
  for (const auto& s : specs_)
    if (!s.tie) m[s.name] = s.start;
  return resolve_ties(m);
}

void ParameterSpace::set_value(const std::string& name, double value) {
  for (auto& s : specs_)
    if (s.name == name) {
      s.start = value;
      return;
    }
  throw std::invalid_argument("unknown parameter '" + name + "'");
}

void ParameterSpace::set_fixed(const std::string& name, bool fixed) {
  for (auto& s : specs_)
    if (s.name == name) {
      if (s.tie) throw std::invalid_argument("parameter '" + name + "' is tied; it cannot be freed or fixed");
      s.fixed = fixed;
      return;
    }
  throw std::invalid_argument("unknown parameter '" + name + "'");
}

ParameterMap ParameterSpace::expand(const std::vector<double>& u_free, const ParameterMap& base) const {
  ParameterMap m = base;
  std::size_t k = 0;
  for (const auto& s : specs_) {
    if (s.tie) continue;
    if (s.free()) {
      if (k >= u_free.size()) throw std::invalid_argument("expand: too few unit-box values");
      // Clamp: optimisers may step a hair outside [0,1].
      const double u = std::min(1.0, std::max(0.0, u_free[k++]));
      m[s.name] = s.from_unit(u);
    } else {
      m[s.name] = s.start;
    }
  }
  if (k != u_free.size()) throw std::invalid_argument("expand: too many unit-box values");
  return resolve_ties(m);
}

std::vector<double> ParameterSpace::to_unit(const ParameterMap& values) const {
  std::vector<double> u;
  for (const auto& s : specs_)
    if (s.free()) u.push_back(s.to_unit(values.at(s.name)));
  return u;
}

std::string tie_text(const Tie& t) {
  if (t.factor == 1.0) return t.target;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.15g", t.factor);
  return std::string(buf) + "*" + t.target;
}

std::optional<Tie> parse_tie(const std::string& text) {
  static const std::regex with_factor(R"(^\s*([-+]?[0-9]*\.?[0-9]+([eE][-+]?[0-9]+)?)\s*\*\s*([A-Za-z_][A-Za-z0-9_]*)\s*$)");
  static const std::regex bare(R"(^\s*([A-Za-z_][A-Za-z0-9_]*)\s*$)");
  std::smatch m;
  if (std::regex_match(text, m, with_factor)) return Tie{std::stod(m[1].str()), m[3].str()};
  if (std::regex_match(text, m, bare)) return Tie{1.0, m[1].str()};
  return std::nullopt;
}

namespace {
const std::set<std::string> kSpecKeys = {"unit", "bounds", "scale", "start", "value", "fixed", "prior", "tie", "note"};

bool finite_number(const nlohmann::json& v) { return v.is_number() && std::isfinite(v.get<double>()); }
}  // namespace

ParameterSpace parse_parameters(const nlohmann::json& j, const std::string& file, std::vector<Fault>& faults) {
  auto fault = [&](const std::string& field, const std::string& msg) { faults.push_back({file, field, msg}); };
  std::vector<ParameterSpec> specs;
  if (!j.is_object() || j.empty()) {
    fault("parameters", "missing; expected an object of parameter name → {bounds, scale, start, ...}");
    return {};
  }
  for (const auto& [name, v] : j.items()) {
    const std::string at = "parameters." + name;
    ParameterSpec s;
    s.name = name;
    const auto canon = canonical_unit(NameKind::parameter, name);
    if (!canon) {
      std::string list;
      for (const auto& n : known_names(NameKind::parameter)) { if (!list.empty()) list += ", "; list += n; }
      fault(at, "unknown parameter '" + name + "'; known: " + list);
      continue;
    }
    s.unit = *canon;
    if (finite_number(v)) {  // shorthand: "mu": 0.6 is a fixed value
      s.fixed = true;
      s.start = v.get<double>();
      s.lower = s.upper = s.start;
      specs.push_back(s);
      continue;
    }
    if (!v.is_object()) {
      fault(at, "expected a number (fixed value) or an object {bounds, scale, start, prior, fixed, tie}");
      continue;
    }
    for (const auto& [k, x] : v.items())
      if (!kSpecKeys.count(k)) fault(at + "." + k, "unknown field; expected unit, bounds, scale, start, value, fixed, prior, tie");
    if (v.contains("unit")) {
      if (!v.at("unit").is_string()) fault(at + ".unit", "expected a string");
      else if (normalise_unit(v.at("unit").get<std::string>()) != *canon)
        fault(at + ".unit", "unit mismatch: '" + v.at("unit").get<std::string>() + "' given, '" + name + "' is in " + *canon);
    }
    if (v.contains("tie")) {
      const auto& t = v.at("tie");
      std::optional<Tie> tie = t.is_string() ? parse_tie(t.get<std::string>()) : std::nullopt;
      if (!tie) fault(at + ".tie", "expected \"k*name\" or \"name\", got " + t.dump());
      else s.tie = tie;
      for (const char* k : {"bounds", "start", "value", "fixed", "prior"})
        if (v.contains(k)) fault(at + "." + k, "a tied parameter follows its target; remove '" + std::string(k) + "'");
      specs.push_back(s);
      continue;
    }
    if (v.contains("scale")) {
      const auto& sc = v.at("scale");
      if (sc == "log") s.scale = Scale::log;
      else if (sc != "linear") fault(at + ".scale", "expected \"linear\" or \"log\", got " + sc.dump());
    }
    if (v.contains("fixed")) {
      if (!v.at("fixed").is_boolean()) fault(at + ".fixed", "expected true or false");
      else s.fixed = v.at("fixed").get<bool>();
    }
    bool have_bounds = false;
    if (v.contains("bounds")) {
      const auto& b = v.at("bounds");
      if (!b.is_array() || b.size() != 2 || !finite_number(b[0]) || !finite_number(b[1])) {
        fault(at + ".bounds", "expected [lower, upper] (two finite numbers), got " + b.dump());
      } else {
        s.lower = b[0].get<double>();
        s.upper = b[1].get<double>();
        have_bounds = true;
        if (!(s.lower < s.upper)) {
          fault(at + ".bounds", "lower (" + b[0].dump() + ") must be < upper (" + b[1].dump() + ")");
          have_bounds = false;
        } else if (s.scale == Scale::log && s.lower <= 0) {
          fault(at + ".bounds", "log scale needs lower > 0, got " + b[0].dump());
          have_bounds = false;
        }
      }
    } else if (!s.fixed) {
      fault(at + ".bounds", "missing; a free parameter needs [lower, upper]");
    }
    const char* value_key = v.contains("value") ? "value" : "start";
    if (v.contains(value_key)) {
      if (!finite_number(v.at(value_key))) {
        fault(at + "." + value_key, "expected a finite number, got " + v.at(value_key).dump());
      } else {
        s.start = v.at(value_key).get<double>();
        // A held parameter's bounds are the range it is plausible in (the diagnosis tests it there,
        // held_parameters.hpp): the range is what is wrong when it leaves out the held value.
        if (have_bounds && s.fixed && (s.start < s.lower || s.start > s.upper))
          fault(at + ".bounds", "the range [" + v.at("bounds")[0].dump() + ", " + v.at("bounds")[1].dump() +
                                    "] does not contain the held value " + v.at(value_key).dump() +
                                    "; a fixed parameter's bounds must contain its value");
        else if (have_bounds && (s.start < s.lower || s.start > s.upper))
          fault(at + "." + value_key, "start " + v.at(value_key).dump() + " is outside its bounds [" +
                                          v.at("bounds")[0].dump() + ", " + v.at("bounds")[1].dump() + "]");
      }
    } else if (s.fixed) {
      fault(at + ".value", "missing; a fixed parameter needs its value");
    } else if (have_bounds) {
      s.start = s.scale == Scale::log ? std::sqrt(s.lower * s.upper) : 0.5 * (s.lower + s.upper);
    }
    if (!have_bounds && s.fixed) s.lower = s.upper = s.start;
    if (v.contains("prior")) {
      const auto& p = v.at("prior");
      const auto& q = p.is_object() && p.contains("normal") ? p.at("normal") : p;
      if (!q.is_object() || !q.contains("mean") || !q.contains("sd") || !finite_number(q.at("mean")) ||
          !finite_number(q.at("sd")) || q.at("sd").get<double>() <= 0)
        fault(at + ".prior", "expected {\"mean\": m, \"sd\": s > 0} (a normal prior), got " + p.dump());
      else
        s.prior = NormalPrior{q.at("mean").get<double>(), q.at("sd").get<double>()};
    }
    specs.push_back(s);
  }
  // Ties must point at a parameter of the job that is not itself tied.
  for (const auto& s : specs) {
    if (!s.tie) continue;
    const std::string at = "parameters." + s.name + ".tie";
    bool found = false;
    for (const auto& t : specs)
      if (t.name == s.tie->target) {
        found = true;
        if (t.tie) fault(at, "target '" + t.name + "' is itself tied; tie to an untied parameter");
      }
    if (!found) fault(at, "target '" + s.tie->target + "' is not a parameter of this job");
    if (s.tie->target == s.name) fault(at, "a parameter cannot be tied to itself");
  }
  return ParameterSpace(std::move(specs));
}

nlohmann::json parameters_to_json(const ParameterSpace& space) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& s : space.specs()) {
    nlohmann::json p;
    p["unit"] = s.unit;
    if (s.tie) {
      p["tie"] = tie_text(*s.tie);
      j[s.name] = p;
      continue;
    }
    if (s.lower < s.upper) p["bounds"] = {s.lower, s.upper};
    p["scale"] = s.scale == Scale::log ? "log" : "linear";
    p[s.fixed ? "value" : "start"] = s.start;
    p["fixed"] = s.fixed;
    if (s.prior) p["prior"] = {{"mean", s.prior->mean}, {"sd", s.prior->sd}};
    j[s.name] = p;
  }
  return j;
}

}  // namespace tilth::calibration
