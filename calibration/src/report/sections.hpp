#pragma once
// The sections of a report, each appending blocks (and plots) to a Document.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "document.hpp"
#include "gnuplot.hpp"

namespace tilth::calibration::report {

struct Context {
  Document& doc;
  const Gnuplot& gnuplot;
  std::string prefix;  // plot-name prefix, distinct per section instance (e.g. "after_")
};

void summary_section(Context& c, const nlohmann::json& fit);
void parameter_section(Context& c, const nlohmann::json& fit);
void identifiability_section(Context& c, const nlohmann::json& fit);
void correlation_section(Context& c, const nlohmann::json& fit);
void data_section(Context& c, const nlohmann::json& fit);
void residual_section(Context& c, const nlohmann::json& fit);
void history_section(Context& c, const nlohmann::json& fit);
void stage_section(Context& c, const nlohmann::json& fit);
void sensitivity_section(Context& c, const nlohmann::json& report);
void diagnosis_section(Context& c, const nlohmann::json& diagnosis);
void before_after_section(Context& c, const nlohmann::json& before_after);
void failure_section(Context& c, const nlohmann::json& fit);
void emulator_section(Context& c, const nlohmann::json& fit);
void closing_note(Context& c, const nlohmann::json& fit);

// Points grouped by (dataset, observable), in data order; helpers shared by sections.
struct PointGroup {
  std::string dataset, observable;
  std::vector<const nlohmann::json*> points;
  std::string axis;  // covariate used as x ("" = point index)
};
std::vector<PointGroup> group_points(const nlohmann::json& points);
std::string safe_name(const std::string& s);  // for plot file names

}  // namespace tilth::calibration::report
