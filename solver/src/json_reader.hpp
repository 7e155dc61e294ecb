#pragma once
// Strict JSON object reader: every read names its field path, and finish() rejects fields that
// were never read (unknown fields). Internal to the solver.
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tilth/solver/types.hpp"

namespace tilth::solver::detail {

class ObjectReader {
 public:
  ObjectReader(const nlohmann::json& j, std::string source, std::string path)
      : j_(j), source_(std::move(source)), path_(std::move(path)) {
    if (!j_.is_object()) fail(path_.empty() ? "scenario" : path_, "expected a JSON object");
  }
  bool has(const std::string& k) const { return j_.contains(k); }
  std::string field(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }
  [[noreturn]] void fail(const std::string& field_path, const std::string& what) const {
    throw std::invalid_argument(source_ + ": " + field_path + ": " + what);
  }
  const nlohmann::json& raw(const std::string& k) {
    used_.insert(k);
    return j_.at(k);
  }
  double number(const std::string& k) {
    const auto& v = need(k);
    if (!v.is_number()) fail(field(k), "expected a number");
    return v.get<double>();
  }
  double number(const std::string& k, double def) { return has(k) ? number(k) : def; }
  double positive(const std::string& k) {
    const double v = number(k);
    if (!(v > 0.0)) fail(field(k), "must be > 0 (got " + num(v) + ")");
    return v;
  }
  double positive(const std::string& k, double def) { return has(k) ? positive(k) : def; }
  double non_negative(const std::string& k, double def) {
    if (!has(k)) return def;
    const double v = number(k);
    if (!(v >= 0.0)) fail(field(k), "must be >= 0 (got " + num(v) + ")");
    return v;
  }
  std::int64_t integer(const std::string& k, std::int64_t def, std::int64_t min_value) {
    if (!has(k)) return def;
    const auto& v = need(k);
    if (!v.is_number_integer()) fail(field(k), "expected an integer");
    const auto x = v.get<std::int64_t>();
    if (x < min_value) fail(field(k), "must be >= " + std::to_string(min_value) + " (got " + std::to_string(x) + ")");
    return x;
  }
  bool boolean(const std::string& k, bool def) {
    if (!has(k)) return def;
    const auto& v = need(k);
    if (!v.is_boolean()) fail(field(k), "expected true or false");
    return v.get<bool>();
  }
  std::string string(const std::string& k, const std::string& def) {
    if (!has(k)) return def;
    const auto& v = need(k);
    if (!v.is_string()) fail(field(k), "expected a string");
    return v.get<std::string>();
  }
  std::string string(const std::string& k) {
    need(k);
    return string(k, "");
  }
  Vec3 vec3(const std::string& k) {
    const auto& v = need(k);
    if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
      fail(field(k), "expected an array of three numbers");
    return Vec3(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
  }
  Vec3 vec3(const std::string& k, const Vec3& def) { return has(k) ? vec3(k) : def; }
  std::vector<double> numbers(const std::string& k) {
    const auto& v = need(k);
    if (!v.is_array()) fail(field(k), "expected an array of numbers");
    std::vector<double> out;
    for (const auto& e : v) {
      if (!e.is_number()) fail(field(k), "expected an array of numbers");
      out.push_back(e.get<double>());
    }
    return out;
  }
  ObjectReader object(const std::string& k) { return ObjectReader(need(k), source_, field(k)); }
  const nlohmann::json& array(const std::string& k) {
    const auto& v = need(k);
    if (!v.is_array()) fail(field(k), "expected an array");
    return v;
  }
  void finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it)
      if (!used_.count(it.key())) fail(field(it.key()), "unknown field");
  }
  const std::string& source() const { return source_; }
  const std::string& path() const { return path_; }

 private:
  const nlohmann::json& need(const std::string& k) {
    if (!j_.contains(k)) fail(field(k), "required field is missing");
    used_.insert(k);
    return j_.at(k);
  }
  static std::string num(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
  }
  const nlohmann::json& j_;
  std::string source_, path_;
  std::set<std::string> used_;
};

}  // namespace tilth::solver::detail
