// `tilth import CSV --kind KIND --source TEXT --out DATA.json`: a user's measurements (CSV, one
// row per test) as a data set with provenance "measured". Format and options:
// docs/commands/import.md; the conversion is calibration's (data/csv_import.hpp).
#include <filesystem>
#include <iostream>
#include <string>

#include "command.hpp"
#include "tilth/calibration/data/csv_import.hpp"
#include "tilth/calibration/fit/fit_result.hpp"
#include "tilth/calibration/reproduce/synthesize.hpp"

namespace {

using namespace tilth::calibration;

struct Args {
  std::string csv, out;
  CsvImportOptions options;
  std::vector<std::string> columns, units;
  bool quiet = false;
};

// The command line as typed (program name normalised): the provenance says how the file was made.
std::string command_line(const Args& a) {
  auto quoted = [](const std::string& s) {
    if (s.find_first_of(" \t\"'$\\") == std::string::npos && !s.empty()) return s;
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
  };
  std::string c = "tilth import " + quoted(a.csv) + " --kind " + a.options.kind + " --source " + quoted(a.options.source);
  if (!a.options.name.empty()) c += " --name " + quoted(a.options.name);
  if (!a.options.description.empty()) c += " --description " + quoted(a.options.description);
  for (const auto& m : a.columns) c += " --column " + quoted(m);
  for (const auto& u : a.units) c += " --unit " + quoted(u);
  for (const auto& i : a.options.ignore) c += " --ignore " + quoted(i);
  return c + " --out " + quoted(a.out);
}

int run(Args a) {
  a.options.columns = parse_assignments(a.columns, "--column");
  a.options.units = parse_assignments(a.units, "--unit");
  a.options.command = command_line(a);
  const nlohmann::json doc = import_csv_file(a.csv, a.options);
  const auto parent = std::filesystem::path(a.out).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  write_file_atomically(a.out, dataset_file_text(doc));
  if (!a.quiet) {
    std::size_t samples = 0;
    for (const auto& p : doc.at("points")) samples += p.contains("series") ? p.at("series").at("x").size() : 1;
    std::cerr << "tilth import: " << a.out << ": " << doc.at("points").size() << " entries (" << samples
              << " values) from " << a.csv << "; provenance type measured\n";
  }
  return 0;
}

const tilth::app::Registration reg{
    {"import", "Turn a CSV of measurements into a data set (provenance: measured)", [](CLI::App& sub) {
       auto a = std::make_shared<Args>();
       sub.add_option("csv", a->csv, "Read this CSV file: a header row \"NAME [UNIT],...\", then one row per test")
           ->required()
           ->check(CLI::ExistingFile);
       sub.add_option("--kind", a->options.kind, "Make a data set of this kind: soil_bin, shear_box or triaxial")->required();
       sub.add_option("--source", a->options.source,
                      "Record where the measurements come from (laboratory, date, operator, instrument) as provenance.source")
           ->required();
       sub.add_option("--out", a->out, "Write the data set (JSON) to this file")->required();
       sub.add_option("--name", a->options.name, "Name the data set (default: the CSV file stem)");
       sub.add_option("--description", a->options.description, "Describe the data set in this text");
       sub.add_option("--column", a->columns, "Read NAME from the CSV column HEADER, as NAME=HEADER (repeatable)")
           ->allow_extra_args(false);
       sub.add_option("--unit", a->units, "Read NAME's column in UNIT and convert it to SI, as NAME=UNIT (repeatable)")
           ->allow_extra_args(false);
       sub.add_option("--ignore", a->options.ignore, "Leave the CSV column HEADER out (repeatable)")
           ->allow_extra_args(false);
       sub.add_flag("--quiet", a->quiet, "Print no message on stderr");
       return [a] { return run(*a); };
     }}};

}  // namespace
