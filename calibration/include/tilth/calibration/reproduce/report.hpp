#pragma once
// The reproduction report: OUT/report.json ("format": "tilth.reproduction/1"), OUT/report.md,
// a self-contained OUT/report.html and OUT/plots/ (drawn with the report writer's gnuplot and
// document machinery, calibration/src/report/).
//
// report.json:
// { "format": "tilth.reproduction/1", "plan", "plan_name", "fidelity", "effect_added",
//   "data":       [ {id, file, simulator, sha256, provenance_type, planted: {...}} ],
//   "parameters": [ {name, unit, stage: "static"|"dynamic baseline"|"refit (+effect)"|"tied"|"held",
//                    value, se, interval: [lo, hi], identified, at_bound,
//                    paper (number|null), paper_source, planted (number|null),
//                    relative_to_paper, relative_to_planted, planted_in_interval} ],
//   "derived":    [ {name: "Kn_N_m"|"Ks_N_m", value, paper, note} ],   // from the final E_c
//   "draft":      [ {covariate, x, measured, sigma, baseline, refit, error_before, error_after} ],
//                 // error = prediction / measured − 1
//   "diagnosis":  {top, ranking: [{effect, status, rank, p_value, significant, predicted_drop}]},
//   "before_after": {effect, rms_before, rms_after, predicted_drop, actual_drop, drop_ratio},
//   "stages":     [ {name, chi2, dof, p_value, n_points, simulations, wall_s} ],
//   "timing":     {wall_s, simulations, cache_hits, simulation_wall_s, mean_simulation_wall_s,
//                  paper_hours_per_run: [1, 28]},
//   "findings":   [sentences] }
#include <string>

#include <nlohmann/json.hpp>

namespace tilth::calibration {

struct Reproduction;

nlohmann::json reproduction_json(const Reproduction& r);
// Writes OUT/report.md, OUT/report.html and OUT/plots/ from r (and r.report).
void write_reproduction_report(const std::string& dir, const Reproduction& r);
// The report's one-screen summary as plain text lines ("label: text"), for the terminal.
std::string reproduction_summary_text(const Reproduction& r);

}  // namespace tilth::calibration
