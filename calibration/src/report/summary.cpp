#include "summary.hpp"

#include <cmath>

#include "gnuplot.hpp"
#include "json_view.hpp"

namespace tilth::calibration::report {

namespace {
// The exact value for a data-* attribute ("" when undefined), so a program reads what fit.json holds.
std::string exact(double v) { return std::isfinite(v) ? gp_num(v) : ""; }

std::string code(const std::string& name) { return "`" + name + "`"; }
}  // namespace

Fact verdict_fact(const nlohmann::json& fit, const std::string& key, const std::string& label) {
  const double p = number(fit, "p_value"), chi2 = number(fit, "chi2");
  const std::string dof = text(fit, "dof", "?");
  Fact f{key, label, "", {{"p-value", exact(p)}, {"chi2", exact(chi2)}, {"dof", text(fit, "dof")}}};
  const std::string stat = "χ² = " + show(chi2) + " on " + dof + " degrees of freedom, " + show_p(p);
  if (!std::isfinite(p)) {
    f.text = "**not judged**: the fit has no χ² p-value (" + stat + ")";
    f.data.push_back({"acceptable", "unknown"});
  } else if (p >= kAcceptableP) {
    f.text = "**fit acceptable**: " + stat + " (at least " + show(kAcceptableP, "%g") + "): the misfit is within the data's noise";
    f.data.push_back({"acceptable", "yes"});
  } else {
    f.text = "**fit not acceptable**: " + stat + " (below " + show(kAcceptableP, "%g") +
             "): the model misses the data by more than their stated noise";
    f.data.push_back({"acceptable", "no"});
  }
  return f;
}

Fact parameter_fact(const nlohmann::json& p, const std::string& key_prefix, const std::string& label_prefix) {
  const std::string name = text(p, "name");
  const double value = number(p, "value");
  const auto interval = numbers(field(p, "interval"));
  const double lo = interval.size() == 2 ? interval[0] : std::nan(""), hi = interval.size() == 2 ? interval[1] : std::nan("");
  const std::string unit = text(p, "unit");
  std::string t = show(value, "%.4g") + (unit.empty() || unit == "-" ? "" : " " + unit);
  t += std::isfinite(lo) && std::isfinite(hi) ? ", 95% interval [" + show(lo, "%.4g") + ", " + show(hi, "%.4g") + "]"
                                              : ", no interval";
  if (!flag(p, "identified", true) || text(p, "status") == "not identified") t += " (not identified)";
  if (flag(p, "at_bound")) t += " (at a bound)";
  return {key_prefix + name, label_prefix + code(name), t, {{"value", exact(value)}, {"lo", exact(lo)}, {"hi", exact(hi)}}};
}

std::vector<Fact> fitted_parameter_facts(const nlohmann::json& fit, const std::string& key_prefix,
                                         const std::string& label_prefix) {
  std::vector<Fact> out;
  for (const auto& p : field(fit, "parameters")) {
    const std::string status = text(p, "status");
    const bool fitted = field(p, "free").is_boolean() ? flag(p, "free") : (status == "fitted" || status == "not identified");
    if (fitted) out.push_back(parameter_fact(p, key_prefix, label_prefix));
  }
  return out;
}

bool candidate_significant(const nlohmann::json& c, double alpha) {
  if (field(c, "significant").is_boolean()) return flag(c, "significant");
  const double p = number(c, "p_value"), pb = number(c, "p_bonferroni");
  return (std::isfinite(pb) ? pb : p) < alpha;
}

double diagnosis_alpha(const nlohmann::json& diagnosis) {
  const double alpha = number(field(diagnosis, "rules"), "alpha");
  return std::isfinite(alpha) ? alpha : kAcceptableP;
}

bool diagnosis_fact(const nlohmann::json& diagnosis, Fact& out) {
  if (!diagnosis.is_object()) return false;
  const double alpha = diagnosis_alpha(diagnosis);
  const nlohmann::json* first = nullptr;
  for (const auto& c : field(diagnosis, "candidates"))
    if (number(c, "rank") == 1) first = &c;
  out = {"diagnosis", "missing effect", "", {}};
  if (!first) {
    out.text = "the diagnosis ranked no candidate effect";
    return true;
  }
  const double p = number(*first, "p_value"), pb = number(*first, "p_bonferroni");
  const bool significant = candidate_significant(*first, alpha);
  const std::string effect = text(*first, "effect");
  std::string ps = show_p(p);
  if (std::isfinite(pb)) ps += ", Bonferroni " + show_p(pb);
  out.text = code(effect) + " ranked first: " +
             (significant ? "**significant** (" + ps + ", below " + show(alpha, "%g") + ")"
                          : "**not significant** (" + ps + "): the data show no missing effect above their noise");
  const double drop = number(*first, "predicted_drop");
  if (significant && std::isfinite(drop)) out.text += "; adding it should lower χ² by about " + show(drop, "%.3g");
  out.data = {{"effect", effect}, {"p-value", exact(p)}, {"significant", significant ? "yes" : "no"}};
  return true;
}

double rms_whitened_residual(const nlohmann::json& fit) {
  if (field(fit, "rms_whitened_residual").is_number()) return number(fit, "rms_whitened_residual");
  double ss = 0;
  int n = 0;
  for (const auto& p : field(fit, "points")) {
    const double r = number(p, "residual");
    if (!std::isfinite(r)) continue;
    ss += r * r;
    ++n;
  }
  return n > 0 ? std::sqrt(ss / n) : std::nan("");
}

Fact error_fact(double before, double after, const std::string& after_label) {
  const std::string unit = " (1 = the data's noise)";
  if (!std::isfinite(before))
    return {"error", "RMS whitened residual", show(after, "%.3g") + unit, {{"value", exact(after)}}};
  return {"error", "RMS whitened residual",
          show(before, "%.3g") + " before → " + show(after, "%.3g") + " " + after_label + unit,
          {{"before", exact(before)}, {"after", exact(after)}}};
}

std::vector<Fact> fit_report_summary(const nlohmann::json& report) {
  std::vector<Fact> facts;
  const std::string job = text(report, "job_name");
  if (!job.empty()) facts.push_back({"job", "job", code(job), {{"value", job}}});
  if (field(report, "p_value").is_number() || field(report, "chi2").is_number())
    facts.push_back(verdict_fact(report, "verdict", "verdict"));
  Fact d;
  if (diagnosis_fact(field(report, "diagnosis"), d)) facts.push_back(d);

  const auto& ba = field(report, "before_after");
  const auto& after = field(ba, "after");
  const auto labels = strings(field(ba, "labels"));
  const std::string effect = text(ba, "effect");
  const std::string after_label = labels.size() == 2 ? labels[1] : "with " + effect;
  if (after.is_object()) facts.push_back(verdict_fact(after, "verdict-after", "verdict " + after_label));

  const double now = rms_whitened_residual(report);
  if (after.is_object()) {
    const auto& before = field(ba, "before");
    const double b = std::isfinite(number(field(ba, "error_before"), "rms_whitened_residual"))
                         ? number(field(ba, "error_before"), "rms_whitened_residual")
                         : rms_whitened_residual(before.is_object() ? before : report);
    const double a = std::isfinite(number(field(ba, "error_after"), "rms_whitened_residual"))
                         ? number(field(ba, "error_after"), "rms_whitened_residual")
                         : rms_whitened_residual(after);
    facts.push_back(error_fact(b, a, after_label));
  } else if (std::isfinite(now)) {
    facts.push_back(error_fact(std::nan(""), now, ""));
  }
  const std::string before_label = after.is_object() ? (labels.size() == 2 ? labels[0] : "before") + ": " : "";
  for (auto& f : fitted_parameter_facts(report, "param-", before_label)) facts.push_back(std::move(f));
  if (after.is_object())
    for (auto& f : fitted_parameter_facts(after, "after-param-", after_label + ": ")) facts.push_back(std::move(f));
  return facts;
}

}  // namespace tilth::calibration::report
