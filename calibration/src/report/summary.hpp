#pragma once
// The summary a report opens with, one screen: the job, the verdict on the fit by its χ² p-value,
// the diagnosis's first-ranked effect and whether it is significant, the fitted values with their
// 95% intervals, and the error (RMS whitened residual) before and after where there is a before.
// Each line is a Fact whose data-* attributes carry the exact numbers (document.hpp).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "document.hpp"

namespace tilth::calibration::report {

// A fit is acceptable when its χ² p-value is at least this: the misfit is within the stated noise.
constexpr double kAcceptableP = 0.05;

// "acceptable" or "not acceptable" by fit's p_value (fit.json or report.json layout).
Fact verdict_fact(const nlohmann::json& fit, const std::string& key, const std::string& label);
// One parameter (name, unit, value, interval): "value unit, 95% interval [lo, hi]".
Fact parameter_fact(const nlohmann::json& parameter, const std::string& key_prefix, const std::string& label_prefix);
// The fitted (free) parameters of a fit.json or report.json object.
std::vector<Fact> fitted_parameter_facts(const nlohmann::json& fit, const std::string& key_prefix,
                                         const std::string& label_prefix);
// A candidate's significance as the diagnosis decided it (Bonferroni over the candidates); a block
// without the decision is judged on its adjusted p-value, else its p-value, against alpha.
bool candidate_significant(const nlohmann::json& candidate, double alpha);
// The diagnosis's significance level (rules.alpha), kAcceptableP when it does not say.
double diagnosis_alpha(const nlohmann::json& diagnosis);
// The diagnosis's first-ranked candidate and its significance; false when there is no diagnosis.
bool diagnosis_fact(const nlohmann::json& diagnosis, Fact& out);
// RMS of the finite whitened residuals of fit's points (or its report.json rms_whitened_residual).
double rms_whitened_residual(const nlohmann::json& fit);
// The RMS whitened residual before → after, or alone when `before` is not finite.
Fact error_fact(double before, double after, const std::string& after_label);

// The summary of a fit report (fit.json layout with optional diagnosis and before_after blocks).
std::vector<Fact> fit_report_summary(const nlohmann::json& report);

}  // namespace tilth::calibration::report
