// Sections from optional blocks: sensitivity, before/after an added effect.
#include <algorithm>
#include <cmath>
#include <set>

#include "data_plot.hpp"
#include "json_view.hpp"
#include "sections.hpp"

namespace tilth::calibration::report {

void sensitivity_section(Context& c, const nlohmann::json& report) {
  const auto& block = field(report, "sensitivity");
  const auto& morris = field(block, "morris").is_object() ? field(block, "morris") : field(report, "morris");
  const auto& elast = field(block, "elasticities").is_object() ? field(block, "elasticities") : field(report, "elasticities");
  if (!morris.is_object() && !elast.is_object()) return;
  c.doc.heading(2, "Sensitivity");
  if (morris.is_object()) {
    const auto names = strings(field(morris, "parameters"));
    const auto mu_star = numbers(field(morris, "mu_star")), mu = numbers(field(morris, "mu")), sigma = numbers(field(morris, "sigma"));
    std::vector<std::vector<std::string>> rows, data;
    for (std::size_t i = 0; i < names.size(); ++i) {
      const double ms = i < mu_star.size() ? mu_star[i] : std::nan("");
      rows.push_back({names[i], show(ms), show(i < mu.size() ? mu[i] : std::nan("")), show(i < sigma.size() ? sigma[i] : std::nan(""))});
      data.push_back({std::to_string(i), std::isfinite(ms) ? gp_num(ms) : "0",
                      gp_num(i < sigma.size() && std::isfinite(sigma[i]) ? sigma[i] : 0.0)});
    }
    c.doc.paragraph("Morris screening (" + text(morris, "trajectories", "?") + " trajectories, " + text(morris, "levels", "?") +
                    " levels): elementary effects on the predictions in units of σ per unit-box step.");
    c.doc.table({"parameter", "μ*", "μ", "σ"}, rows);
    if (!names.empty()) {
      std::string body = gp_datablock("M", data);
      body += "set xtics " + gp_tics(names) + "\nset xrange [-0.6:" + std::to_string(names.size()) + "-0.4]\n";
      body += "set yrange [0:*]\nset ylabel 'μ* [σ per unit step]'\nset style fill solid 0.6\nset boxwidth 0.6\nset grid y\n";
      body += "plot $M using 1:2 with boxes lc rgb '#4393c3' title 'μ*', $M using 1:3 with points pt 7 lc rgb '#b2182b' title 'σ'\n";
      c.doc.plots({c.gnuplot.draw(c.prefix + "morris", "Morris screening", body)});
    }
  }
  if (elast.is_object()) {
    const auto names = strings(field(elast, "parameters"));
    const auto& values = field(elast, "values");
    const auto labels = strings(field(elast, "labels"));
    if (!names.empty() && values.is_array() && !values.empty()) {
      std::vector<std::vector<std::string>> rows, data;
      double extent = 0;
      for (std::size_t i = 0; i < values.size(); ++i) {
        const auto v = numbers(values[i]);
        std::vector<std::string> row = {i < labels.size() ? labels[i] : "point " + std::to_string(i)};
        std::vector<std::string> drow;
        for (std::size_t j = 0; j < names.size(); ++j) {
          const double e = j < v.size() ? v[j] : std::nan("");
          row.push_back(show(e, "%.3g"));
          drow.push_back(std::isfinite(e) ? gp_num(e) : "NaN");
          if (std::isfinite(e)) extent = std::max(extent, std::abs(e));
        }
        rows.push_back(row);
        data.push_back(drow);
      }
      std::vector<std::string> header = {"point"};
      header.insert(header.end(), names.begin(), names.end());
      c.doc.paragraph("Local elasticities (θ/f) ∂f/∂θ at the fitted point: the % change of each prediction per % change of a parameter.");
      c.doc.table(header, rows);
      if (extent > 0 && values.size() <= 200) {
        std::string body = gp_datablock("E", data);
        body += "set palette defined (-1 '#2166ac', 0 '#f7f7f7', 1 '#b2182b')\nset cbrange [" + gp_num(-extent) + ":" + gp_num(extent) + "]\n";
        body += "set xtics " + gp_tics(names) + "\nset ylabel 'data point'\nset yrange [-0.5:" + std::to_string(values.size()) +
                "-0.5] reverse\nset xrange [-0.5:" + std::to_string(names.size()) + "-0.5]\n";
        body += "plot $E matrix with image notitle\n";
        c.doc.plots({c.gnuplot.draw(c.prefix + "elasticities", "Local elasticities", body, 560,
                                    std::min(900, 200 + 12 * static_cast<int>(values.size())))});
      }
    }
  }
}

void before_after_section(Context& c, const nlohmann::json& ba) {
  if (!ba.is_object()) return;
  const auto& before = field(ba, "before");
  const auto& after = field(ba, "after");
  if (!before.is_object() || !after.is_object()) return;
  const auto labels = strings(field(ba, "labels"));
  const std::string lb = labels.size() == 2 ? labels[0] : "before", la = labels.size() == 2 ? labels[1] : "after";
  const std::string effect = text(ba, "effect");
  c.doc.heading(2, "Before and after" + (effect.empty() ? std::string() : " adding " + effect));

  std::vector<std::vector<std::string>> rows;
  auto row = [&](const std::string& what, const std::string& b, const std::string& a) {
    if (b != "—" || a != "—") rows.push_back({what, b, a});
  };
  row("χ²", show(number(before, "chi2")), show(number(after, "chi2")));
  row("degrees of freedom", text(before, "dof", "—"), text(after, "dof", "—"));
  row("p-value", show_p_value(number(before, "p_value")), show_p_value(number(after, "p_value")));
  row("objective Φ", show(number(before, "objective")), show(number(after, "objective")));
  row("simulations", text(before, "simulations", "—"), text(after, "simulations", "—"));
  c.doc.table({"", lb, la}, rows);
  const double predicted = number(ba, "predicted_drop"), actual = number(ba, "actual_drop");
  if (std::isfinite(predicted) || std::isfinite(actual))
    c.doc.paragraph("Drop in the weighted sum of squares: predicted " + show(predicted) + " by the score test" +
                    (std::isfinite(number(ba, "predicted_drop_secant"))
                         ? ", " + show(number(ba, "predicted_drop_secant")) +
                               " by its secant through the run at the one-step start"
                         : std::string()) +
                    ", actual " + show(actual) + " after the refit.");

  // Parameters side by side (union of names, in first-seen order).
  std::vector<std::string> names;
  std::set<std::string> seen;
  for (const auto* side : {&before, &after})
    for (const auto& p : field(*side, "parameters"))
      if (seen.insert(text(p, "name")).second) names.push_back(text(p, "name"));
  auto find = [](const nlohmann::json& side, const std::string& name) -> const nlohmann::json& {
    static const nlohmann::json none;
    for (const auto& p : field(side, "parameters"))
      if (text(p, "name") == name) return p;
    return none;
  };
  std::vector<std::vector<std::string>> prows;
  for (const auto& n : names) {
    const auto& pb = find(before, n);
    const auto& pa = find(after, n);
    prows.push_back({n, text(pa.is_object() ? pa : pb, "unit"), pb.is_object() ? show(number(pb, "value"), "%.6g") : "absent",
                     pb.is_object() ? show(number(pb, "se")) : "", pa.is_object() ? show(number(pa, "value"), "%.6g") : "absent",
                     pa.is_object() ? show(number(pa, "se")) : ""});
  }
  if (!prows.empty()) c.doc.table({"parameter", "unit", lb, lb + " se", la, la + " se"}, prows);

  // Measured with both models per data set, their residuals below.
  const auto gb = group_points(field(before, "points"));
  const auto ga = group_points(field(after, "points"));
  std::vector<Plot> plots;
  for (std::size_t gi = 0; gi < ga.size(); ++gi) {
    const auto& g = ga[gi];
    std::vector<const nlohmann::json*> other(g.points.size(), nullptr);
    for (const auto& h : gb)
      if (h.dataset == g.dataset && h.observable == g.observable)
        for (std::size_t k = 0; k < g.points.size() && k < h.points.size(); ++k) other[k] = h.points[k];
    const std::string body = data_model_residual_body(g, {{lb, other, "#878787", 2}, {la, g.points, "#d6604d", 1}});
    if (body.empty()) continue;
    plots.push_back(c.gnuplot.draw(c.prefix + "before_after_" + std::to_string(gi) + "_" + safe_name(g.dataset),
                                   g.dataset + ": " + g.observable + " (" + lb + " vs " + la + ")", body, kDataPlotWidth,
                                   kDataPlotHeight));
  }
  c.doc.plots(plots);

  std::vector<Plot> side_by_side;
  for (const auto& [side, label] : {std::pair{&before, lb}, std::pair{&after, la}}) {
    std::vector<std::vector<std::string>> data;
    int k = 0;
    for (const auto& p : field(*side, "points")) {
      const double r = number(p, "residual");
      if (std::isfinite(r)) data.push_back({std::to_string(k), gp_num(r)});
      ++k;
    }
    if (data.empty()) continue;
    std::string body = gp_datablock("R", data);
    body += "set xlabel 'data point'\nset ylabel 'residual [σ]'\nset grid\nset yrange [*<-2.5:2.5<*]\n"
            "set offsets graph 0.04, graph 0.04, 0, 0\n"
            "set arrow from graph 0, first 2 to graph 1, first 2 nohead dt 2\n"
            "set arrow from graph 0, first -2 to graph 1, first -2 nohead dt 2\n"
            "plot $R using 1:2:(1) with yerrorbars pt 7 notitle\n";
    side_by_side.push_back(c.gnuplot.draw(c.prefix + "residuals_" + safe_name(label), "Residuals, " + label, body, 520, 360));
  }
  c.doc.plots(side_by_side);
}

}  // namespace tilth::calibration::report
