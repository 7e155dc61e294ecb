// The diagnosis block (diagnosis.json): a narrow table a reader scans for the verdict (effect,
// verdict, p, predicted drop, estimate), the findings as a list, and everything else (the other
// statistics, descriptions, citations, confounding, the secant, the generic tests' readings)
// folded in a details section below.
#include <cmath>
#include <functional>

#include "json_view.hpp"
#include "sections.hpp"
#include "summary.hpp"

namespace tilth::calibration::report {

namespace {
std::string code(const std::string& s) { return s.empty() ? "" : "`" + s + "`"; }


std::string verdict(const nlohmann::json& c, double alpha) {
  const std::string status = text(c, "status");
  const std::string rank = text(c, "rank");
  const std::string ranked = rank.empty() || rank == "0" ? "" : " (rank " + rank + ")";
  if (status == "confounded") return "confounded (ν = " + show(number(c, "nu"), "%.3g") + ")" + ranked;
  const bool judged = field(c, "significant").is_boolean() || status == "ranked" ||
                      ((status.empty() || status == "tested") && std::isfinite(number(c, "p_value")));
  if (judged) return (candidate_significant(c, alpha) ? "**significant**" : "not significant") + ranked;
  std::string s = status.empty() ? "—" : status;
  for (char& ch : s)
    if (ch == '_') ch = ' ';
  return s + ranked;
}

// The one-step estimate of the effect's parameters: "c0 = 30.1, c1 = -8.2".
std::string estimate(const nlohmann::json& c) {
  std::string s;
  for (const auto& p : field(c, "parameters")) {
    const double v = number(p, "one_step");
    if (std::isfinite(v)) s += (s.empty() ? "" : ", ") + text(p, "name") + " = " + show(v, "%.4g");
  }
  return s.empty() ? "—" : s;
}

// A table of the columns some row has a value in.
struct Column {
  std::string header;
  std::function<std::string(const nlohmann::json&)> cell;
};
void sparse_table(Document& doc, const nlohmann::json& rows, const std::vector<Column>& columns) {
  std::vector<bool> used(columns.size(), false);
  std::vector<std::vector<std::string>> cells;
  for (const auto& r : rows) {
    std::vector<std::string> row;
    for (std::size_t i = 0; i < columns.size(); ++i) {
      row.push_back(columns[i].cell(r));
      if (i > 0 && row.back() != "—" && !row.back().empty()) used[i] = true;
    }
    cells.push_back(row);
  }
  std::vector<std::string> header;
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (i == 0 || used[i]) header.push_back(columns[i].header);
  if (header.size() < 2) return;
  for (auto& row : cells) {
    std::vector<std::string> kept;
    for (std::size_t i = 0; i < columns.size(); ++i)
      if (i == 0 || used[i]) kept.push_back(row[i]);
    row = kept;
  }
  doc.table(header, cells);
}

Column num_column(const std::string& header, const char* key, const char* format = "%.4g") {
  return {header, [key, format](const nlohmann::json& r) { return show(number(r, key), format); }};
}
Column p_column(const std::string& header, const char* key) {
  return {header, [key](const nlohmann::json& r) { return show_p_value(number(r, key)); }};
}
Column nested_column(const std::string& header, const char* block, const char* key, const char* format = "%.4g") {
  return {header, [block, key, format](const nlohmann::json& r) { return show(number(field(r, block), key), format); }};
}

// Description, citation and the relations to other candidates, one list item per candidate.
std::string candidate_notes(const nlohmann::json& candidates) {
  std::string list;
  for (const auto& c : candidates) {
    const std::string head = "- " + code(text(c, "effect")) + ":";
    std::string item = head;
    if (const std::string d = text(c, "description"); !d.empty()) item += " " + d + (d.back() == '.' ? "" : ".");
    if (const std::string r = text(c, "reason"); !r.empty()) item += " Not ranked: " + r + ".";
    if (const auto& m = field(c, "mimicked_by"); m.is_array() && !m.empty()) item += " Mimicked by " + show_scalar(m) + ".";
    if (const auto& e = field(c, "encompasses"); e.is_object())
      item += " Explains " + code(text(e, "effect")) + " (p of the rest beyond it " + show(number(e, "p_beyond_it"), "%.3g") +
              ", of it beyond the rest " + show(number(e, "p_it_beyond"), "%.3g") + ").";
    if (const auto& b = field(c, "against_best"); b.is_object())
      item += " Against the first: p beyond it " + show(number(b, "p_beyond_best"), "%.3g") + ", p of it beyond this " +
              show(number(b, "p_best_beyond"), "%.3g") + (flag(b, "indistinguishable") ? ", indistinguishable." : ".");
    if (flag(field(c, "test"), "confounded")) item += " Confounded with the fitted parameters (ν below the threshold).";
    if (const std::string cite = text(c, "citation"); !cite.empty()) item += " Source: *" + cite + "*.";
    if (item != head) list += item + "\n";
  }
  return list;
}
}  // namespace

void diagnosis_section(Context& c, const nlohmann::json& diagnosis) {
  if (!diagnosis.is_object()) return;
  c.doc.heading(2, "Diagnosis: candidate missing effects");
  const auto& candidates = field(diagnosis, "candidates");
  const bool any = candidates.is_array() && !candidates.empty();
  if (any) {
    std::vector<std::vector<std::string>> rows;
    for (const auto& cand : candidates)
      rows.push_back({code(text(cand, "effect")), verdict(cand, diagnosis_alpha(diagnosis)), show_p_value(number(cand, "p_value")),
                      show(number(cand, "predicted_drop"), "%.3g"), estimate(cand)});
    c.doc.table({"effect", "verdict", "p", "predicted drop in χ²", "estimate (one step)"}, rows);
  }
  for (const char* key : {"summary", "sentence", "conclusion"})
    if (field(diagnosis, key).is_string()) c.doc.paragraph(text(diagnosis, key));

  const auto& generic = field(diagnosis, "generic");
  nlohmann::json shown = nlohmann::json::array();
  for (const auto& g : generic)
    if (flag(g, "best_for_covariate", true) && shown.size() < 20) shown.push_back(g);
  if (!shown.empty()) {
    c.doc.paragraph("Generic tests along single covariates (the best shape per observable and covariate):");
    sparse_table(c.doc, shown,
                 {{"observable", [](const nlohmann::json& g) { return text(g, "observable"); }},
                  {"covariate", [](const nlohmann::json& g) {
                     const std::string cov = text(g, "covariate");
                     return cov.empty() ? std::string("—") : cov;
                   }},
                  {"shape", [](const nlohmann::json& g) { return text(g, "shape"); }},
                  p_column("p", "p_value"),
                  p_column("Bonferroni p", "p_bonferroni"),
                  {"significant", [](const nlohmann::json& g) { return text(g, "significant", "—"); }}});
  }
  // The diagnosis's findings in its own words: long, so folded, the table above being the answer.
  std::string findings;
  int n_findings = 0;
  for (const auto& f : field(diagnosis, "findings"))
    if (f.is_string()) findings += "- " + f.get<std::string>() + "\n", ++n_findings;
  if (!findings.empty()) {
    c.doc.begin_details("Findings of the diagnosis (" + std::to_string(n_findings) + ")");
    c.doc.paragraph(findings);
    c.doc.end_details();
  }
  if (!any && shown.empty()) return;

  c.doc.begin_details("Details: each candidate's statistics, description and source; the generic tests' readings");
  if (any) {
    sparse_table(c.doc, candidates,
                 {{"effect", [](const nlohmann::json& r) { return code(text(r, "effect")); }},
                  {"status", [](const nlohmann::json& r) { return text(r, "status", "—"); }},
                  num_column("LM", "LM"),
                  p_column("Bonferroni p", "p_bonferroni"),
                  num_column("F", "F"),
                  p_column("p(F)", "p_value_F"),
                  num_column("ν", "nu", "%.3g"),
                  num_column("ΔAIC", "delta_aic"),
                  num_column("ΔBIC", "delta_bic"),
                  nested_column("trial ΔBIC", "trial", "delta_bic"),
                  nested_column("secant drop", "trial", "secant_predicted_drop"),
                  nested_column("secant ΔBIC", "trial", "secant_delta_bic"),
                  num_column("sensitivity noise", "sensitivity_noise", "%.3g"),
                  num_column("evaluations", "evaluations", "%.0f")});
    if (const std::string notes = candidate_notes(candidates); !notes.empty()) c.doc.paragraph(notes);
  }
  const auto& rules = field(diagnosis, "rules");
  if (rules.is_object())
    c.doc.paragraph("Significance: Bonferroni-adjusted p < " + show(number(rules, "alpha"), "%g") + " over " +
                    text(rules, "family_size", "?") + " candidates (" + text(rules, "multiple_testing") +
                    "); confounded when ν < " + show(number(rules, "nu_threshold"), "%g") + ". Ranking: " +
                    text(rules, "ranking") + ".");
  std::string readings;
  for (const auto& g : shown)
    if (const std::string s = text(g, "sentence"); !s.empty())
      readings += "- " + text(g, "observable") + " along " + text(g, "covariate", "—") + ": " + s + "\n";
  if (!readings.empty()) c.doc.paragraph(readings);
  c.doc.end_details();
}

}  // namespace tilth::calibration::report
