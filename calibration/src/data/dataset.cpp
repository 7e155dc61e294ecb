// Data-set loading and validation (schema: docs/datasets.md). The validator walks the
// whole document and collects every fault, so one run of `tilth validate` lists all of them.
#include "tilth/calibration/data/dataset.hpp"

#include <cmath>
#include <filesystem>
#include <set>

#include "tilth/calibration/data/names.hpp"

namespace tilth::calibration {

namespace {

const std::set<std::string> kKinds = {"shear_box", "triaxial", "soil_bin", "points"};
const std::set<std::string> kProvenanceTypes = {"paper", "measured", "synthetic"};
const std::set<std::string> kTopKeys = {"kind", "name", "description", "provenance", "units", "scenario", "points"};
const std::set<std::string> kPointKeys = {"observable", "value", "sigma", "covariates", "series", "note", "label"};
const std::set<std::string> kSeriesKeys = {"axis", "x", "values", "sigma"};

std::string describe(const nlohmann::json& v) {
  if (v.is_string()) {
    std::string s = "\"";
    s += v.get<std::string>();
    s += '"';
    return s;
  }
  return v.dump();
}

struct Checker {
  std::string file;
  std::vector<Fault>& faults;
  void fault(const std::string& field, const std::string& msg) { faults.push_back({file, field, msg}); }

  // A finite number; `what` says what the number is for.
  bool number(const nlohmann::json& parent, const std::string& key, const std::string& field, bool required = true) {
    if (!parent.contains(key)) {
      if (required) fault(field, "missing; expected a finite number");
      return false;
    }
    const auto& v = parent.at(key);
    if (!v.is_number()) {
      if (v.is_string() && (v == "NaN" || v == "Infinity" || v == "-Infinity"))
        fault(field, "is " + v.get<std::string>() + "; expected a finite number");
      else if (v.is_null())
        fault(field, "is null (NaN?); expected a finite number");
      else
        fault(field, "expected a finite number, got " + describe(v));
      return false;
    }
    if (!std::isfinite(v.get<double>())) {
      fault(field, "is not finite; expected a finite number");
      return false;
    }
    return true;
  }
  bool string(const nlohmann::json& parent, const std::string& key, const std::string& field) {
    if (!parent.contains(key)) {
      fault(field, "missing; expected a string");
      return false;
    }
    if (!parent.at(key).is_string() || parent.at(key).get<std::string>().empty()) {
      fault(field, "expected a non-empty string, got " + describe(parent.at(key)));
      return false;
    }
    return true;
  }
};

void check_unit(Checker& c, const nlohmann::json& doc, NameKind kind, const std::string& name,
                std::set<std::string>& checked) {
  if (!checked.insert(name).second) return;
  const auto canon = canonical_unit(kind, name);
  if (!canon) return;  // unknown names are reported where they are used
  if (!doc.contains("units") || !doc.at("units").is_object()) return;  // reported once at top level
  const auto& units = doc.at("units");
  if (!units.contains(name)) {
    c.fault("units." + name, "missing; expected the unit of '" + name + "' (" + *canon + ")");
    return;
  }
  if (!units.at(name).is_string()) {
    c.fault("units." + name, "expected a unit string, got " + describe(units.at(name)));
    return;
  }
  const std::string given = units.at(name).get<std::string>();
  if (normalise_unit(given) != *canon)
    c.fault("units." + name, "unit mismatch: '" + given + "' given, '" + name + "' is in " + *canon);
}

// An object (else a fault saying `shape`) whose every key is in `keys` (else a fault per key,
// saying `expected`). False when it is not an object: there is nothing further to check.
bool check_object(Checker& c, const nlohmann::json& obj, const std::string& at, const std::set<std::string>& keys,
                  const std::string& shape, const std::string& expected) {
  if (!obj.is_object()) {
    c.fault(at, "expected an object " + shape);
    return false;
  }
  for (const auto& [k, v] : obj.items())
    if (!keys.count(k)) c.fault(at + "." + k, "unknown field; expected " + expected);
  return true;
}

// A string field `key` naming a registered observable or covariate (`what`): known, and its unit
// declared in the document's units.
void check_named(Checker& c, const nlohmann::json& doc, const nlohmann::json& obj, const std::string& key,
                 NameKind kind, const std::string& what, const std::string& at, std::set<std::string>& unit_checked) {
  const std::string f = at + "." + key;
  if (!c.string(obj, key, f)) return;
  const std::string name = obj.at(key).get<std::string>();
  if (!is_known(kind, name)) c.fault(f, "unknown " + what + " '" + name + "'");
  else check_unit(c, doc, kind, name, unit_checked);
}

void check_provenance(Checker& c, const nlohmann::json& doc) {
  if (!doc.contains("provenance")) {
    c.fault("provenance", "missing; every data set needs a provenance block (type paper|measured|synthetic, source)");
    return;
  }
  const auto& p = doc.at("provenance");
  if (!p.is_object()) {
    c.fault("provenance", "expected an object");
    return;
  }
  c.string(p, "source", "provenance.source");
  if (!c.string(p, "type", "provenance.type")) return;
  const std::string type = p.at("type").get<std::string>();
  if (!kProvenanceTypes.count(type)) {
    c.fault("provenance.type", "'" + type + "' is not one of paper, measured, synthetic");
    return;
  }
  if (type == "paper") c.string(p, "section", "provenance.section");
  if (type == "synthetic") {
    c.string(p, "command", "provenance.command");
    if (!p.contains("parameters") || !p.at("parameters").is_object())
      c.fault("provenance.parameters", "missing; a synthetic data set states the parameters it was generated at (object)");
    if (!p.contains("seed") || !p.at("seed").is_number_integer())
      c.fault("provenance.seed", "missing; expected the integer seed of the generator");
    c.number(p, "noise", "provenance.noise");
  }
}

void check_covariates(Checker& c, const nlohmann::json& doc, const nlohmann::json& point, const std::string& at,
                      std::set<std::string>& unit_checked) {
  if (!point.contains("covariates")) return;  // a point may have no covariates (one fixed condition)
  const auto& cov = point.at("covariates");
  if (!cov.is_object()) {
    c.fault(at + ".covariates", "expected an object of covariate name → value");
    return;
  }
  for (const auto& [name, v] : cov.items()) {
    const std::string f = at + ".covariates." + name;
    if (!is_known(NameKind::covariate, name)) {
      std::string list;
      for (const auto& n : known_names(NameKind::covariate)) { if (!list.empty()) list += ", "; list += n; }
      c.fault(f, "unknown covariate '" + name + "'; known: " + list);
      continue;
    }
    c.number(cov, name, f);
    check_unit(c, doc, NameKind::covariate, name, unit_checked);
  }
}

void check_series(Checker& c, const nlohmann::json& doc, const nlohmann::json& s, const std::string& at,
                  std::set<std::string>& unit_checked) {
  if (!check_object(c, s, at, kSeriesKeys, "{axis, x, values, sigma}", "axis, x, values, sigma")) return;
  check_named(c, doc, s, "axis", NameKind::covariate, "covariate", at, unit_checked);
  std::size_t n = 0;
  for (const char* key : {"x", "values"}) {
    const std::string f = at + "." + key;
    if (!s.contains(key) || !s.at(key).is_array() || s.at(key).empty()) {
      c.fault(f, "missing; expected a non-empty array of numbers");
      continue;
    }
    const auto& arr = s.at(key);
    if (n && arr.size() != n) c.fault(f, "has " + std::to_string(arr.size()) + " entries, x has " + std::to_string(n));
    n = arr.size();
    for (std::size_t i = 0; i < arr.size(); ++i) {
      nlohmann::json wrap = {{"v", arr[i]}};
      c.number(wrap, "v", f + "[" + std::to_string(i) + "]");
    }
  }
  if (!s.contains("sigma")) {
    c.fault(at + ".sigma", "missing; expected σ > 0 (a number, or an array as long as values)");
  } else if (s.at("sigma").is_array()) {
    const auto& arr = s.at("sigma");
    if (n && arr.size() != n) c.fault(at + ".sigma", "has " + std::to_string(arr.size()) + " entries, values has " + std::to_string(n));
    for (std::size_t i = 0; i < arr.size(); ++i) {
      nlohmann::json wrap = {{"v", arr[i]}};
      const std::string f = at + ".sigma[" + std::to_string(i) + "]";
      if (c.number(wrap, "v", f) && arr[i].get<double>() <= 0) c.fault(f, "must be > 0");
    }
  } else if (c.number(s, "sigma", at + ".sigma") && s.at("sigma").get<double>() <= 0) {
    c.fault(at + ".sigma", "must be > 0");
  }
}

}  // namespace

std::vector<Fault> validate_dataset(const nlohmann::json& doc, const std::string& file) {
  std::vector<Fault> faults;
  Checker c{file, faults};
  if (!doc.is_object()) {
    c.fault("", "expected a JSON object (a data set)");
    return faults;
  }
  for (const auto& [k, v] : doc.items())
    if (!kTopKeys.count(k)) c.fault(k, "unknown field; expected kind, name, description, provenance, units, scenario, points");
  if (c.string(doc, "kind", "kind") && !kKinds.count(doc.at("kind").get<std::string>()))
    c.fault("kind", "'" + doc.at("kind").get<std::string>() + "' is not one of shear_box, triaxial, soil_bin, points");
  check_provenance(c, doc);
  if (!doc.contains("units") || !doc.at("units").is_object())
    c.fault("units", "missing; expected an object giving the unit of every observable and covariate used");
  if (doc.contains("scenario") && !doc.at("scenario").is_object()) c.fault("scenario", "expected an object");

  if (!doc.contains("points") || !doc.at("points").is_array() || doc.at("points").empty()) {
    c.fault("points", "missing; expected a non-empty array of data points");
    return faults;
  }
  std::set<std::string> unit_checked;
  const auto& points = doc.at("points");
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::string at = "points[" + std::to_string(i) + "]";
    const auto& p = points[i];
    if (!check_object(c, p, at, kPointKeys, "{observable, value, sigma, covariates}",
                      "observable, value, sigma, covariates, series"))
      continue;
    check_named(c, doc, p, "observable", NameKind::observable, "observable", at, unit_checked);
    check_covariates(c, doc, p, at, unit_checked);
    if (p.contains("series")) {
      if (p.contains("value") || p.contains("sigma"))
        c.fault(at, "has both a series and a value/sigma; a point is either scalar or a series");
      check_series(c, doc, p.at("series"), at + ".series", unit_checked);
      if (p.contains("covariates") && p.at("covariates").is_object() && p.at("series").is_object() &&
          p.at("series").contains("axis") && p.at("series").at("axis").is_string() &&
          p.at("covariates").contains(p.at("series").at("axis").get<std::string>()))
        c.fault(at + ".covariates", "also gives the series axis '" + p.at("series").at("axis").get<std::string>() + "'");
      continue;
    }
    c.number(p, "value", at + ".value");
    if (!p.contains("sigma")) c.fault(at + ".sigma", "missing; every value needs its uncertainty σ > 0");
    else if (c.number(p, "sigma", at + ".sigma") && p.at("sigma").get<double>() <= 0)
      c.fault(at + ".sigma", "is " + describe(p.at("sigma")) + "; σ must be > 0");
  }
  return faults;
}

DataSet dataset_from_json(const nlohmann::json& doc, const std::string& file) {
  throw_if_faults(validate_dataset(doc, file));
  DataSet d;
  std::error_code ec;
  const auto abs = std::filesystem::absolute(file, ec);
  d.path = ec ? file : abs.lexically_normal().string();
  d.kind = doc.at("kind").get<std::string>();
  d.name = doc.contains("name") && doc.at("name").is_string() ? doc.at("name").get<std::string>()
                                                               : std::filesystem::path(file).stem().string();
  d.provenance.raw = doc.at("provenance");
  d.provenance.type = doc.at("provenance").at("type").get<std::string>();
  d.provenance.source = doc.at("provenance").at("source").get<std::string>();
  for (const auto& [k, v] : doc.at("units").items())
    if (v.is_string()) d.units[k] = v.get<std::string>();
  d.scenario = doc.value("scenario", nlohmann::json::object());
  const auto& points = doc.at("points");
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    DataPoint base;
    base.observable = p.at("observable").get<std::string>();
    if (p.contains("covariates"))
      for (const auto& [k, v] : p.at("covariates").items()) base.covariates[k] = v.get<double>();
    base.label = "points[" + std::to_string(i) + "]";
    if (!p.contains("series")) {
      base.value = p.at("value").get<double>();
      base.sigma = p.at("sigma").get<double>();
      d.points.push_back(base);
      continue;
    }
    const auto& s = p.at("series");
    base.series_axis = s.at("axis").get<std::string>();
    const auto& xs = s.at("x");
    const auto& ys = s.at("values");
    for (std::size_t k = 0; k < xs.size(); ++k) {
      DataPoint q = base;
      q.covariates[q.series_axis] = xs[k].get<double>();
      q.value = ys[k].get<double>();
      q.sigma = s.at("sigma").is_array() ? s.at("sigma")[k].get<double>() : s.at("sigma").get<double>();
      q.label = base.label + ".series[" + std::to_string(k) + "]";
      d.points.push_back(q);
    }
  }
  return d;
}

DataSet load_dataset(const std::string& path) { return dataset_from_json(read_json_file(path), path); }

nlohmann::json dataset_to_json(const DataSet& d) {
  nlohmann::json j;
  j["kind"] = d.kind;
  j["name"] = d.name;
  j["provenance"] = d.provenance.raw;
  j["units"] = d.units;
  if (!d.scenario.empty()) j["scenario"] = d.scenario;
  nlohmann::json pts = nlohmann::json::array();
  for (const auto& p : d.points) {
    nlohmann::json q = {{"observable", p.observable}, {"value", p.value}, {"sigma", p.sigma}};
    q["covariates"] = p.covariates;
    pts.push_back(q);
  }
  j["points"] = pts;
  return j;
}

}  // namespace tilth::calibration
