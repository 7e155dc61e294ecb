#include "tilth/calibration/report_writer.hpp"

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "document.hpp"
#include "gnuplot.hpp"
#include "json_view.hpp"
#include "sections.hpp"
#include "summary.hpp"

namespace tilth::calibration {

namespace fs = std::filesystem;

namespace {
void write_text(const fs::path& path, const std::string& text) {
  // Temp file + rename: a reader never sees half a report.
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write report file '" + tmp.string() + "'");
    out << text;
    if (!out.flush()) throw std::runtime_error("writing report file '" + tmp.string() + "' failed");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot rename '" + tmp.string() + "' to '" + path.string() + "': " + ec.message());
}

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read '" + path.string() + "'");
  try {
    return nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw std::runtime_error("'" + path.string() + "' is not valid JSON: " + e.what());
  }
}
}  // namespace

ReportFiles write_reports(const std::string& dir, const nlohmann::json& report, const ReportOptions& options) {
  const fs::path root(dir);
  const fs::path plots_dir = root / "plots";
  std::error_code ec;
  fs::create_directories(plots_dir, ec);
  if (ec) throw std::runtime_error("cannot create report directory '" + plots_dir.string() + "': " + ec.message());

  report::Document doc;
  const report::Gnuplot gnuplot(options.gnuplot, plots_dir.string());
  report::Context c{doc, gnuplot, ""};
  const std::string job = report::text(report, "job_name");
  const std::string title = !options.title.empty() ? options.title
                                                   : "Calibration report" + (job.empty() ? std::string() : ": " + job);
  doc.heading(1, title);
  doc.facts("summary", report::fit_report_summary(report));
  if (!gnuplot.available()) doc.paragraph("Plots are missing: " + gnuplot.unavailable_reason() + ". The tables are complete.");

  report::summary_section(c, report);
  report::parameter_section(c, report);
  report::identifiability_section(c, report);
  report::correlation_section(c, report);
  report::data_section(c, report);
  report::residual_section(c, report);
  report::history_section(c, report);
  report::stage_section(c, report);
  report::emulator_section(c, report);
  report::failure_section(c, report);
  report::sensitivity_section(c, report);
  report::diagnosis_section(c, report::field(report, "diagnosis"));
  report::before_after_section(c, report::field(report, "before_after"));
  report::closing_note(c, report);

  ReportFiles files;
  files.markdown = (root / "report.md").string();
  files.html = (root / "report.html").string();
  std::size_t missing = 0;
  for (const auto& b : doc.blocks())
    for (const auto& p : b.plots) {
      if (!p.svg.empty()) files.plots.push_back((plots_dir / (p.name + ".svg")).string());
      else if (files.plots_missing.empty()) files.plots_missing = p.missing, ++missing;
      else ++missing;
    }
  if (missing > 1) files.plots_missing = std::to_string(missing) + " plots missing; first: " + files.plots_missing;
  write_text(files.markdown, doc.markdown());
  write_text(files.html, doc.html(title));
  return files;
}

ReportFiles write_reports_from_directory(const std::string& dir, const ReportOptions& options) {
  const fs::path root(dir);
  nlohmann::json report;
  if (fs::exists(root / "fit.json")) report = read_json(root / "fit.json");
  else if (fs::exists(root / "report.json")) report = read_json(root / "report.json");
  for (const char* extra : {"sensitivity", "diagnosis", "before_after"}) {
    const fs::path p = root / (std::string(extra) + ".json");
    if (fs::exists(p)) report[extra] = read_json(p);
  }
  if (report.is_null())
    throw std::runtime_error("'" + dir + "' holds none of fit.json, report.json, sensitivity.json, diagnosis.json, "
                             "before_after.json: nothing to report");
  return write_reports(dir, report, options);
}

}  // namespace tilth::calibration
