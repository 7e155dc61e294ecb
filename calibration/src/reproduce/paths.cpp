#include "tilth/calibration/reproduce/paths.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "../report/document.hpp"
#include "../report/json_view.hpp"

namespace tilth::calibration {

namespace {

using report::field;
using report::number;
using report::show;

// The last fitted row of each parameter in a report (a parameter fitted in several stages is
// judged by its last); held and tied rows are not fits.
std::vector<nlohmann::json> final_fitted_rows(const nlohmann::json& report) {
  std::vector<nlohmann::json> rows;
  for (const auto& p : field(report, "parameters")) {
    const std::string stage = report::text(p, "stage");
    if (stage == "held" || stage == "tied") continue;
    auto same = std::find_if(rows.begin(), rows.end(), [&](const nlohmann::json& q) { return q["name"] == p["name"]; });
    if (same != rows.end()) *same = p;
    else rows.push_back(p);
  }
  return rows;
}

std::string interval_text(const nlohmann::json& row) {
  const auto& iv = field(row, "interval");
  if (!iv.is_array() || iv.size() != 2) return "—";
  return "[" + show(number(iv[0])) + ", " + show(number(iv[1])) + "]";
}

std::string inside_text(const nlohmann::json& row) {
  const auto& v = field(row, "planted_in_interval");
  return v.is_boolean() ? (v.get<bool>() ? "yes" : "**NO**") : "—";
}

std::string percent(double v) { return std::isfinite(v) ? show(100.0 * v, "%+.1f") + "%" : "—"; }

}  // namespace

std::string emulator_plan_path(const std::string& plan_path) {
  const std::filesystem::path p(plan_path);
  return (p.parent_path() / (p.stem().string() + "_emulator" + p.extension().string())).string();
}

nlohmann::json compare_paths(const std::vector<PathReport>& reports) {
  nlohmann::json out = {{"format", "tilth.reproduction_paths/1"}};
  nlohmann::json paths = nlohmann::json::array(), parameters = nlohmann::json::array(), draft = nlohmann::json::array();
  auto parameter_entry = [&](const nlohmann::json& row) -> nlohmann::json& {
    for (auto& e : parameters)
      if (e["name"] == row["name"]) return e;
    parameters.push_back({{"name", row["name"]},
                          {"planted", field(row, "planted")},
                          {"paper", field(row, "paper")},
                          {"by_path", nlohmann::json::object()}});
    return parameters.back();
  };
  auto draft_entry = [&](const nlohmann::json& d) -> nlohmann::json& {
    for (auto& e : draft)
      if (e["x"] == d["x"]) return e;
    draft.push_back({{"x", field(d, "x")}, {"measured", field(d, "measured")}, {"by_path", nlohmann::json::object()}});
    return draft.back();
  };
  for (const auto& r : reports) {
    int inside = 0, of = 0;
    for (const auto& row : final_fitted_rows(r.report)) {
      const auto& in = field(row, "planted_in_interval");
      if (in.is_boolean()) {
        ++of;
        inside += in.get<bool>() ? 1 : 0;
      }
      parameter_entry(row)["by_path"][r.path] = {{"stage", field(row, "stage")},
                                                 {"value", field(row, "value")},
                                                 {"interval", field(row, "interval")},
                                                 {"planted_in_interval", in},
                                                 {"relative_to_planted", field(row, "relative_to_planted")},
                                                 {"half_width_vs_data_only", field(row, "half_width_vs_data_only")}};
    }
    for (const auto& d : field(r.report, "draft"))
      draft_entry(d)["by_path"][r.path] = {{"error_after", field(d, "error_after")},
                                           {"after_in_noise_units", field(d, "after_in_noise_units")}};
    const auto& ba = field(r.report, "before_after");
    const auto& timing = field(r.report, "timing");
    paths.push_back({{"path", r.path},
                     {"plan", field(r.report, "plan")},
                     {"simulations", field(timing, "simulations")},
                     {"wall_s", field(timing, "wall_s")},
                     {"top", field(field(r.report, "diagnosis"), "top")},
                     {"effect", field(r.report, "effect_added")},
                     {"rms_before", field(ba, "rms_before")},
                     {"rms_after", field(ba, "rms_after")},
                     {"planted_inside", {inside, of}}});
  }
  out["paths"] = paths;
  out["parameters"] = parameters;
  out["draft"] = draft;
  return out;
}

std::string paths_markdown(const nlohmann::json& c) {
  report::Document doc;
  doc.heading(1, "The reproduction on both calibration paths");
  doc.paragraph(
      "`lm`: the finite-difference path (LM and BOBYQA on difference quotients of the simulator). "
      "`emulator`: designs of runs and a Gaussian-process emulator that carries the chaos as its nugget, "
      "with the diagnosis through designs (docs/fitting.md, \"The emulator path\"). Each path's own report: "
      "`OUT/<path>/report.html`.");
  std::vector<std::string> names;
  for (const auto& p : c["paths"]) names.push_back(p["path"].get<std::string>());

  std::vector<std::vector<std::string>> rows;
  for (const auto& p : c["paths"]) {
    const auto& in = p["planted_inside"];
    rows.push_back({p["path"].get<std::string>(), report::text(p, "simulations", "—"), show(number(p, "wall_s"), "%.0f"),
                    report::text(p, "top", "—"), report::text(p, "effect", "—"),
                    show(number(p, "rms_before"), "%.3g") + " → " + show(number(p, "rms_after"), "%.3g"),
                    std::to_string(in[0].get<int>()) + " of " + std::to_string(in[1].get<int>())});
  }
  doc.table({"path", "simulations", "wall [s]", "diagnosis first", "effect added", "RMS whitened residual", "planted inside"}, rows);

  rows.clear();
  std::vector<std::string> header = {"parameter", "planted"};
  for (const auto& n : names) {
    header.push_back(n + ": fitted [95%]");
    header.push_back(n + ": vs planted");
    header.push_back(n + ": inside");
    header.push_back(n + ": half-width / data-only");
  }
  for (const auto& p : c["parameters"]) {
    std::vector<std::string> row = {p["name"].get<std::string>(), show(number(p, "planted"))};
    for (const auto& n : names) {
      const auto& b = field(field(p, "by_path"), n.c_str());
      row.push_back(b.is_null() ? "—" : show(number(b, "value")) + " " + interval_text(b));
      row.push_back(percent(number(b, "relative_to_planted")));
      row.push_back(b.is_null() ? "—" : inside_text(b));
      row.push_back(show(number(b, "half_width_vs_data_only"), "%.2f"));
    }
    rows.push_back(row);
  }
  doc.heading(2, "Fitted values");
  doc.table(header, rows);

  rows.clear();
  header = {"speed", "measured"};
  for (const auto& n : names) {
    header.push_back(n + ": error after");
    header.push_back(n + ": noise units");
  }
  for (const auto& d : c["draft"]) {
    std::vector<std::string> row = {show(number(d, "x"), "%g"), show(number(d, "measured"), "%.1f")};
    for (const auto& n : names) {
      const auto& b = field(field(d, "by_path"), n.c_str());
      row.push_back(percent(number(b, "error_after")));
      row.push_back(show(number(b, "after_in_noise_units"), "%+.2f"));
    }
    rows.push_back(row);
  }
  doc.heading(2, "Draft after the refit");
  doc.table(header, rows);
  return doc.markdown();
}

}  // namespace tilth::calibration
