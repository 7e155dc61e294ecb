// Sections rendered from the fit.json layout (or its report.json summary).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <set>

#include "data_plot.hpp"
#include "json_view.hpp"
#include "sections.hpp"

namespace tilth::calibration::report {

std::string safe_name(const std::string& s) {
  std::string out;
  for (char c : s) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-') ? c : '_';
  return out.substr(0, 60);
}

std::vector<PointGroup> group_points(const nlohmann::json& points) {
  std::vector<PointGroup> groups;
  if (!points.is_array()) return groups;
  std::map<std::string, std::size_t> index;
  for (const auto& p : points) {
    const std::string key = text(p, "dataset") + "\x1f" + text(p, "observable");
    auto [it, inserted] = index.emplace(key, groups.size());
    if (inserted) groups.push_back({text(p, "dataset"), text(p, "observable"), {}, ""});
    groups[it->second].points.push_back(&p);
  }
  // x axis: the series axis when given, else the covariate with most distinct values.
  for (auto& g : groups) {
    const std::string series_axis = text(*g.points.front(), "series_axis");
    std::map<std::string, std::set<double>> distinct;
    for (const auto* p : g.points)
      for (const auto& [name, v] : field(*p, "covariates").items())
        if (v.is_number()) distinct[name].insert(v.get<double>());
    if (!series_axis.empty() && distinct.count(series_axis)) {
      g.axis = series_axis;
      continue;
    }
    std::size_t best = 1;
    for (const auto& [name, values] : distinct)
      if (values.size() > best) {
        best = values.size();
        g.axis = name;
      }
  }
  return groups;
}

void summary_section(Context& c, const nlohmann::json& fit) {
  std::vector<std::vector<std::string>> rows;
  auto add = [&](const std::string& what, const std::string& value) {
    if (!value.empty() && value != "—") rows.push_back({what, value});
  };
  add("job", text(fit, "job_name"));
  add("optimiser", text(fit, "optimiser"));
  add("converged", text(fit, "converged"));
  add("optimiser message", text(fit, "message"));
  add("seed", text(fit, "seed"));
  if (field(fit, "loss").is_object()) add("robust loss", text(fit["loss"], "type") + " (scale " + show(number(fit["loss"], "scale")) + ")");
  add("data points", text(fit, "n_points"));
  add("χ²", show(number(fit, "chi2")));
  add("degrees of freedom", text(fit, "dof"));
  add("p-value of χ²", show_p_value(number(fit, "p_value")));
  add("objective Φ", show(number(fit, "objective")));
  add("RMS whitened residual", show(number(fit, "rms_whitened_residual")));
  add("simulations run", text(fit, "simulations"));
  add("requests (incl. cache hits)", text(fit, "requests"));
  add("failed simulations", text(fit, "failed_simulations"));
  add("wall time [s]", show(number(fit, "wall_s")));
  if (rows.empty()) return;
  c.doc.heading(2, "Run");
  c.doc.table({"quantity", "value"}, rows);
}

void parameter_section(Context& c, const nlohmann::json& fit) {
  const auto& params = field(fit, "parameters");
  if (!params.is_array() || params.empty()) return;
  c.doc.heading(2, "Parameters");
  std::vector<std::vector<std::string>> rows;
  struct Bar {
    std::string name;
    double x, lo, hi;
  };
  std::vector<Bar> bars;
  bool relative = false;
  for (const auto& p : params) {
    const double value = number(p, "value"), se = number(p, "se");
    const auto interval = numbers(field(p, "interval"));
    const double lo = interval.size() == 2 ? interval[0] : std::nan(""), hi = interval.size() == 2 ? interval[1] : std::nan("");
    const double lower = number(p, "lower"), upper = number(p, "upper");
    std::string status = text(p, "status");
    if (status.empty()) {
      const std::string tie = text(p, "tie");
      if (!tie.empty()) status = "tied = " + tie;
      else if (flag(p, "fixed")) status = "fixed";
      else if (flag(p, "free")) status = flag(p, "identified", true) ? "fitted" : "not identified";
      else status = "fixed";
      if (flag(p, "at_bound")) status += ", at bound";
    }
    rows.push_back({text(p, "name"), text(p, "unit"), show(value, "%.6g"), show(se),
                    std::isfinite(lo) ? "[" + show(lo) + ", " + show(hi) + "]" : "—",
                    show(number(p, "data_only_half_width")),
                    std::isfinite(lower) ? "[" + show(lower) + ", " + show(upper) + "]" : "—", text(p, "scale", "—"),
                    status});
    // Bars for the fitted ones only: a held value's "interval" is the value itself.
    const bool fitted = field(p, "free").is_boolean() ? flag(p, "free") : (status == "fitted" || status == "not identified");
    if (!fitted || !std::isfinite(value) || !std::isfinite(lo) || !std::isfinite(hi)) continue;
    const bool log_scale = text(p, "scale") == "log" && lower > 0 && upper > 0 && lo > 0;
    if (std::isfinite(lower) && std::isfinite(upper) && upper > lower) {
      auto unit = [&](double v) {
        return log_scale ? (std::log(v) - std::log(lower)) / (std::log(upper) - std::log(lower)) : (v - lower) / (upper - lower);
      };
      bars.push_back({text(p, "name"), unit(value), unit(lo), unit(hi)});
    } else if (value != 0) {
      relative = true;
      bars.push_back({text(p, "name"), 0.0, 100 * (lo / value - 1), 100 * (hi / value - 1)});
    }
  }
  c.doc.table({"parameter", "unit", "value", "std. error", "95% interval", "data-only ± (95%)", "bounds", "scale", "status"}, rows);
  if (bars.empty()) return;
  std::vector<std::vector<std::string>> data;
  std::vector<std::string> names;
  for (std::size_t i = 0; i < bars.size(); ++i) {
    names.push_back(bars[i].name);
    data.push_back({std::to_string(i), gp_num(bars[i].x), gp_num(bars[i].lo), gp_num(bars[i].hi)});
  }
  std::string body = gp_datablock("P", data);
  body += "set ytics " + gp_tics(names) + "\nset yrange [-0.5:" + std::to_string(bars.size()) + "-0.5] reverse\n";
  body += relative ? "set xlabel 'fitted value (0) and 95% interval, relative to the value [%]'\n"
                   : "set xlabel 'fitted value and 95% interval within the bounds (0 = lower, 1 = upper; log where the scale is)'\n"
                     "set xrange [-0.05:1.05]\n";
  body += "set grid x\nplot $P using 2:1:3:4 with xerrorbars pt 7 ps 1.2 notitle\n";
  c.doc.plots({c.gnuplot.draw(c.prefix + "parameter_intervals", "Parameter intervals", body, 640,
                              std::max(220, 60 + 40 * static_cast<int>(bars.size())))});
}

void identifiability_section(Context& c, const nlohmann::json& fit) {
  const auto& id = field(fit, "identifiability");
  const auto& not_identified = field(fit, "not_identified");
  if (!id.is_object() && !(not_identified.is_array() && !not_identified.empty())) return;
  c.doc.heading(2, "Identifiability");
  if (id.is_object()) {
    c.doc.paragraph("Rank of the whitened Jacobian: " + text(id, "rank", "—") + " of " + text(id, "n_free", "—") +
                    " free parameters. Singular values: " + show_scalar(field(id, "singular_values")) + ".");
    std::vector<std::vector<std::string>> rows;
    for (const auto& d : field(id, "null_space")) {
      std::string vec;
      for (const auto& [k, v] : field(d, "log_vector").items()) vec += (vec.empty() ? "" : ", ") + k + ": " + show(number(v), "%.3f");
      rows.push_back({text(d, "combination"), text(d, "description"), vec});
    }
    if (!rows.empty()) c.doc.table({"combination", "reading", "direction in ln θ"}, rows);
    for (const auto& w : field(id, "widened_steps"))
      c.doc.paragraph(text(w, "parameter") + ": its final difference was within the prediction's scatter (signal/noise " +
                      "energy " + show(number(field(w, "signal_to_noise")), "%.3g") + " at step " +
                      show(number(field(w, "step")), "%.3g") + " of the unit box); measured again at " +
                      show(number(field(w, "widened_step")), "%.3g") + " (" +
                      show(number(field(w, "widened_signal_to_noise")), "%.3g") + ").");
  }
  if (not_identified.is_array())
    for (const auto& d : not_identified)
      if (d.is_string()) c.doc.paragraph("Not identified: " + d.get<std::string>());
}

void correlation_section(Context& c, const nlohmann::json& fit) {
  const auto names = strings(field(fit, "free_parameters"));
  const auto& corr = field(fit, "correlation");
  if (names.empty() || !corr.is_array() || corr.size() != names.size()) return;
  c.doc.heading(2, "Correlation matrix");
  std::vector<std::vector<std::string>> rows;
  std::vector<std::vector<std::string>> data;
  std::string labels;
  for (std::size_t i = 0; i < names.size(); ++i) {
    std::vector<std::string> row = {names[i]};
    std::vector<std::string> drow;
    const auto values = numbers(corr[i]);
    for (std::size_t j = 0; j < names.size(); ++j) {
      const double v = j < values.size() ? values[j] : std::nan("");
      row.push_back(show(v, "%.3f"));
      drow.push_back(std::isfinite(v) ? gp_num(v) : "NaN");
      if (std::isfinite(v) && names.size() <= 10)
        labels += "set label " + gp_quote(show(v, "%.2f")) + " at " + std::to_string(j) + "," + std::to_string(i) +
                  " center front\n";
    }
    rows.push_back(row);
    data.push_back(drow);
  }
  std::vector<std::string> header = {""};
  header.insert(header.end(), names.begin(), names.end());
  c.doc.table(header, rows);
  const int n = static_cast<int>(names.size());
  std::string body = gp_datablock("C", data);
  body += "set palette defined (-1 '#2166ac', 0 '#f7f7f7', 1 '#b2182b')\nset cbrange [-1:1]\n";
  body += "set xtics " + gp_tics(names) + "\nset ytics " + gp_tics(names) + "\n";
  body += "set xrange [-0.5:" + std::to_string(n) + "-0.5]\nset yrange [-0.5:" + std::to_string(n) + "-0.5] reverse\n";
  body += "set size ratio -1\n" + labels + "plot $C matrix with image notitle\n";
  c.doc.plots({c.gnuplot.draw(c.prefix + "correlation", "Correlation matrix of the fitted parameters", body, 560, 480)});
}

namespace {
// A failed point's error, or the replicates a point's mean left out (min_replicates).
std::string point_note(const nlohmann::json& p) {
  if (!flag(p, "ok", true)) return "failed: " + text(p, "error");
  std::string note;
  for (const auto& d : field(p, "replicates_dropped"))
    note += (note.empty() ? "mean without " : "; ") + (d.is_string() ? d.get<std::string>() : std::string("?"));
  return note;
}
}  // namespace

void data_section(Context& c, const nlohmann::json& fit) {
  const auto groups = group_points(field(fit, "points"));
  if (groups.empty()) return;
  c.doc.heading(2, "Measured and model");
  c.doc.paragraph("Each data set: measured ± σ and the model against its main covariate, one line per value of "
                  "the others; below, the whitened residual (y − f)/√(σ² + se²), |r| > 2 being unusual if the "
                  "model is right.");
  std::vector<Plot> plots;
  for (std::size_t gi = 0; gi < groups.size(); ++gi) {
    const auto& g = groups[gi];
    const std::string body = data_model_residual_body(g, {{"model ± se", g.points, "#d6604d", 1}});
    if (body.empty()) continue;
    plots.push_back(c.gnuplot.draw(c.prefix + "data_" + std::to_string(gi) + "_" + safe_name(g.dataset),
                                   g.dataset + ": " + g.observable, body, kDataPlotWidth, kDataPlotHeight));
  }
  c.doc.plots(plots);
  std::vector<std::vector<std::string>> rows;
  for (const auto& p : field(fit, "points")) {
    std::string cov;
    for (const auto& [k, v] : field(p, "covariates").items()) cov += (cov.empty() ? "" : ", ") + k + "=" + show_scalar(v);
    rows.push_back({text(p, "dataset"), text(p, "label"), text(p, "observable"), cov, show(number(p, "measured")),
                    show(number(p, "sigma")), show(number(p, "prediction")), show(number(p, "prediction_se")),
                    show(number(p, "residual"), "%.2f"), point_note(p)});
  }
  c.doc.table({"data set", "point", "observable", "covariates", "measured", "σ", "model", "model se", "residual [σ]", "note"},
              rows);
}

void residual_section(Context& c, const nlohmann::json& fit) {
  const auto& points = field(fit, "points");
  if (!points.is_array() || points.empty()) return;
  std::set<std::string> covariates;
  for (const auto& p : points)
    for (const auto& [k, v] : field(p, "covariates").items())
      if (v.is_number()) covariates.insert(k);
  if (covariates.empty()) return;
  c.doc.heading(2, "Residuals against each covariate");
  c.doc.paragraph("Whitened residuals r = (y − f)/√(σ² + se²) with their unit uncertainty; |r| > 2 is unusual "
                  "if the model is right. A trend along a covariate points to a missing effect.");
  std::vector<Plot> plots;
  for (const auto& cov : covariates) {
    std::map<std::string, std::vector<std::vector<std::string>>> by_dataset;
    for (const auto& p : points) {
      const double x = number(field(p, "covariates"), cov.c_str()), r = number(p, "residual");
      if (std::isfinite(x) && std::isfinite(r)) by_dataset[text(p, "dataset")].push_back({gp_num(x), gp_num(r)});
    }
    if (by_dataset.empty()) continue;
    std::string body, plot = "plot ";
    int k = 0;
    for (const auto& [ds, rows] : by_dataset) {
      body += gp_datablock("R" + std::to_string(k), rows);
      plot += (k ? ", " : "") + std::string("$R") + std::to_string(k) + " using 1:2:(1) with yerrorbars pt 7 title " + gp_quote(ds);
      ++k;
    }
    body += "set xlabel " + gp_quote(cov) + "\nset ylabel 'residual [σ]'\nset grid\nset key outside right\n"
            "set offsets graph 0.04, graph 0.04, 0, 0\nset yrange [*<-2.5:2.5<*]\n";
    body += "set arrow from graph 0, first 2 to graph 1, first 2 nohead dt 2\n"
            "set arrow from graph 0, first -2 to graph 1, first -2 nohead dt 2\n"
            "set arrow from graph 0, first 0 to graph 1, first 0 nohead\n";
    plots.push_back(c.gnuplot.draw(c.prefix + "residuals_" + safe_name(cov), "Residuals vs " + cov, body + plot + "\n"));
  }
  c.doc.plots(plots);
}

void history_section(Context& c, const nlohmann::json& fit) {
  const auto& history = field(fit, "history");
  if (!history.is_array() || history.empty()) return;
  std::vector<std::vector<std::string>> data;
  bool positive = true;
  int k = 0;
  for (const auto& h : history) {
    const double e = number(h, "evaluation"), o = number(h, "objective"), b = number(h, "best");
    ++k;
    if (!std::isfinite(o)) continue;
    positive = positive && o > 0 && (!std::isfinite(b) || b > 0);
    data.push_back({gp_num(std::isfinite(e) ? e : k), gp_num(o), std::isfinite(b) ? gp_num(b) : gp_num(o)});
  }
  if (data.empty()) return;
  c.doc.heading(2, "Objective history");
  std::string body = gp_datablock("H", data);
  body += "set xlabel 'evaluation'\nset ylabel 'objective Φ'\nset grid\n";
  if (positive) body += "set logscale y\n";
  body += "plot $H using 1:2 with points pt 7 ps 0.5 lc rgb '#888888' title 'evaluated', "
          "$H using 1:3 with steps lw 2 lc rgb '#2166ac' title 'best so far'\n";
  c.doc.plots({c.gnuplot.draw(c.prefix + "objective_history", "Objective history", body)});
}

void stage_section(Context& c, const nlohmann::json& fit) {
  const auto& stages = field(fit, "stages");
  if (!stages.is_array() || stages.empty()) return;
  c.doc.heading(2, "Stages");
  std::vector<std::vector<std::string>> rows;
  for (const auto& s : stages) {
    std::string values;
    for (const auto& [k, v] : field(s, "values").items()) values += (values.empty() ? "" : ", ") + k + "=" + show_scalar(v);
    rows.push_back({text(s, "name"), text(s, "type"), show_scalar(field(s, "datasets")), show_scalar(field(s, "free")), values,
                    show(number(s, "objective")), text(s, "evaluations")});
    std::vector<std::vector<std::string>> pp;
    for (const auto& q : field(s, "per_point"))
      pp.push_back({text(q, "covariate"), show(number(q, "x")), show(number(q, "value")), show(number(q, "se")),
                    text(q, "used_in_line")});
    if (!pp.empty()) {
      c.doc.paragraph("Stage " + text(s, "name") + ": one-dimensional fit per point, then the line.");
      c.doc.table({"covariate", "x", "value", "se", "used in line"}, pp);
    }
  }
  c.doc.table({"stage", "type", "data sets", "free", "values", "objective", "evaluations"}, rows);
}

// Why simulations failed: fit.json's failure records (one per evaluation and reason), or the
// report.json summary's reasons with their counts. A failed run is penalised, never averaged.
void failure_section(Context& c, const nlohmann::json& fit) {
  const auto& failures = field(fit, "failures");
  const auto& reasons = field(fit, "failure_reasons");
  const bool records = failures.is_array() && !failures.empty();
  if (!records && !(reasons.is_array() && !reasons.empty())) return;
  c.doc.heading(2, "Failed simulations");
  c.doc.paragraph("A point whose simulation failed counts as a penalty in the objective, and its residual is "
                  "left out of the difference quotients; it is never averaged in. " +
                  text(fit, "failed_simulations", "Some") + " simulations failed.");
  if (!records) {
    std::vector<std::vector<std::string>> rows;
    for (const auto& r : reasons) rows.push_back({text(r, "reason"), text(r, "evaluations")});
    c.doc.table({"reason", "evaluations"}, rows);
    return;
  }
  std::vector<std::vector<std::string>> rows;
  for (const auto& f : failures) {
    std::string at;
    for (const auto& [k, v] : field(f, "parameters").items())
      at += (at.empty() ? "" : ", ") + k + " = " + (v.is_number() ? show(v.get<double>()) : "?");
    std::string points;
    for (const auto& p : field(f, "points"))
      points += (points.empty() ? "" : ", ") + (p.is_string() ? p.get<std::string>() : "");
    rows.push_back({text(f, "stage"), text(f, "evaluation"), at, points, text(f, "error")});
  }
  c.doc.table({"stage", "evaluation", "parameters", "points", "error"}, rows);
  const std::string omitted = text(fit, "failures_omitted");
  if (!omitted.empty() && omitted != "0") c.doc.paragraph(omitted + " further failure records are not listed.");
}

void closing_note(Context& c, const nlohmann::json& fit) {
  const std::string sims = text(fit, "simulations");
  if (sims.empty()) return;
  std::string note = "This report rests on " + sims + " simulations";
  const std::string requests = text(fit, "requests");
  if (!requests.empty()) note += " (" + requests + " requests including cache hits)";
  const std::string failed = text(fit, "failed_simulations");
  if (!failed.empty() && failed != "0") note += ", of which " + failed + " failed and were penalised";
  const double wall = number(fit, "wall_s");
  if (std::isfinite(wall)) note += ", in " + show(wall) + " s of wall time";
  c.doc.paragraph(note + ". Every run is recorded in the run store with its request, solver version and outputs.");
}

}  // namespace tilth::calibration::report
