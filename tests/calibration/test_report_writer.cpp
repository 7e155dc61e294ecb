// Reports: a synthetic fit (fit.json layout plus sensitivity, diagnosis and before/after blocks)
// renders to report.md and a self-contained report.html that opens with a summary (verdict, first
// effect, error before and after, fitted values), with the parameter table, the narrow diagnosis
// table and its folded details, and one drawn plot per figure; the HTML shows the Markdown
// rendered; without gnuplot the tables still come out and the report says why; missing or
// malformed blocks are skipped, never a crash. (test_report_browser.cpp loads a real fit's page in
// a browser.)
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "../../calibration/src/report/document.hpp"
#include "scratch_dir.hpp"
#include "tilth/calibration/report_writer.hpp"

namespace fs = std::filesystem;
using namespace tilth::calibration;
using nlohmann::json;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

fs::path fresh_dir(const std::string& name) {
  fs::path d = tilth::testing_support::scratch_path("report_" + name);
  fs::remove_all(d);
  return d;
}

json point(const std::string& ds, const std::string& obs, json cov, double y, double s, double f) {
  return {{"dataset", ds}, {"label", "p"}, {"observable", obs}, {"covariates", cov}, {"series_axis", ""},
          {"measured", y}, {"sigma", s},   {"prediction", f},   {"prediction_se", 0.01 * f},
          {"ok", true},    {"error", ""},  {"residual", (y - f) / s}};
}

json synthetic_fit(double shift) {
  json j;
  j["format"] = "tilth.fit/1";
  j["job_name"] = "twin_draft";
  j["optimiser"] = "bobyqa";
  j["converged"] = true;
  j["parameters"] = json::array({
      {{"name", "phi_deg"}, {"unit", "deg"}, {"value", 34.2 + shift}, {"start", 30}, {"lower", 20}, {"upper", 45},
       {"scale", "linear"}, {"free", true}, {"fixed", false}, {"tie", nullptr}, {"se", 0.8},
       {"interval", {32.6, 35.8}}, {"identified", true}, {"at_bound", false}},
      {{"name", "cohesion_Pa"}, {"unit", "Pa"}, {"value", 2100.0}, {"start", 1000}, {"lower", 100}, {"upper", 1e5},
       {"scale", "log"}, {"free", true}, {"fixed", false}, {"tie", nullptr}, {"se", 150.0},
       {"interval", {1820.0, 2420.0}}, {"identified", true}, {"at_bound", false}},
      {{"name", "gamma_kg_m3"}, {"unit", "kg/m3"}, {"value", 1600.0}, {"fixed", true}, {"free", false}, {"se", nullptr},
       {"interval", {nullptr, nullptr}}}});
  j["free_parameters"] = {"phi_deg", "cohesion_Pa"};
  j["correlation"] = {{1.0, -0.62}, {-0.62, 1.0}};
  j["covariance"] = {{0.64, -74.4}, {-74.4, 22500.0}};
  j["identifiability"] = {{"rank", 2}, {"n_free", 2}, {"singular_values", {12.0, 3.5}}, {"null_space", json::array()}};
  j["points"] = json::array();
  for (int i = 0; i < 5; ++i) {
    const double v = 0.8 + 0.8 * i;
    j["points"].push_back(point("bin_2017", "draft_N", {{"speed_m_s", v}, {"depth_m", 0.25}}, 900 + 60 * v, 20, 905 + 58 * v + shift));
  }
  for (int i = 0; i < 3; ++i)
    j["points"].push_back(point("shear_A", "peak_shear_Pa", {{"normal_stress_Pa", 25e3 * (i + 1)}}, 2e4 * (i + 1), 500,
                                2.02e4 * (i + 1)));
  j["chi2"] = 3.1;
  j["dof"] = 6;
  j["p_value"] = 0.79;
  j["n_points"] = 8;
  j["objective"] = 1.55;
  j["simulations"] = 123;
  j["requests"] = 150;
  j["failed_simulations"] = 1;
  j["wall_s"] = 4.2;
  j["history"] = json::array();
  double best = 1e9;
  for (int k = 1; k <= 20; ++k) {
    const double o = 1.5 + 100.0 / k;
    best = std::min(best, o);
    j["history"].push_back({{"evaluation", k}, {"stage", "main"}, {"objective", o}, {"best", best}});
  }
  j["stages"] = json::array({{{"name", "main"}, {"type", "fit"}, {"datasets", {"bin_2017"}}, {"free", {"phi_deg"}},
                              {"values", {{"phi_deg", 34.2}}}, {"se", {{"phi_deg", 0.8}}}, {"objective", 1.55},
                              {"evaluations", 20}}});
  return j;
}

json full_report() {
  json r = synthetic_fit(0.0);
  r["sensitivity"] = {{"morris", {{"parameters", {"phi_deg", "cohesion_Pa"}}, {"mu_star", {4.2, 1.1}}, {"mu", {4.0, -0.9}},
                                  {"sigma", {0.3, 0.2}}, {"trajectories", 10}, {"levels", 4}}},
                      {"elasticities", {{"parameters", {"phi_deg", "cohesion_Pa"}},
                                        {"values", {{1.2, 0.1}, {1.1, 0.2}, {0.9, 0.3}}}}}};
  r["diagnosis"] = {{"candidates", json::array({{{"effect", "damping_line"}, {"rank", 1}, {"LM", 25.3}, {"p_value", 3e-6},
                                                 {"predicted_drop", 24.0}, {"status", "tested"}},
                                                {{"effect", "capillary"}, {"rank", 2}, {"LM", 0.4}, {"p_value", 0.8},
                                                 {"predicted_drop", 0.3}, {"status", "tested"}}})}};
  r["before_after"] = {{"effect", "damping_line"}, {"predicted_drop", 24.0}, {"actual_drop", 21.5},
                       {"before", synthetic_fit(40.0)}, {"after", synthetic_fit(0.0)}};
  return r;
}

}  // namespace

TEST(ReportWriter, RendersTablesAndEmbeddedPlotsFromAFit) {
  const fs::path dir = fresh_dir("full");
  const ReportFiles files = write_reports(dir.string(), full_report());
  EXPECT_TRUE(files.plots_missing.empty()) << files.plots_missing;
  const std::string md = slurp(files.markdown), html = slurp(files.html);

  // Parameter table with values, intervals and status, in both documents.
  EXPECT_NE(md.find("| parameter | unit | value | std. error | 95% interval | data-only ± (95%) | bounds | scale | status |"), std::string::npos);
  EXPECT_NE(md.find("| phi_deg | deg | 34.2 | 0.8 | [32.6, 35.8] | — | [20, 45] | linear | fitted |"), std::string::npos) << md;
  EXPECT_NE(md.find("| gamma_kg_m3 |"), std::string::npos);
  EXPECT_NE(html.find("<td>cohesion_Pa</td>"), std::string::npos);
  EXPECT_NE(md.find("Correlation matrix"), std::string::npos);
  EXPECT_NE(md.find("-0.620"), std::string::npos);
  // The summary first: verdict by the χ² p-value, the first-ranked effect, the error before and
  // after, the fitted values with their intervals; each row with its exact numbers in the HTML.
  const auto summary = md.find("| verdict | **fit acceptable**: χ² = 3.1 on 6 degrees of freedom, p = 0.79 (at least 0.05): the misfit is within the data's noise |");
  EXPECT_NE(summary, std::string::npos) << md;
  EXPECT_LT(summary, md.find("## "));
  EXPECT_NE(md.find("| missing effect | `damping_line` ranked first: **significant** (p = 3e-06, below 0.05); adding it "
                    "should lower χ² by about 24 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| before: `phi_deg` | 34.2 deg, 95% interval [32.6, 35.8] |"), std::string::npos) << md;
  EXPECT_NE(md.find("| with damping_line: `cohesion_Pa` | 2100 Pa, 95% interval [1820, 2420] |"), std::string::npos) << md;
  EXPECT_NE(html.find("<tr id=\"summary-verdict\" data-key=\"verdict\" data-p-value=\"0.79000000000000004\" "
                      "data-chi2=\"3.1000000000000001\" data-dof=\"6\" data-acceptable=\"yes\">"),
            std::string::npos);
  EXPECT_NE(html.find("<tr id=\"summary-param-phi_deg\" data-key=\"param-phi_deg\" data-value=\"34.200000000000003\" "
                      "data-lo=\"32.600000000000001\" data-hi=\"35.799999999999997\">"),
            std::string::npos);
  // Error before and after: the RMS whitened residual of each side's points (before: prediction
  // shifted by 40 on the five draft points).
  double ss_before = 0, ss_after = 0;
  const json before = synthetic_fit(40.0), after = synthetic_fit(0.0);
  for (const auto& p : before["points"]) ss_before += std::pow(p["residual"].get<double>(), 2);
  for (const auto& p : after["points"]) ss_after += std::pow(p["residual"].get<double>(), 2);
  char error_row[160];
  std::snprintf(error_row, sizeof error_row, "| RMS whitened residual | %.3g before → %.3g with damping_line",
                std::sqrt(ss_before / 8), std::sqrt(ss_after / 8));
  EXPECT_NE(md.find(error_row), std::string::npos) << error_row << "\n" << md;

  // The diagnosis: five columns a reader scans, the other statistics folded below.
  EXPECT_NE(md.find("| effect | verdict | p | predicted drop in χ² | estimate (one step) |\n"), std::string::npos) << md;
  EXPECT_NE(md.find("| `damping_line` | **significant** (rank 1) | 3e-06 | 24 | — |"), std::string::npos) << md;
  EXPECT_NE(md.find("| `capillary` | not significant (rank 2) | 0.8 | 0.3 | — |"), std::string::npos) << md;
  const auto details = html.find("<details>\n<summary>Details: each candidate");
  ASSERT_NE(details, std::string::npos);
  EXPECT_LT(html.find("<th>LM</th>", details), html.find("</details>", details));
  EXPECT_EQ(html.substr(0, details).find("<th>LM</th>"), std::string::npos) << "LM only in the details";
  EXPECT_NE(md.find("Before and after adding damping_line"), std::string::npos);
  EXPECT_NE(md.find("predicted 24 by the score test, actual 21.5"), std::string::npos) << md;
  EXPECT_NE(md.find("This report rests on 123 simulations (150 requests"), std::string::npos);

  // Plots: parameter intervals, correlation, 2 data groups, 3 residual covariates, history,
  // Morris, elasticities, 2 before/after groups, 2 side-by-side residual plots = 14.
  EXPECT_EQ(files.plots.size(), 14u);
  for (const auto& p : files.plots) {
    const std::string svg = slurp(p);
    EXPECT_NE(svg.find("<svg"), std::string::npos) << p;
    EXPECT_NE(svg.find("</svg>"), std::string::npos) << p;
  }
  EXPECT_EQ(count(html, "<img alt=") , 14);
  EXPECT_EQ(count(html, "src=\"data:image/svg+xml;base64,"), 14);
  EXPECT_EQ(count(md, "](plots/"), 14);
  EXPECT_EQ(html.find("src=\"plots/"), std::string::npos);  // self-contained: no external files
  EXPECT_TRUE(fs::exists(dir / "plots" / "correlation.gp"));
  EXPECT_NE(slurp((dir / "plots" / "correlation.svg").string()).find("cohesion_Pa"), std::string::npos);
  // Data against model with the residual panel below, for each data set.
  for (const char* plot : {"data_0_bin_2017.svg", "data_1_shear_A.svg", "before_after_0_bin_2017.svg"}) {
    const std::string svg = slurp((dir / "plots" / plot).string());
    EXPECT_NE(svg.find("residual [σ]"), std::string::npos) << plot;
    EXPECT_NE(svg.find("measured ± σ"), std::string::npos) << plot;
  }
  EXPECT_NE(slurp((dir / "plots" / "data_0_bin_2017.gp").string()).find("set multiplot"), std::string::npos);
  // Markdown is rendered in the HTML: nothing is left as "**" or backticks.
  EXPECT_EQ(html.find("**"), std::string::npos);
  EXPECT_EQ(html.find('`'), std::string::npos);
}

// The Markdown of paragraphs, cells and headings comes out as HTML: bold, code, links, lists and
// tables; a cell's lone "-" or "1." stays text; raw HTML in the text is shown as text, never
// passed through.
TEST(ReportWriter, TheHtmlRendersTheMarkdown) {
  tilth::calibration::report::Document doc;
  doc.heading(2, "Step `one`");
  doc.paragraph("Fidelity **reduced**; run `tilth synthesize`, see [the manual](https://example.org/m).");
  doc.paragraph("- first\n- second with *emphasis*");
  doc.paragraph("| a | b |\n|---|---|\n| 1 | 2 |");
  doc.paragraph("p < 0.01 and <script>alert(1)</script> & more");
  doc.paragraph("<div>a block</div>");
  doc.table({"error"}, {{"expected <number>, got <b>x</b>"}});
  doc.table({"x", "y"}, {{"-", "1."}, {"**bold**", "a|b"}});
  const std::string html = doc.html("t");
  EXPECT_NE(html.find("<h2>Step <code>one</code></h2>"), std::string::npos) << html;
  EXPECT_NE(html.find("<p>Fidelity <strong>reduced</strong>; run <code>tilth synthesize</code>, see "
                      "<a href=\"https://example.org/m\">the manual</a>.</p>"),
            std::string::npos)
      << html;
  EXPECT_NE(html.find("<ul>\n<li>first</li>\n<li>second with <em>emphasis</em></li>\n</ul>"), std::string::npos) << html;
  EXPECT_NE(html.find("<table>\n<thead>\n<tr>\n<th>a</th>\n<th>b</th>"), std::string::npos) << html;
  EXPECT_NE(html.find("<td>1</td>\n<td>2</td>"), std::string::npos) << html;
  EXPECT_NE(html.find("<p>p &lt; 0.01 and"), std::string::npos) << html;
  EXPECT_EQ(html.find("<script>"), std::string::npos) << html;
  // Raw HTML shows as the text it is, neither dropped nor passed through.
  EXPECT_NE(html.find("&lt;script&gt;alert(1)&lt;/script&gt;"), std::string::npos) << html;
  EXPECT_NE(html.find("<p>&lt;div&gt;a block&lt;/div&gt;</p>"), std::string::npos) << html;
  EXPECT_NE(html.find("<td>expected &lt;number&gt;, got &lt;b&gt;x&lt;/b&gt;</td>"), std::string::npos) << html;
  EXPECT_EQ(html.find("raw HTML omitted"), std::string::npos) << html;
  EXPECT_NE(html.find("&amp; more"), std::string::npos) << html;
  EXPECT_NE(html.find("<td>-</td><td>1.</td>"), std::string::npos) << html;
  // Words are left-aligned (class "t"), numbers right (the default).
  EXPECT_NE(html.find("<td><strong>bold</strong></td><td class=\"t\">a|b</td>"), std::string::npos) << html;
  // The Markdown file keeps the text as written (a cell's "|" escaped).
  const std::string md = doc.markdown();
  EXPECT_NE(md.find("Fidelity **reduced**; run `tilth synthesize`"), std::string::npos) << md;
  EXPECT_NE(md.find("| **bold** | a\\|b |"), std::string::npos) << md;
}

TEST(ReportWriter, WithoutGnuplotTheTablesStayAndTheReportSaysWhy) {
  const fs::path dir = fresh_dir("nognuplot");
  ReportOptions o;
  o.gnuplot = "/nonexistent/gnuplot";
  const ReportFiles files = write_reports(dir.string(), full_report(), o);
  EXPECT_TRUE(files.plots.empty());
  EXPECT_NE(files.plots_missing.find("was not found"), std::string::npos) << files.plots_missing;
  const std::string md = slurp(files.markdown), html = slurp(files.html);
  EXPECT_NE(md.find("Plots are missing: gnuplot ('/nonexistent/gnuplot') was not found"), std::string::npos) << md;
  EXPECT_NE(md.find("| phi_deg | deg | 34.2 |"), std::string::npos);
  EXPECT_NE(html.find("class=\"missing\""), std::string::npos);
  EXPECT_EQ(html.find("<img"), std::string::npos);
}

TEST(ReportWriter, MissingAndMalformedBlocksAreSkipped) {
  const fs::path dir = fresh_dir("robust");
  EXPECT_NO_THROW(write_reports(dir.string(), json::object()));
  EXPECT_NE(slurp((dir / "report.md").string()).find("# Calibration report"), std::string::npos);
  json junk = {{"job_name", 7}, {"parameters", "oops"}, {"points", {{{"measured", "x"}}, 3}}, {"correlation", {1, 2}},
               {"free_parameters", {"a"}}, {"history", {{{"objective", nullptr}}}}, {"before_after", {{"before", 1}}},
               {"sensitivity", {{"morris", {{"parameters", {"a", "b"}}, {"mu_star", {1.0}}}}}}};
  EXPECT_NO_THROW(write_reports(dir.string(), junk));
  // The summary form (report.json) renders its parameter table too.
  json summary = {{"job_name", "s"},
                  {"parameters", {{{"name", "mu"}, {"unit", "-"}, {"value", 0.5}, {"se", 0.02}, {"interval", {0.46, 0.54}},
                                   {"status", "fitted"}}}},
                  {"chi2", 1.0}};
  const auto files = write_reports(dir.string(), summary);
  EXPECT_NE(slurp(files.markdown).find("| mu | - | 0.5 | 0.02 | [0.46, 0.54] | — | — | — | fitted |"), std::string::npos)
      << slurp(files.markdown);
}

TEST(ReportWriter, FromDirectoryMergesFitAndOptionalBlocks) {
  const fs::path dir = fresh_dir("fromdir");
  fs::create_directories(dir);
  std::ofstream(dir / "fit.json") << synthetic_fit(0.0).dump();
  std::ofstream(dir / "sensitivity.json") << full_report()["sensitivity"].dump();
  const auto files = write_reports_from_directory(dir.string());
  EXPECT_NE(slurp(files.markdown).find("Morris screening"), std::string::npos);
  const fs::path empty = fresh_dir("emptydir");
  fs::create_directories(empty);
  EXPECT_THROW(write_reports_from_directory(empty.string()), std::runtime_error);
  std::ofstream(empty / "fit.json") << "{ not json";
  try {
    write_reports_from_directory(empty.string());
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("fit.json"), std::string::npos);
  }
}
