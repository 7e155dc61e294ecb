#pragma once
// `tilth import CSV --kind KIND --source TEXT --out DATA.json`: a user's measurements, one row per
// test, turned into a data set of the schema in experiments_data/README.md with provenance
// "measured". The format (docs/commands/import.md):
//   - '#' lines before the header are notes, copied to provenance.csv_notes; blank lines skipped.
//   - The header names each column "NAME [UNIT]" or "NAME": NAME an observable or covariate of
//     the names table (draft_N, speed_m_s, ...), or "<observable>_sigma" for its standard
//     uncertainty; UNIT any unit of that quantity's dimension (kN, kPa, mm, km/h, %), converted to
//     SI. Without a unit a value column is in the canonical unit and a σ column in its value
//     column's unit. Other headers are mapped with `columns` (--column NAME=HEADER), units given
//     with `units` (--unit NAME=UNIT), columns left out with `ignore` (--ignore HEADER).
//   - Every observable column needs its σ column. A row may leave an observable's value and σ
//     both empty (not measured in that test); covariate cells must hold numbers.
//   - A displacement_m or axial_strain column is a series axis: the rows that agree on the other
//     covariates form one series per observable (one simulation answers the whole curve), in
//     increasing order of the axis. A row with that cell empty gives scalar points (a peak beside
//     its curve).
// Any fault stops the import with ONE InputError "FILE: line L, column C (HEADER): what was expected".
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace tilth::calibration {

struct CsvImportOptions {
  std::string kind;         // shear_box | triaxial | soil_bin
  std::string source;       // provenance.source: lab, date, operator, instrument (required)
  std::string name;         // data-set name ("" = the CSV file stem)
  std::string description;  // optional
  std::map<std::string, std::string> columns;  // NAME (or NAME_sigma) → the CSV header of its column
  std::map<std::string, std::string> units;    // NAME (or NAME_sigma) → the unit its column is in
  std::vector<std::string> ignore;             // CSV headers to leave out
  std::string command;      // the command line recorded in the provenance ("" = not recorded)
};

// The data-set document from CSV text; `file` names the CSV in messages and in the provenance.
// The result passes validate_dataset. Throws InputError (one fault) on any bad input.
nlohmann::json import_csv(const std::string& text, const std::string& file, const CsvImportOptions& options);
// Reads `path` (InputError naming it when unreadable) and imports it.
nlohmann::json import_csv_file(const std::string& path, const CsvImportOptions& options);

// "NAME=VALUE" strings of a repeated flag as a map; throws InputError naming `flag` and the
// string when one has no '=' or an empty side, or a NAME is given twice.
std::map<std::string, std::string> parse_assignments(const std::vector<std::string>& items, const std::string& flag);

}  // namespace tilth::calibration
