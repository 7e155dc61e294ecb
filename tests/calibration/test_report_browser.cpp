// report.html as a reader's browser shows it: headless Chromium loads the report of a quick fit on
// the analytic soil-bin model (and of its diagnosis and refit with the missing effect), with no
// console error; the summary it opens with shows fit.json's, diagnosis.json's and
// before_after.json's numbers (the rows' data-* attributes, and the text a reader sees); the
// diagnosis table is the five columns a reader scans, the rest folded in <details>; every data set
// has a data-against-model plot with a residual panel; no Markdown is left unrendered.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "headless_chromium.hpp"
#include "test_diag_support.hpp"
#include "tilth/calibration/diagnosis/add_effect.hpp"
#include "tilth/calibration/report_writer.hpp"

namespace fs = std::filesystem;
using namespace tilth::calibration;
using nlohmann::json;

namespace {

json read_json(const fs::path& p) { return json::parse(headless::slurp(p)); }

std::string fmt(double v, const char* f) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// A data-* attribute read back as the double it was written from (exact: %.17g round-trips).
double attr(const std::map<std::string, std::string>& a, const std::string& name) {
  const auto it = a.find(name);
  if (it == a.end() || it->second.empty()) return std::nan("");
  return std::stod(it->second);
}

headless::Page load_clean(const fs::path& html) {
  const headless::Page page = headless::load(html);
  EXPECT_EQ(page.status, 0) << page.log;
  EXPECT_TRUE(page.console.empty()) << page.console.front();
  EXPECT_NE(page.dom.find("</html>"), std::string::npos) << "no DOM dumped: " << page.log;
  return page;
}

// Each fitted parameter of `fit` is a summary row with its value and 95% interval, exactly.
void expect_parameter_rows(const std::string& dom, const json& fit, const std::string& prefix) {
  int n = 0;
  for (const auto& p : fit.at("parameters")) {
    if (!p.at("free").get<bool>()) continue;
    ++n;
    const std::string id = "summary-" + prefix + p.at("name").get<std::string>();
    const auto a = headless::data_attributes(dom, id);
    ASSERT_FALSE(a.empty()) << id;
    EXPECT_EQ(attr(a, "value"), p.at("value").get<double>()) << id;
    EXPECT_EQ(attr(a, "lo"), p.at("interval").at(0).get<double>()) << id;
    EXPECT_EQ(attr(a, "hi"), p.at("interval").at(1).get<double>()) << id;
    const std::string shown = headless::text_of(dom, id);
    EXPECT_NE(shown.find(fmt(p.at("value").get<double>(), "%.4g")), std::string::npos) << shown;
    EXPECT_NE(shown.find("95% interval [" + fmt(p.at("interval").at(0).get<double>(), "%.4g") + ", " +
                         fmt(p.at("interval").at(1).get<double>(), "%.4g") + "]"),
              std::string::npos)
        << shown;
  }
  EXPECT_GT(n, 0);
}

// The verdict row holds fit's p-value and says acceptable exactly when p >= 0.05.
void expect_verdict(const std::string& dom, const std::string& id, const json& fit) {
  const auto a = headless::data_attributes(dom, id);
  const double p = fit.at("p_value").get<double>();
  EXPECT_EQ(attr(a, "p-value"), p) << id;
  EXPECT_EQ(attr(a, "chi2"), fit.at("chi2").get<double>()) << id;
  EXPECT_EQ(a.at("acceptable"), p >= 0.05 ? "yes" : "no") << id;
  const std::string shown = headless::text_of(dom, id);
  EXPECT_NE(shown.find(p >= 0.05 ? "fit acceptable" : "fit not acceptable"), std::string::npos) << shown;
  // A p-value that underflowed to 0 is shown as a bound, never as "p = 0".
  EXPECT_NE(shown.find(p < 1e-300 ? "p < 1e-300" : "p = " + fmt(p, "%.3g")), std::string::npos) << shown;
}

// Every (data set, observable) of `fit` has its plot in the page, drawn with a residual panel.
void expect_data_plots(const fs::path& dir, const std::string& dom, const json& fit) {
  std::set<std::string> groups;
  for (const auto& p : fit.at("points")) groups.insert(p.at("dataset").get<std::string>() + ": " + p.at("observable").get<std::string>());
  for (const auto& g : groups) EXPECT_NE(dom.find("<figcaption>" + g + "</figcaption>"), std::string::npos) << g;
  int drawn = 0;
  for (const auto& e : fs::directory_iterator(dir / "plots")) {
    const std::string name = e.path().filename().string();
    if (name.rfind("data_", 0) != 0 || e.path().extension() != ".svg") continue;
    ++drawn;
    const std::string svg = headless::slurp(e.path());
    EXPECT_NE(svg.find("residual [σ]"), std::string::npos) << name;
    EXPECT_NE(svg.find("speed_m_s"), std::string::npos) << name << ": the main covariate on x";
  }
  EXPECT_EQ(drawn, static_cast<int>(groups.size()));
}

// Markdown is rendered, not shown: no "**" or backticks are left in the page.
void expect_markdown_rendered(const std::string& dom) {
  EXPECT_EQ(dom.find("**"), std::string::npos) << dom.substr(dom.find("**") - 200, 400);
  EXPECT_EQ(dom.find('`'), std::string::npos) << dom.substr(dom.find('`') - 200, 400);
  EXPECT_NE(dom.find("<strong>"), std::string::npos);
  EXPECT_NE(dom.find("<code>"), std::string::npos);
}

struct Draft {
  fs::path dir;
  diagtest::Fitted fit;
};
// Soil-bin draft data from the analytic model at `truth`, fitted with `free` into DIR/fit.
Draft fit_draft(const std::string& name, const std::map<std::string, double>& truth, const std::vector<std::string>& free,
                std::uint64_t seed, Executor& exec) {
  diagtest::register_all();
  const fs::path dir = diagtest::temp_dir(name);
  const std::string job = diagtest::write_job(dir, diagtest::write_draft_data(dir, truth, seed), free);
  Draft d{dir / "fit", diagtest::fit_job(job, exec)};
  write_fit_directory(d.dir.string(), d.fit.job, d.fit.fit);
  return d;
}

}  // namespace

// The checks below can fail: a page with a script error is caught, and an id that is not there
// has no attributes.
TEST(ReportBrowser, AConsoleErrorIsCaught) {
  const fs::path dir = tilth::testing_support::scratch_dir("browser_broken");
  std::ofstream(dir / "broken.html") << "<!DOCTYPE html><html><body><p id=\"x\" data-value=\"1.5\">x</p>"
                                        "<script>no_such_function();</script></body></html>";
  const headless::Page page = headless::load(dir / "broken.html");
  ASSERT_EQ(page.status, 0) << page.log;
  ASSERT_EQ(page.console.size(), 1u) << page.log;
  EXPECT_NE(page.console[0].find("no_such_function is not defined"), std::string::npos) << page.console[0];
  EXPECT_EQ(attr(headless::data_attributes(page.dom, "x"), "value"), 1.5);
  EXPECT_TRUE(headless::data_attributes(page.dom, "y").empty());
}

TEST(ReportBrowser, AFitReportOpensWithItsVerdictAndValues) {
  auto exec = diagtest::executor();
  const Draft d = fit_draft("browser_fit", diagtest::soil(), {"phi_deg", "gamma_kg_m3"}, 401, *exec);
  const ReportFiles files = write_reports_from_directory(d.dir.string());
  ASSERT_TRUE(files.plots_missing.empty()) << files.plots_missing;
  const json fit = read_json(d.dir / "fit.json");
  const headless::Page page = load_clean(files.html);
  const std::string& dom = page.dom;

  // The summary comes first, before any other section.
  const auto summary = dom.find("id=\"summary\"");
  ASSERT_NE(summary, std::string::npos);
  EXPECT_LT(summary, dom.find("<h2>"));
  EXPECT_EQ(headless::data_attributes(dom, "summary-job").at("value"), fit.at("job_name").get<std::string>());
  // Data made by the model it is fitted with, at 2% noise: the verdict must be "acceptable".
  EXPECT_GE(fit.at("p_value").get<double>(), 0.05);
  expect_verdict(dom, "summary-verdict", fit);
  expect_parameter_rows(dom, fit, "param-");
  // No before here: the error row is the fit's RMS whitened residual, computed from its points.
  double ss = 0;
  for (const auto& p : fit.at("points")) ss += std::pow(p.at("residual").get<double>(), 2);
  const double rms = std::sqrt(ss / static_cast<double>(fit.at("points").size()));
  EXPECT_NEAR(attr(headless::data_attributes(dom, "summary-error"), "value"), rms, 1e-12 * rms);
  EXPECT_NE(headless::text_of(dom, "summary-error").find(fmt(rms, "%.3g")), std::string::npos);
  EXPECT_TRUE(headless::data_attributes(dom, "summary-diagnosis").empty()) << "no diagnosis was run";
  expect_data_plots(d.dir, dom, fit);
  expect_markdown_rendered(dom);
}

TEST(ReportBrowser, ADiagnosisReportLeadsWithTheMissingEffectAndTheErrorBeforeAndAfter) {
  auto exec = diagtest::executor();
  auto truth = diagtest::soil();
  truth["damping_c0"] = 30.0;
  truth["damping_c1"] = -8.0;
  const Draft d = fit_draft("browser_diag", truth, {"gamma_kg_m3"}, 402, *exec);
  const Diagnosis diagnosis = diagnose(d.fit.job, d.fit.fit, *exec);
  write_diagnosis(d.dir.string(), diagnosis);
  const AddEffectResult added = add_effect(d.fit.job, d.fit.fit, "damping_line", *exec);
  write_add_effect(d.dir.string(), added, d.fit.fit);
  const ReportFiles files = write_reports_from_directory(d.dir.string());
  ASSERT_TRUE(files.plots_missing.empty()) << files.plots_missing;
  const json fit = read_json(d.dir / "fit.json"), dj = read_json(d.dir / "diagnosis.json"),
             ba = read_json(d.dir / "before_after.json");
  const headless::Page page = load_clean(files.html);
  const std::string& dom = page.dom;

  expect_verdict(dom, "summary-verdict", fit);
  EXPECT_EQ(headless::data_attributes(dom, "summary-verdict").at("acceptable"), "no") << "the undamped fit misses";
  expect_verdict(dom, "summary-verdict-after", ba.at("after"));
  expect_parameter_rows(dom, fit, "param-");
  expect_parameter_rows(dom, ba.at("after"), "after-param-");

  // The effect ranked first in diagnosis.json, with its p-value and significance.
  const json* first = nullptr;
  for (const auto& c : dj.at("candidates"))
    if (c.at("rank") == 1) first = &c;
  ASSERT_NE(first, nullptr);
  const auto diag = headless::data_attributes(dom, "summary-diagnosis");
  EXPECT_EQ(diag.at("effect"), first->at("effect").get<std::string>());
  EXPECT_EQ(diag.at("effect"), "damping_line");
  EXPECT_EQ(diag.at("significant"), first->at("significant").get<bool>() ? "yes" : "no");
  EXPECT_EQ(attr(diag, "p-value"), first->at("p_value").get<double>());
  EXPECT_NE(headless::text_of(dom, "summary-diagnosis").find("damping_line ranked first: significant ("), std::string::npos)
      << headless::text_of(dom, "summary-diagnosis");
  const double p_first = first->at("p_value").get<double>();
  EXPECT_NE(headless::text_of(dom, "summary-diagnosis").find(p_first < 1e-300 ? "p < 1e-300" : "p = " + fmt(p_first, "%.3g")),
            std::string::npos);

  // The error before and after, from before_after.json.
  const auto err = headless::data_attributes(dom, "summary-error");
  const double before = ba.at("error_before").at("rms_whitened_residual").get<double>();
  const double after = ba.at("error_after").at("rms_whitened_residual").get<double>();
  EXPECT_EQ(attr(err, "before"), before);
  EXPECT_EQ(attr(err, "after"), after);
  EXPECT_NE(headless::text_of(dom, "summary-error").find(fmt(before, "%.3g") + " before → " + fmt(after, "%.3g")),
            std::string::npos)
      << headless::text_of(dom, "summary-error");

  // The diagnosis table: five columns; the citations only inside the folded details.
  const auto section = dom.find("<h2>Diagnosis: candidate missing effects</h2>");
  ASSERT_NE(section, std::string::npos);
  const auto table = dom.find("<table>", section), header_end = dom.find("</tr>", table);
  const std::string header = dom.substr(table, header_end - table);
  int columns = 0;
  for (auto p = header.find("</th>"); p != std::string::npos; p = header.find("</th>", p + 1)) ++columns;
  EXPECT_EQ(columns, 5) << header;
  for (const char* h : {"effect", "verdict", "<th>p</th>", "predicted drop", "estimate"}) EXPECT_NE(header.find(h), std::string::npos) << h;
  // The diagnosis's findings folded in their own details, before those of the candidates.
  const auto findings = dom.find("<summary>Findings of the diagnosis (", section);
  EXPECT_NE(findings, std::string::npos);
  const auto details = dom.find("<summary>Details: each candidate", section), details_end = dom.find("</details>", details);
  EXPECT_LT(findings, details);
  ASSERT_NE(details, std::string::npos);
  const std::string citation = first->at("citation").get<std::string>();
  ASSERT_FALSE(citation.empty());
  const auto cited = dom.find(citation.substr(0, 40), section);
  EXPECT_GT(cited, details);
  EXPECT_LT(cited, details_end);
  EXPECT_EQ(dom.substr(section, details - section).find(citation.substr(0, 40)), std::string::npos);

  expect_data_plots(d.dir, dom, fit);
  // The before/after plot of each data set has the residual panel too.
  int before_after = 0;
  for (const auto& e : fs::directory_iterator(d.dir / "plots"))
    if (e.path().filename().string().rfind("before_after_", 0) == 0 && e.path().extension() == ".svg") {
      ++before_after;
      EXPECT_NE(headless::slurp(e.path()).find("residual [σ]"), std::string::npos) << e.path();
    }
  EXPECT_EQ(before_after, 2);  // draft_N and vertical_N
  expect_markdown_rendered(dom);
}
