#pragma once
// Reports a person reads: DIR/report.md and a self-contained DIR/report.html (plots embedded as
// base64 SVG data URIs), drawn by gnuplot (svg terminal). The .md links the same plots from
// DIR/plots/<name>.svg; DIR/plots/<name>.gp keeps each gnuplot script (re-render or restyle).
// Without gnuplot the report still comes out with every table and says which plots are missing
// and why.
//
// Input: one JSON object, rendered robustly (absent or null blocks are skipped):
//  - the fit.json layout of fit/fit_result.hpp (parameters, free_parameters, covariance,
//    correlation, identifiability, points, chi2, dof, p_value, objective, simulations, requests,
//    failed_simulations, wall_s, history, stages), or its short report.json summary;
//  - "sensitivity": sensitivity_to_json() output; rendered: "morris" {parameters, mu_star, mu,
//    sigma} as bars and a table, "elasticities" {parameters, values [[point][param]]} as a table
//    and heat map (also accepted at top level as "morris" / "elasticities");
//  - "diagnosis": {"candidates": [{effect, status, rank, LM, p_value, predicted_drop, ...}],
//    "generic": [...]} — each array of objects becomes a table of its scalar fields;
//  - "before_after": {"effect": "damping_line", "predicted_drop": x, "actual_drop": y,
//    "labels": ["before", "after"] (optional), "before": <fit.json object>, "after": <fit.json
//    object>} → summary and parameter tables side by side, measured vs both models per
//    experiment, residuals before and after side by side.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace tilth::calibration {

struct ReportOptions {
  std::string gnuplot = "gnuplot";  // program name (searched in PATH) or path; "" = no plots
  std::string title;                // default "Calibration report: <job_name>"
};

struct ReportFiles {
  std::string markdown, html;       // paths written
  std::vector<std::string> plots;   // SVG files drawn
  std::string plots_missing;        // why plots are absent or incomplete ("" = all drawn)
};

// Writes DIR/report.md, DIR/report.html and DIR/plots/. Throws std::runtime_error naming the
// path if DIR cannot be written.
ReportFiles write_reports(const std::string& dir, const nlohmann::json& report, const ReportOptions& options = {});

// Reads DIR/fit.json (else DIR/report.json) and merges DIR/sensitivity.json, DIR/diagnosis.json
// and DIR/before_after.json when present, then write_reports(DIR, ...). Throws naming the file
// when none of them can be read.
ReportFiles write_reports_from_directory(const std::string& dir, const ReportOptions& options = {});

}  // namespace tilth::calibration
