// Data-set schema: every fault is reported with file and field; series expand into points.
#include <gtest/gtest.h>

#include "test_fit_support.hpp"
#include "tilth/calibration/data/dataset.hpp"
#include "tilth/calibration/data/names.hpp"

using namespace tilth::calibration;
using namespace tilth::calibration::testing;

namespace {
nlohmann::json good() {
  return {{"kind", "soil_bin"},
          {"provenance", {{"type", "paper"}, {"source", "the paper"}, {"section", "3.9"}}},
          {"units", {{"draft_N", "N"}, {"speed_m_s", "m/s"}, {"depth_m", "m"}}},
          {"points",
           {{{"observable", "draft_N"}, {"value", 1500.0}, {"sigma", 30.0}, {"covariates", {{"speed_m_s", 0.8}, {"depth_m", 0.25}}}},
            {{"observable", "draft_N"}, {"value", 1700.0}, {"sigma", 30.0}, {"covariates", {{"speed_m_s", 2.1}, {"depth_m", 0.25}}}}}}};
}

// Writes `doc` (or raw text) to a file, loads it and returns the error text ("" if it loaded).
std::string load_error(const std::string& name, const std::string& text) {
  const auto dir = temp_dir("data_" + name);
  const auto path = (dir / (name + ".json")).string();
  std::ofstream(path) << text;
  try {
    load_dataset(path);
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << "message must name the file: " << e.what();
    return e.what();
  }
  return "";
}
}  // namespace

TEST(DataSet, GoodFileLoads) {
  EXPECT_EQ(load_error("good", good().dump()), "");
  const auto dir = temp_dir("data_good2");
  write_json(dir / "d.json", good());
  const DataSet d = load_dataset((dir / "d.json").string());
  ASSERT_EQ(d.points.size(), 2u);
  EXPECT_EQ(d.kind, "soil_bin");
  EXPECT_EQ(d.name, "d");
  EXPECT_DOUBLE_EQ(d.points[1].covariates.at("speed_m_s"), 2.1);
  EXPECT_EQ(d.provenance.type, "paper");
}

TEST(DataSet, MissingSigmaNamesField) {
  auto j = good();
  j["points"][1].erase("sigma");
  const auto e = load_error("nosigma", j.dump());
  EXPECT_NE(e.find("points[1].sigma"), std::string::npos) << e;
}

TEST(DataSet, NonPositiveSigmaRejected) {
  auto j = good();
  j["points"][0]["sigma"] = 0.0;
  const auto e = load_error("zerosigma", j.dump());
  EXPECT_NE(e.find("points[0].sigma"), std::string::npos) << e;
}

TEST(DataSet, NaNValueNamesField) {
  // A bare NaN token (not valid JSON, but some writers emit it) is reported at its field.
  std::string text = good().dump();
  const std::string from = "1700.0";
  text.replace(text.find(from), from.size(), "NaN");
  const auto e = load_error("nan", text);
  EXPECT_NE(e.find("points[1].value"), std::string::npos) << e;
  EXPECT_NE(e.find("NaN"), std::string::npos) << e;
  auto j = good();
  j["points"][0]["value"] = nullptr;  // what nlohmann writes for NaN
  const auto e2 = load_error("nan_null", j.dump());
  EXPECT_NE(e2.find("points[0].value"), std::string::npos) << e2;
}

TEST(DataSet, UnknownCovariateNamesField) {
  auto j = good();
  j["points"][0]["covariates"]["velocity"] = 1.0;
  const auto e = load_error("unknowncov", j.dump());
  EXPECT_NE(e.find("points[0].covariates.velocity"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown covariate"), std::string::npos) << e;
}

TEST(DataSet, UnitMismatchNamesField) {
  auto j = good();
  j["units"]["speed_m_s"] = "km/h";
  const auto e = load_error("unit", j.dump());
  EXPECT_NE(e.find("units.speed_m_s"), std::string::npos) << e;
  EXPECT_NE(e.find("mismatch"), std::string::npos) << e;
  // Equivalent spellings are accepted.
  EXPECT_EQ(normalise_unit("N·s/m"), normalise_unit("Ns/m"));
  EXPECT_EQ(normalise_unit("kg/m³"), normalise_unit("kg/m^3"));
  EXPECT_EQ(normalise_unit(""), "-");
}

TEST(DataSet, MissingProvenanceAndSyntheticFields) {
  auto j = good();
  j.erase("provenance");
  EXPECT_NE(load_error("noprov", j.dump()).find("provenance"), std::string::npos);
  j["provenance"] = {{"type", "synthetic"}, {"source", "x"}};
  const auto e = load_error("synth", j.dump());
  for (const char* f : {"provenance.command", "provenance.parameters", "provenance.seed", "provenance.noise"})
    EXPECT_NE(e.find(f), std::string::npos) << f << " in " << e;
  j["provenance"] = {{"type", "guess"}, {"source", "x"}};
  EXPECT_NE(load_error("badtype", j.dump()).find("provenance.type"), std::string::npos);
}

TEST(DataSet, CollectsAllFaultsAtOnce) {
  auto j = good();
  j["points"][0].erase("sigma");
  j["points"][1]["covariates"]["velocity"] = 1.0;
  j["units"]["draft_N"] = "kN";
  const auto faults = validate_dataset(j, "f.json");
  ASSERT_GE(faults.size(), 3u);
  std::string all;
  for (const auto& f : faults) {
    EXPECT_EQ(f.file, "f.json");
    all += f.field + "\n";
  }
  EXPECT_NE(all.find("points[0].sigma"), std::string::npos);
  EXPECT_NE(all.find("points[1].covariates.velocity"), std::string::npos);
  EXPECT_NE(all.find("units.draft_N"), std::string::npos);
}

TEST(DataSet, UnknownObservableAndMissingUnit) {
  auto j = good();
  j["points"][0]["observable"] = "draft_kN";
  j["units"].erase("depth_m");
  const auto e = load_error("obs", j.dump());
  EXPECT_NE(e.find("points[0].observable"), std::string::npos) << e;
  EXPECT_NE(e.find("units.depth_m"), std::string::npos) << e;
}

TEST(DataSet, SeriesExpandsIntoPoints) {
  nlohmann::json j = {{"kind", "shear_box"},
                      {"provenance", {{"type", "measured"}, {"source", "lab"}}},
                      {"units", {{"shear_stress_Pa", "Pa"}, {"normal_stress_Pa", "Pa"}, {"displacement_m", "m"}}},
                      {"points",
                       {{{"observable", "shear_stress_Pa"},
                         {"covariates", {{"normal_stress_Pa", 1e4}}},
                         {"series", {{"axis", "displacement_m"}, {"x", {0.001, 0.002, 0.004}}, {"values", {3e3, 5e3, 6e3}}, {"sigma", 100.0}}}}}}};
  const auto dir = temp_dir("data_series");
  write_json(dir / "s.json", j);
  const auto d = load_dataset((dir / "s.json").string());
  ASSERT_EQ(d.points.size(), 3u);
  EXPECT_EQ(d.points[2].series_axis, "displacement_m");
  EXPECT_DOUBLE_EQ(d.points[2].covariates.at("displacement_m"), 0.004);
  EXPECT_DOUBLE_EQ(d.points[2].covariates.at("normal_stress_Pa"), 1e4);
  EXPECT_DOUBLE_EQ(d.points[1].value, 5e3);
  EXPECT_DOUBLE_EQ(d.points[1].sigma, 100.0);
  // A series with a sigma array of the wrong length is a fault naming the field.
  j["points"][0]["series"]["sigma"] = {1.0, 2.0};
  const auto faults = validate_dataset(j, "s.json");
  ASSERT_FALSE(faults.empty());
  EXPECT_EQ(faults[0].field, "points[0].series.sigma");
}

TEST(DataSet, ShippedExamplesAreValid) {
  const fs::path dir = fs::path(TILTH_SOURCE_DIR) / "experiments_data" / "examples";
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".json") continue;
    const auto doc = read_json_file(e.path().string());
    if (!doc.contains("points")) continue;  // jobs are checked in test_fit_cli
    EXPECT_TRUE(validate_dataset(doc, e.path().string()).empty()) << e.path();
    ++n;
  }
  EXPECT_GE(n, 2);
}
