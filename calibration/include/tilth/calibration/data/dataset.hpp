#pragma once
// Experimental data sets (experiments_data/*.json); the schema is documented in
// docs/datasets.md. A series entry (τ vs displacement, deviator vs strain) is expanded on
// load into one DataPoint per sample, each carrying the series axis as a covariate, so the rest of
// the engine sees only scalar points.
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tilth/calibration/data/faults.hpp"

namespace tilth::calibration {

struct DataPoint {
  std::string observable;                 // NAMES.md observable, e.g. "draft_N"
  double value = 0.0;                     // measured value, SI
  double sigma = 0.0;                     // its standard uncertainty (> 0)
  std::map<std::string, double> covariates;  // NAMES.md covariates → value
  std::string series_axis;                // covariate along which this point was sampled ("" if scalar)
  std::string label;                      // optional: "points[3]" or "points[3].series[5]"
};

struct Provenance {
  std::string type;            // paper | measured | synthetic
  std::string source;
  nlohmann::json raw;          // the whole block as written (section, command, seed, noise, ...)
};

struct DataSet {
  std::string path;            // absolute path of the file
  std::string kind;            // shear_box | triaxial | soil_bin | points
  std::string name;            // "name" field, or the file stem
  Provenance provenance;
  std::map<std::string, std::string> units;  // name → unit as written
  nlohmann::json scenario;     // optional "scenario" block: fixed conditions (tool width, sizes, ...)
  std::vector<DataPoint> points;
};

// Every fault in a data-set JSON document (file is only used in messages).
std::vector<Fault> validate_dataset(const nlohmann::json& doc, const std::string& file);
// Parses and validates; throws InputError listing every fault (file + field) if any.
DataSet load_dataset(const std::string& path);
DataSet dataset_from_json(const nlohmann::json& doc, const std::string& file);
nlohmann::json dataset_to_json(const DataSet& d);

// Reads a JSON file; throws InputError naming the file if it cannot be read or parsed.
nlohmann::json read_json_file(const std::string& path);

}  // namespace tilth::calibration
