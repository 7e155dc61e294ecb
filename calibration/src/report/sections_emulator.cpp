// The emulator path's account in a fit report: what the fit stands on (design, waves, each
// point's emulator and its leave-one-out check, the confirmation run) and its findings.
#include <cmath>

#include "json_view.hpp"
#include "sections.hpp"

namespace tilth::calibration::report {

namespace {

std::string point_values(const nlohmann::json& values) {
  std::string s;
  for (const auto& [k, v] : values.items()) s += (s.empty() ? "" : ", ") + k + " " + show(number(v));
  return s;
}

void one_stage(Context& c, const std::string& stage, const nlohmann::json& e) {
  c.doc.heading(3, "Stage " + stage);
  c.doc.paragraph(text(e, "model") + ". " + text(e, "parameter_sets") + " parameter sets of " + text(e, "runs_per_set") +
                  " runs each (specimens: " + text(e, "specimens") + ", design: " + text(e, "design") + "); " +
                  text(e, "stopped") + ".");
  std::vector<std::vector<std::string>> waves;
  for (const auto& w : field(e, "waves"))
    waves.push_back({text(w, "wave"), text(w, "parameter_sets"), point_values(field(w, "mode")),
                     point_values(field(w, "half_width_95")), show(number(w, "chi2_on_emulator"))});
  c.doc.table({"wave", "parameter sets", "posterior mode", "95% half-width", "χ² on the emulator"}, waves);
  std::vector<std::vector<std::string>> ems;
  for (const auto& m : field(e, "emulators")) {
    const auto& loo = field(m, "loo");
    ems.push_back({text(m, "point"), show(number(m, "nugget_sd")), show(number(m, "signal_sd")), show(number(loo, "rms"), "%.2f"),
                   show(100.0 * number(loo, "fraction_beyond_3"), "%.0f%%"), flag(loo, "passed") ? "passed" : "**failed**"});
  }
  c.doc.paragraph("Each point's emulator: the scatter no run reports (nugget sd), the response's spread (signal sd), and its "
                  "leave-one-out check (each run predicted from the others; standardised errors should look like N(0, 1): "
                  "rms about 1, few beyond 3).");
  c.doc.table({"point", "nugget sd", "signal sd", "LOO rms", "LOO beyond 3", "check"}, ems);
  const auto& conf = field(e, "confirmation");
  std::vector<std::vector<std::string>> rows;
  for (const auto& p : field(conf, "points"))
    rows.push_back({text(p, "point"), show(number(p, "dem")) + " ± " + show(number(p, "dem_se")),
                    show(number(p, "emulator")) + " ± " + show(number(p, "emulator_sd")), show(number(p, "z"), "%.2f")});
  c.doc.paragraph("Confirmation: the simulator at the fitted point (" + text(conf, "sets") +
                  " prediction sets on specimens of their own) beside the emulator's prediction there: χ² " +
                  show(number(conf, "chi2")) + ", " + show_p(number(conf, "p_value")) + ", " +
                  (flag(conf, "agrees") ? "agrees" : "**disagrees**") + ".");
  c.doc.table({"point", "simulator", "emulator", "z"}, rows);
}

}  // namespace

void emulator_section(Context& c, const nlohmann::json& fit) {
  const auto& findings = field(fit, "findings");
  const auto& emulator = field(fit, "emulator");
  if (!emulator.is_object() && !(findings.is_array() && !findings.empty())) return;
  if (findings.is_array() && !findings.empty()) {
    c.doc.heading(2, "Findings of the fit");
    for (const auto& f : findings) c.doc.paragraph("- " + f.get<std::string>());
  }
  if (!emulator.is_object()) return;
  c.doc.heading(2, "Emulator");
  c.doc.paragraph("Fitted from designs of runs, not from finite differences: a Gaussian process per data point learns the "
                  "simulator's mean over its scatter, and the intervals carry the emulator's uncertainty beside the data's noise. "
                  "The parameter table's data-only half-width is the Cramér–Rao bound the data alone allow.");
  for (const auto& [stage, e] : emulator.items()) one_stage(c, stage, e);
}

}  // namespace tilth::calibration::report
