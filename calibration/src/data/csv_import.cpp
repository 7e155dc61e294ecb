// CSV → data set (format: csv_import.hpp, docs/commands/import.md). The header decides what each
// column is and which unit its cells are in before any row is read, so a unit of the wrong
// dimension or a missing σ column is reported at the header, and a bad cell at its line and
// column. The first fault ends the import: the user fixes the file and runs it again.
#include "tilth/calibration/data/csv_import.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "csv_table.hpp"
#include "tilth/calibration/data/dataset.hpp"
#include "tilth/calibration/data/names.hpp"
#include "tilth/calibration/data/unit_conversion.hpp"
#include "tilth/calibration/reproduce/sha256.hpp"

namespace tilth::calibration {

namespace {

const std::string kSigmaSuffix = "_sigma";
const std::set<std::string> kImportKinds = {"soil_bin", "shear_box", "triaxial"};
// Covariates along which a simulator returns a curve: their rows form series points, so the curve
// costs one simulation instead of one per row (models/evaluate.hpp groups requests by the rest).
const std::set<std::string> kSeriesAxes = {"displacement_m", "axial_strain"};

enum class Role { ignored, covariate, axis, value, sigma };

// What a column name (a header label or a --column/--unit key) stands for.
struct Target {
  Role role = Role::ignored;
  std::string name;  // the observable or covariate; for a σ column its observable
};

std::optional<Target> classify(const std::string& label) {
  if (is_known(NameKind::observable, label)) return Target{Role::value, label};
  if (is_known(NameKind::covariate, label))
    return Target{kSeriesAxes.count(label) ? Role::axis : Role::covariate, label};
  if (label.size() > kSigmaSuffix.size() && label.compare(label.size() - kSigmaSuffix.size(), std::string::npos, kSigmaSuffix) == 0) {
    const std::string base = label.substr(0, label.size() - kSigmaSuffix.size());
    if (is_known(NameKind::observable, base)) return Target{Role::sigma, base};
  }
  return std::nullopt;
}

// A converted value to 15 significant digits, so 2.88 km/h is written 0.8 m/s and not
// 0.7999999999999999: the factor's rounding error sits in the 16th digit, which no instrument resolves.
double tidy(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.15g", x);
  return std::strtod(buf, nullptr);
}

std::string target_key(const Target& t) { return t.role == Role::sigma ? t.name + kSigmaSuffix : t.name; }

std::string join(const std::vector<std::string>& items, const std::string& sep = ", ") {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : sep) + s;
  return out;
}

std::string known_columns() {
  return "an observable (" + join(known_names(NameKind::observable)) + "), its σ as <observable>_sigma, or a covariate (" +
         join(known_names(NameKind::covariate)) + ")";
}

struct Column {
  std::size_t index = 0;    // 0-based position in the header
  std::string header;       // the header cell as written
  std::string label;        // the header without its "[unit]"
  std::string header_unit;  // the unit in brackets, "" when none
  Target target;
  std::string unit;         // the unit its cells are in
  std::string canonical;    // the SI unit of the data set
  UnitFactor factor;
  std::size_t partner = 0;  // value ↔ σ column index
};

class Importer {
 public:
  Importer(const std::string& file, const CsvImportOptions& o) : file_(file), o_(o) {}

  nlohmann::json run(const std::string& text) {
    check_options();
    table_ = csv::read_table(text, file_);
    if (!table_.header) {
      if (table_.comments.empty() && std::all_of(text.begin(), text.end(), [](char c) { return std::isspace(static_cast<unsigned char>(c)); }))
        fail_line(1, "empty file; expected a header row naming the columns, e.g. speed_m_s [m/s],draft_N [N],draft_N_sigma [N]");
      fail_line(table_.lines, "no header row after the '#' notes; expected a row naming the columns");
    }
    read_header();
    if (table_.rows.empty()) fail_line(table_.header->line, "the header is the last row: no data rows follow it");
    for (const auto& row : table_.rows) read_row(row);
    return document(text);
  }

 private:
  const std::string& file_;
  const CsvImportOptions& o_;
  csv::Table table_;
  std::vector<Column> columns_;
  nlohmann::json points_ = nlohmann::json::array();
  std::set<std::string> used_names_;
  struct SeriesEnd {
    std::size_t point = 0;  // index in points_
    double x = 0;           // last x (SI)
    std::string cell;       // last x as written
    std::size_t line = 0;
  };
  std::map<std::string, SeriesEnd> series_;  // observable + other covariates → its series so far

  [[noreturn]] void fail_line(std::size_t line, const std::string& what) const {
    throw InputError({{file_, "line " + std::to_string(line), what}});
  }
  [[noreturn]] void fail_at(std::size_t line, const Column& c, const std::string& what) const {
    throw InputError({{file_, "line " + std::to_string(line) + ", column " + std::to_string(c.index + 1) + " (" + c.header + ")", what}});
  }
  [[noreturn]] void fail_option(const std::string& flag, const std::string& what) const {
    throw InputError({{file_, flag, what}});
  }

  void check_options() const {
    if (!kImportKinds.count(o_.kind)) fail_option("--kind", "'" + o_.kind + "' is not one of soil_bin, shear_box, triaxial");
    if (o_.source.empty())
      fail_option("--source", "missing; say where the measurements come from (laboratory, date, operator, instrument)");
    for (const auto& [flag, map] : {std::pair{"--column", &o_.columns}, std::pair{"--unit", &o_.units}})
      for (const auto& [name, v] : *map)
        if (!classify(name))
          fail_option(std::string(flag) + " " + name + "=" + v, "'" + name + "' is not " + known_columns());
  }

  void read_header() {
    const csv::Row& h = *table_.header;
    // The --column mappings by the header they name.
    std::map<std::string, std::string> mapped;  // header label → target key
    for (const auto& [name, header] : o_.columns) mapped[header] = name;
    std::set<std::string> found_labels;
    std::map<std::string, std::size_t> by_key;  // target key → column index
    for (std::size_t i = 0; i < h.cells.size(); ++i) {
      Column c;
      c.index = i;
      c.header = h.cells[i];
      split_header(h.line, c);
      found_labels.insert(c.label);
      if (std::find(o_.ignore.begin(), o_.ignore.end(), c.label) != o_.ignore.end()) {
        columns_.push_back(c);
        continue;
      }
      const auto m = mapped.find(c.label);
      const auto t = classify(m != mapped.end() ? m->second : c.label);
      if (!t && c.label.find_first_of(";\t") != std::string::npos)
        fail_at(h.line, c, "not a column name: cells are separated by commas (',') and decimals written with '.'");
      if (!t)
        fail_at(h.line, c, "not a column tilth knows; expected " + known_columns() +
                               ". Map it with --column NAME='" + c.label + "' or leave it out with --ignore '" + c.label + "'");
      c.target = *t;
      const auto [it, fresh] = by_key.emplace(target_key(c.target), i);
      if (!fresh)
        fail_at(h.line, c, "a second column for " + target_key(c.target) + " (column " + std::to_string(it->second + 1) +
                               " is " + target_key(c.target) + " already)");
      columns_.push_back(c);
    }
    for (const auto& [name, header] : o_.columns)
      if (!found_labels.count(header))
        fail_line(h.line, "no column '" + header + "' (--column " + name + "=" + header + "); the header has " + join(h.cells));
    for (const auto& header : o_.ignore)
      if (!found_labels.count(header)) fail_line(h.line, "no column '" + header + "' (--ignore); the header has " + join(h.cells));
    for (const auto& [name, unit] : o_.units)
      if (!by_key.count(name)) fail_line(h.line, "no column is " + name + " (--unit " + name + "=" + unit + ")");
    pair_values_with_sigmas(h.line, by_key);
    // Units: value and covariate columns first, since a σ column without a unit takes its value's.
    for (auto& c : columns_)
      if (c.target.role != Role::ignored && c.target.role != Role::sigma) set_unit(h.line, c, "");
    for (auto& c : columns_)
      if (c.target.role == Role::sigma) set_unit(h.line, c, columns_[c.partner].unit);
    std::size_t axes = 0;
    for (const auto& c : columns_)
      if (c.target.role == Role::axis && ++axes > 1)
        fail_at(h.line, c, "a second series axis; a file holds curves along one axis (displacement_m or axial_strain)");
  }

  void split_header(std::size_t line, Column& c) const {
    const auto open = c.header.find('[');
    c.label = c.header;
    if (open != std::string::npos) {
      const auto close = c.header.find(']', open);
      if (close == std::string::npos || c.header.find_first_not_of(" \t", close + 1) != std::string::npos)
        fail_at(line, c, "expected NAME [UNIT] with the unit in brackets at the end");
      c.label = c.header.substr(0, open);
      c.header_unit = c.header.substr(open + 1, close - open - 1);
      c.header_unit.erase(0, c.header_unit.find_first_not_of(" \t"));
      c.header_unit.erase(c.header_unit.find_last_not_of(" \t") + 1);
      if (c.header_unit.empty()) fail_at(line, c, "empty unit in brackets; write the unit, e.g. [kN], or leave the brackets out for SI");
    }
    c.label.erase(c.label.find_last_not_of(" \t") + 1);
    if (c.label.empty()) fail_at(line, c, "empty header; every column needs a name");
  }

  void pair_values_with_sigmas(std::size_t line, const std::map<std::string, std::size_t>& by_key) {
    bool any_value = false;
    for (auto& c : columns_) {
      if (c.target.role == Role::value) {
        any_value = true;
        const auto s = by_key.find(c.target.name + kSigmaSuffix);
        if (s == by_key.end())
          fail_line(line, "no column " + c.target.name + kSigmaSuffix + " for the σ of " + c.target.name + " (column " +
                              std::to_string(c.index + 1) + "); every value needs its standard uncertainty. Add a column '" +
                              c.target.name + kSigmaSuffix + " [UNIT]' or map one with --column " + c.target.name + kSigmaSuffix + "=HEADER");
        c.partner = s->second;
      } else if (c.target.role == Role::sigma) {
        const auto v = by_key.find(c.target.name);
        if (v == by_key.end()) fail_at(line, c, "a σ without its value column " + c.target.name);
        c.partner = v->second;
      }
    }
    if (!any_value) fail_line(line, "no observable column; expected at least one of " + join(known_names(NameKind::observable)) + " with its _sigma column");
  }

  // The unit of column c: from its header, from --unit, else `fallback`, else SI.
  void set_unit(std::size_t line, Column& c, const std::string& fallback) {
    c.canonical = *canonical_unit(c.target.role == Role::value || c.target.role == Role::sigma ? NameKind::observable : NameKind::covariate,
                                  c.target.name);
    const auto flag = o_.units.find(target_key(c.target));
    if (flag != o_.units.end() && !c.header_unit.empty() && normalise_unit(flag->second) != normalise_unit(c.header_unit))
      fail_at(line, c, "two units: [" + c.header_unit + "] in the header and --unit " + flag->first + "=" + flag->second);
    c.unit = !c.header_unit.empty() ? c.header_unit : flag != o_.units.end() ? flag->second : !fallback.empty() ? fallback : c.canonical;
    const auto f = conversion_to(c.canonical, c.unit);
    if (!f) {
      const auto other = canonical_of_unit(c.unit);
      const std::string what = other ? "'" + c.unit + "' is a unit of " + *other + ", but " + c.target.name + " is in " + c.canonical
                                     : "unknown unit '" + c.unit + "'; " + c.target.name + " is in " + c.canonical;
      fail_at(line, c, what + "; expected one of " + join(units_convertible_to(c.canonical)));
    }
    c.factor = *f;
  }

  // The cell of column c as a number in SI.
  double number(const csv::Row& row, const Column& c) const {
    const std::string& cell = row.cells[c.index];
    if (cell.empty()) fail_at(row.line, c, "empty cell; expected a number in " + c.unit);
    const auto v = csv::parse_number(cell);
    if (!v) fail_at(row.line, c, "'" + cell + "' is not a number; expected a finite number in " + c.unit);
    const bool converted = c.factor.multiply != 1.0 || c.factor.divide != 1.0;
    const double si = converted ? tidy(c.factor.to_si(*v)) : *v;
    if (!std::isfinite(si)) fail_at(row.line, c, "'" + cell + "' " + c.unit + " is beyond the range of a number in " + c.canonical);
    return si;
  }

  void read_row(const csv::Row& row) {
    const std::size_t n = columns_.size();
    if (row.cells.size() < n)
      fail_at(row.line, columns_[row.cells.size()],
              "missing cell: the row ends after " + std::to_string(row.cells.size()) + " cells, the header (line " +
                  std::to_string(table_.header->line) + ") has " + std::to_string(n));
    if (row.cells.size() > n)
      throw InputError({{file_, "line " + std::to_string(row.line) + ", column " + std::to_string(n + 1),
                         "the row has " + std::to_string(row.cells.size()) + " cells, the header (line " +
                             std::to_string(table_.header->line) + ") has " + std::to_string(n) +
                             " (cells are separated by ',' and decimals written with '.')"}});
    std::map<std::string, double> covariates;
    const Column* axis = nullptr;
    double x = 0;
    for (const auto& c : columns_) {
      if (c.target.role == Role::covariate) covariates[c.target.name] = number(row, c);
      if (c.target.role == Role::axis && !row.cells[c.index].empty()) {
        axis = &c;
        x = number(row, c);
      }
    }
    bool any = false;
    for (const auto& c : columns_) {
      if (c.target.role != Role::value) continue;
      const Column& s = columns_[c.partner];
      const bool has_value = !row.cells[c.index].empty(), has_sigma = !row.cells[s.index].empty();
      if (!has_value && !has_sigma) continue;  // this observable was not measured in this test
      if (!has_value) fail_at(row.line, c, "empty beside its σ in column " + std::to_string(s.index + 1) + "; leave both empty for a test without " + c.target.name);
      if (!has_sigma) fail_at(row.line, s, "empty beside its value in column " + std::to_string(c.index + 1) + "; every value needs σ > 0");
      const double value = number(row, c), sigma = number(row, s);
      if (!(sigma > 0)) fail_at(row.line, s, "σ is " + row.cells[s.index] + "; expected σ > 0");
      any = true;
      used_names_.insert(c.target.name);
      if (axis) add_to_series(row, *axis, x, c.target.name, covariates, value, sigma);
      else add_scalar(c.target.name, covariates, value, sigma);
    }
    if (!any) fail_line(row.line, "no observable value in this row; give at least one value with its σ, or delete the row");
    for (const auto& [k, v] : covariates) used_names_.insert(k);
  }

  void add_scalar(const std::string& observable, const std::map<std::string, double>& covariates, double value, double sigma) {
    nlohmann::json p = {{"observable", observable}, {"value", value}, {"sigma", sigma}};
    if (!covariates.empty()) p["covariates"] = covariates;
    points_.push_back(p);
  }

  void add_to_series(const csv::Row& row, const Column& axis, double x, const std::string& observable,
                     const std::map<std::string, double>& covariates, double value, double sigma) {
    used_names_.insert(axis.target.name);
    const std::string key = observable + nlohmann::json(covariates).dump();
    auto it = series_.find(key);
    if (it == series_.end()) {
      nlohmann::json p = {{"observable", observable},
                          {"series", {{"axis", axis.target.name}, {"x", nlohmann::json::array()}, {"values", nlohmann::json::array()}, {"sigma", nlohmann::json::array()}}}};
      if (!covariates.empty()) p["covariates"] = covariates;
      points_.push_back(p);
      it = series_.emplace(key, SeriesEnd{points_.size() - 1, 0, "", 0}).first;
    } else if (!(x > it->second.x)) {
      fail_at(row.line, axis, row.cells[axis.index] + " is not above " + it->second.cell + ", the previous " + axis.target.name +
                                  " of this " + observable + " curve (line " + std::to_string(it->second.line) +
                                  "); a curve's rows run in increasing " + axis.target.name);
    }
    auto& s = points_[it->second.point]["series"];
    s["x"].push_back(x);
    s["values"].push_back(value);
    s["sigma"].push_back(sigma);
    it->second.x = x;
    it->second.cell = row.cells[axis.index];
    it->second.line = row.line;
  }

  nlohmann::json document(const std::string& text) const {
    nlohmann::json units = nlohmann::json::object(), csv_columns = nlohmann::json::object();
    for (const auto& c : columns_) {
      if (c.target.role == Role::ignored) continue;
      csv_columns[target_key(c.target)] = {{"header", c.header}, {"unit", c.unit}};
      if (c.target.role != Role::sigma && used_names_.count(c.target.name)) units[c.target.name] = c.canonical;
    }
    nlohmann::json provenance = {{"type", "measured"},
                                 {"source", o_.source},
                                 {"imported_from", file_},
                                 {"csv_sha256", sha256_hex(text)},
                                 {"csv_columns", csv_columns}};
    if (!o_.command.empty()) provenance["command"] = o_.command;
    if (!table_.comments.empty()) provenance["csv_notes"] = table_.comments;
    nlohmann::json doc = {{"kind", o_.kind},
                          {"name", o_.name.empty() ? std::filesystem::path(file_).stem().string() : o_.name},
                          {"provenance", provenance},
                          {"units", units},
                          {"points", points_}};
    if (!o_.description.empty()) doc["description"] = o_.description;
    // What the importer writes must load; a fault here is the importer's, named by the file it read.
    throw_if_faults(validate_dataset(doc, file_));
    return doc;
  }
};

}  // namespace

nlohmann::json import_csv(const std::string& text, const std::string& file, const CsvImportOptions& options) {
  return Importer(file, options).run(text);
}

nlohmann::json import_csv_file(const std::string& path, const CsvImportOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError({{path, "", "cannot be read; expected a CSV file"}});
  std::ostringstream s;
  s << in.rdbuf();
  return import_csv(s.str(), path, options);
}

std::map<std::string, std::string> parse_assignments(const std::vector<std::string>& items, const std::string& flag) {
  std::map<std::string, std::string> out;
  for (const auto& item : items) {
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size())
      throw InputError({{flag, item, "expected NAME=VALUE, e.g. " + flag + " draft_N=" + (flag == "--unit" ? "kN" : "Fx")}});
    if (!out.emplace(item.substr(0, eq), item.substr(eq + 1)).second)
      throw InputError({{flag, item, "'" + item.substr(0, eq) + "' is given twice"}});
  }
  return out;
}

}  // namespace tilth::calibration
