#pragma once
// The plot every data set gets: measured ± σ and the model's prediction against the data set's
// main covariate (PointGroup::axis), one series per value of the other covariates (a depth, a
// normal stress), and below it, on the same x axis, the whitened residual with the ±2 lines.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sections.hpp"

namespace tilth::calibration::report {

// One model's points for a group: parallel to PointGroup::points (nullptr where it has none).
struct ModelSeries {
  std::string label;
  std::vector<const nlohmann::json*> points;
  std::string colour;  // used when the group is one series
  int dash = 1;        // gnuplot dash type; 1 = solid
};

// gnuplot commands (after terminal, output and title) for the two-panel plot; "" when the group
// has no point with a finite x and measurement.
std::string data_model_residual_body(const PointGroup& g, const std::vector<ModelSeries>& models);

// Two fit side by side in the page (body 1200 px wide).
constexpr int kDataPlotWidth = 570, kDataPlotHeight = 520;

}  // namespace tilth::calibration::report
