#pragma once
// Tolerant reads from report JSON: a missing key, a null or a wrong type gives the fallback
// (NaN for numbers), so a report renders whatever blocks are present.
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace tilth::calibration::report {

inline const nlohmann::json& field(const nlohmann::json& j, const char* key) {
  static const nlohmann::json null_json;
  if (!j.is_object()) return null_json;
  auto it = j.find(key);
  return it == j.end() ? null_json : *it;
}

inline double number(const nlohmann::json& j) {
  return j.is_number() ? j.get<double>() : std::numeric_limits<double>::quiet_NaN();
}
inline double number(const nlohmann::json& j, const char* key) { return number(field(j, key)); }

inline std::string text(const nlohmann::json& j, const char* key, const std::string& fallback = "") {
  const auto& v = field(j, key);
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  return fallback;
}

inline bool flag(const nlohmann::json& j, const char* key, bool fallback = false) {
  const auto& v = field(j, key);
  return v.is_boolean() ? v.get<bool>() : fallback;
}

// A number for people: 4 significant digits, "—" for undefined.
inline std::string show(double v, const char* format = "%.4g") {
  if (!std::isfinite(v)) return "—";
  char buf[48];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

// A p-value for people: 3 significant digits, or "< 1e-300" where a double has underflowed (a p
// of exactly 0 is never the truth). show_p: the same after "p = " or "p ".
inline std::string show_p_value(double p) {
  if (std::isfinite(p) && p >= 0 && p < 1e-300) return "< 1e-300";
  return show(p, "%.3g");
}
inline std::string show_p(double p) {
  const std::string v = show_p_value(p);
  return v[0] == '<' ? "p " + v : "p = " + v;
}

inline std::string show_scalar(const nlohmann::json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  if (v.is_number()) return show(v.get<double>());
  if (v.is_null()) return "—";
  if (v.is_array()) {
    std::string s;
    for (const auto& e : v) {
      if (!e.is_primitive()) return "…";
      s += (s.empty() ? "" : ", ") + show_scalar(e);
    }
    return s;
  }
  return "…";
}

inline std::vector<double> numbers(const nlohmann::json& j) {
  std::vector<double> v;
  if (j.is_array())
    for (const auto& e : j) v.push_back(number(e));
  return v;
}

inline std::vector<std::string> strings(const nlohmann::json& j) {
  std::vector<std::string> v;
  if (j.is_array())
    for (const auto& e : j) v.push_back(e.is_string() ? e.get<std::string>() : show_scalar(e));
  return v;
}

}  // namespace tilth::calibration::report
