#include "data_plot.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "gnuplot.hpp"
#include "json_view.hpp"

namespace tilth::calibration::report {

namespace {
// More series than this and the legend and colours stop helping: one series, model as points.
constexpr std::size_t kMaxSeries = 6;
const char* const kPalette[kMaxSeries] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};

using Rows = std::vector<std::vector<std::string>>;

void sort_by_x(Rows& rows) {
  std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return std::stod(a[0]) < std::stod(b[0]); });
}

// The series a point belongs to: its numeric covariates other than the axis, as values (for order)
// and as a label ("depth_m = 0.1").
std::pair<std::vector<double>, std::string> series_of(const nlohmann::json& p, const std::string& axis) {
  std::vector<double> values;
  std::string label;
  for (const auto& [name, v] : field(p, "covariates").items()) {
    if (name == axis || !v.is_number()) continue;
    values.push_back(v.get<double>());
    label += (label.empty() ? "" : ", ") + name + " = " + show(v.get<double>());
  }
  return {values, label};
}
}  // namespace

std::string data_model_residual_body(const PointGroup& g, const std::vector<ModelSeries>& models) {
  struct Row {
    double x;
    std::size_t k;  // index in g.points
  };
  std::vector<Row> rows;
  std::map<std::vector<double>, std::pair<std::string, std::vector<std::size_t>>> by_series;
  for (std::size_t k = 0; k < g.points.size(); ++k) {
    const auto& p = *g.points[k];
    const double x = g.axis.empty() ? static_cast<double>(k) : number(field(p, "covariates"), g.axis.c_str());
    if (!std::isfinite(x) || !std::isfinite(number(p, "measured"))) continue;
    auto [values, label] = series_of(p, g.axis);
    auto& s = by_series[values];
    s.first = label;
    s.second.push_back(rows.size());
    rows.push_back({x, k});
  }
  if (rows.empty()) return "";
  std::vector<std::pair<std::string, std::vector<std::size_t>>> series;
  if (by_series.size() > kMaxSeries || by_series.size() == 1) {
    std::vector<std::size_t> all(rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) all[i] = i;
    series.push_back({"", all});
  } else {
    for (auto& [values, s] : by_series) series.push_back(s);
  }
  const bool lines = by_series.size() <= kMaxSeries;
  const bool coloured = series.size() > 1;

  double lo = rows.front().x, hi = lo;
  for (const auto& r : rows) lo = std::min(lo, r.x), hi = std::max(hi, r.x);
  const double pad = hi > lo ? 0.04 * (hi - lo) : 0.5;

  std::string body, top = "plot ", bottom = "plot ";
  auto add = [](std::string& plot, const std::string& item) {
    plot += (plot == "plot " ? "" : ", ") + item;
  };
  for (std::size_t s = 0; s < series.size(); ++s) {
    const std::string colour = coloured ? kPalette[s] : "#000000";
    Rows measured;
    for (std::size_t i : series[s].second) {
      const auto& p = *g.points[rows[i].k];
      const double sigma = number(p, "sigma");
      measured.push_back({gp_num(rows[i].x), gp_num(number(p, "measured")), std::isfinite(sigma) ? gp_num(sigma) : "0"});
    }
    sort_by_x(measured);
    const std::string m = "M" + std::to_string(s);
    body += gp_datablock(m, measured);
    add(top, "$" + m + " using 1:2:3 with yerrorbars pt 7 ps 0.8 lc rgb '" + colour + "' title " +
                 gp_quote(coloured ? series[s].first : "measured ± σ"));
    for (std::size_t mi = 0; mi < models.size(); ++mi) {
      Rows fitted, residuals;
      for (std::size_t i : series[s].second) {
        const std::size_t k = rows[i].k;
        const nlohmann::json* q = k < models[mi].points.size() ? models[mi].points[k] : nullptr;
        if (!q) continue;
        const double f = number(*q, "prediction"), fse = number(*q, "prediction_se"), r = number(*q, "residual");
        if (std::isfinite(f)) fitted.push_back({gp_num(rows[i].x), gp_num(f), gp_num(std::isfinite(fse) ? fse : 0.0)});
        if (std::isfinite(r)) residuals.push_back({gp_num(rows[i].x), gp_num(r)});
      }
      sort_by_x(fitted);
      const std::string tag = std::to_string(mi) + "_" + std::to_string(s);
      const std::string mc = coloured ? colour : models[mi].colour;
      const std::string style = " lc rgb '" + mc + "' dt " + std::to_string(models[mi].dash);
      const std::string title = coloured ? "notitle" : "title " + gp_quote(models[mi].label);
      if (!fitted.empty()) {
        body += gp_datablock("F" + tag, fitted);
        if (lines) add(top, "$F" + tag + " using 1:2 with lines lw 2" + style + " " + title);
        // The prediction's own error (a mean over specimens) where there is one model to show.
        if (models.size() == 1)
          add(top, "$F" + tag + " using 1:2:3 with yerrorbars pt 6 ps 0.6" + style + (lines ? " notitle" : " " + title));
        else if (!lines)
          add(top, "$F" + tag + " using 1:2 with points pt 6" + style + " " + title);
      }
      if (!residuals.empty()) {
        body += gp_datablock("R" + tag, residuals);
        // Filled marks for the last model (the one the report is about), open ones before it.
        add(bottom, "$R" + tag + " using 1:2 with points pt " + (mi + 1 == models.size() ? "7" : "6") + " ps 0.8" + style +
                        " notitle");
      }
    }
  }
  if (coloured)  // the models' line styles, once each, in black
    for (const auto& m : models)
      add(top, "NaN with lines lw 2 lc rgb '#000000' dt " + std::to_string(m.dash) + " title " + gp_quote(m.label));
  if (bottom == "plot ") bottom += "NaN notitle";

  const std::string xlabel = gp_quote(g.axis.empty() ? "point" : g.axis);
  body += "set multiplot\nset lmargin at screen 0.13\nset rmargin at screen 0.97\n";
  body += "set xrange [" + gp_num(lo - pad) + ":" + gp_num(hi + pad) + "]\nset grid\n";
  body += "set tmargin at screen 0.92\nset bmargin at screen 0.40\nset format x ''\nunset xlabel\n";
  body += "set ylabel " + gp_quote(g.observable) + "\nset key top left opaque font ',9'\n";
  body += top + "\n";
  body += "unset title\nset tmargin at screen 0.35\nset bmargin at screen 0.10\nset format x '%g'\nset xlabel " + xlabel +
          "\nset ylabel 'residual [σ]'\nset yrange [*<-2.5:2.5<*]\nunset key\n"
          "set arrow from graph 0, first 2 to graph 1, first 2 nohead dt 2 lc rgb '#888888'\n"
          "set arrow from graph 0, first -2 to graph 1, first -2 nohead dt 2 lc rgb '#888888'\n"
          "set arrow from graph 0, first 0 to graph 1, first 0 nohead lc rgb '#888888'\n";
  body += bottom + "\nunset multiplot\n";
  return body;
}

}  // namespace tilth::calibration::report
