// `tilth import`'s converter (data/csv_import.hpp): committed data sets written out as CSV come
// back with the same points, values and σ; laboratory units convert to SI and units of another
// dimension are refused; every bad input is ONE fault naming the file, the line and the column.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <set>
#include <string>

#include "tilth/calibration/data/csv_import.hpp"
#include "tilth/calibration/data/dataset.hpp"
#include "tilth/calibration/data/unit_conversion.hpp"
#include "tilth/calibration/reproduce/sha256.hpp"

using namespace tilth::calibration;
namespace fs = std::filesystem;

namespace {

std::string exact(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// The data set as a CSV in SI: one row per (expanded) point, a column per covariate and per
// observable with its σ; a row leaves the other observables' cells (and a missing covariate, the
// series axis of a scalar point) empty. Written here independently of the importer.
std::string to_csv(const DataSet& d) {
  std::set<std::string> covariates, observables;
  for (const auto& p : d.points) {
    observables.insert(p.observable);
    for (const auto& [k, v] : p.covariates) covariates.insert(k);
  }
  std::string text = "# " + d.name + " written back as CSV\n";
  std::string header;
  for (const auto& c : covariates) header += (header.empty() ? "" : ",") + c + " [" + d.units.at(c) + "]";
  for (const auto& o : observables) header += "," + o + " [" + d.units.at(o) + "]," + o + "_sigma";
  text += header + "\n";
  for (const auto& p : d.points) {
    std::string row;
    bool first = true;
    for (const auto& c : covariates) {
      row += (first ? "" : ",") + (p.covariates.count(c) ? exact(p.covariates.at(c)) : std::string());
      first = false;
    }
    for (const auto& o : observables) row += o == p.observable ? "," + exact(p.value) + "," + exact(p.sigma) : ",,";
    text += row + "\n";
  }
  return text;
}

CsvImportOptions options(const std::string& kind) {
  CsvImportOptions o;
  o.kind = kind;
  o.source = "test: written from a committed data set";
  return o;
}

// The one fault an import of `text` stops at.
Fault fault_of(const std::string& text, const CsvImportOptions& o, const std::string& file = "lab.csv") {
  try {
    import_csv(text, file, o);
  } catch (const InputError& e) {
    EXPECT_EQ(e.faults().size(), 1u) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one line: " << e.what();
    return e.faults().front();
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return {};
}

const std::string kBin = "speed_m_s,depth_m,draft_N,draft_N_sigma\n";

}  // namespace

TEST(CsvImport, CommittedDataSetsComeBackWithTheSamePoints) {
  const fs::path root = fs::path(TILTH_SOURCE_DIR) / "experiments_data";
  // A soil bin over two covariates; a shear box with scalar peaks beside displacement series; a
  // shear box of several observables per normal stress.
  for (const char* rel : {"examples/soil_bin_analytic.json", "examples/shear_box_analytic.json", "reference/standin_shear_box.json",
                          "reference/standin_triaxial.json"}) {
    SCOPED_TRACE(rel);
    if (!fs::exists(root / rel)) {
      ADD_FAILURE() << "missing committed data set " << rel;
      continue;
    }
    const DataSet original = load_dataset((root / rel).string());
    const std::string text = to_csv(original);
    const nlohmann::json doc = import_csv(text, "back.csv", options(original.kind));
    EXPECT_TRUE(validate_dataset(doc, "back.json").empty());
    const DataSet back = dataset_from_json(doc, "back.json");
    ASSERT_EQ(back.points.size(), original.points.size()) << text;
    for (std::size_t i = 0; i < back.points.size(); ++i) {
      const auto& a = original.points[i];
      const auto& b = back.points[i];
      EXPECT_EQ(b.observable, a.observable) << i;
      EXPECT_EQ(b.value, a.value) << i;  // SI in, SI out: bit for bit
      EXPECT_EQ(b.sigma, a.sigma) << i;
      EXPECT_EQ(b.covariates, a.covariates) << i;
      EXPECT_EQ(b.series_axis, a.series_axis) << i;
    }
    EXPECT_EQ(back.kind, original.kind);
    EXPECT_EQ(back.provenance.type, "measured");
    EXPECT_EQ(back.provenance.source, "test: written from a committed data set");
    EXPECT_EQ(back.provenance.raw.at("imported_from"), "back.csv");
    EXPECT_EQ(back.provenance.raw.at("csv_sha256"), sha256_hex(text));
    EXPECT_EQ(back.provenance.raw.at("csv_notes").at(0), original.name + " written back as CSV");
    EXPECT_EQ(back.name, "back");
  }
}

TEST(CsvImport, SeriesRowsBecomeOneSeriesPerCurve) {
  // Two curves (σn 10 and 20 kPa) along displacement in mm, and a peak row with the axis empty.
  const std::string text =
      "normal_stress_Pa [kPa],displacement_m [mm],shear_stress_Pa [kPa],shear_stress_Pa_sigma [Pa],peak_shear_Pa [kPa],peak_shear_Pa_sigma [kPa]\n"
      "10,1,4.4,90,,\n"
      "10,2,7.2,140,,\n"
      "20,1,6.6,130,,\n"
      "10,,,,9.46,0.19\n"
      "20,2,11.5,230,,\n";
  const nlohmann::json doc = import_csv(text, "curves.csv", options("shear_box"));
  ASSERT_EQ(doc.at("points").size(), 3u) << doc.dump(1);
  const auto& c10 = doc.at("points")[0];
  EXPECT_EQ(c10.at("observable"), "shear_stress_Pa");
  EXPECT_EQ(c10.at("covariates").at("normal_stress_Pa"), 10000.0);
  EXPECT_EQ(c10.at("series").at("axis"), "displacement_m");
  EXPECT_EQ(c10.at("series").at("x"), nlohmann::json({0.001, 0.002}));
  EXPECT_EQ(c10.at("series").at("values"), nlohmann::json({4400.0, 7200.0}));
  EXPECT_EQ(c10.at("series").at("sigma"), nlohmann::json({90.0, 140.0}));
  EXPECT_EQ(doc.at("points")[1].at("series").at("values"), nlohmann::json({6600.0, 11500.0}));
  EXPECT_EQ(doc.at("points")[2].at("observable"), "peak_shear_Pa");
  EXPECT_EQ(doc.at("points")[2].at("value"), 9460.0);
  EXPECT_EQ(doc.at("points")[2].at("sigma"), 190.0);
  EXPECT_EQ(doc.at("units").at("displacement_m"), "m");
  // One simulation per curve: the loader gives the samples their axis, the same request covariates.
  const DataSet d = dataset_from_json(doc, "curves.json");
  ASSERT_EQ(d.points.size(), 5u);
  EXPECT_EQ(d.points[1].series_axis, "displacement_m");
}

TEST(CsvImport, LaboratoryUnitsConvertToSi) {
  // Expected values by hand: 7.2 km/h = 2 m/s, 250 mm = 0.25 m, 1.5 kN = 1500 N, and the σ
  // column without a unit is in its value column's kN: 0.03 kN = 30 N.
  const nlohmann::json a = import_csv("speed_m_s [km/h],depth_m [mm],draft_N [kN],draft_N_sigma\n7.2,250,1.5,0.03\n",
                                      "a.csv", options("soil_bin"));
  const auto& p = a.at("points")[0];
  EXPECT_EQ(p.at("covariates").at("speed_m_s"), 2.0);
  EXPECT_EQ(p.at("covariates").at("depth_m"), 0.25);
  EXPECT_EQ(p.at("value"), 1500.0);
  EXPECT_EQ(p.at("sigma"), 30.0);
  EXPECT_EQ(a.at("units"), nlohmann::json({{"speed_m_s", "m/s"}, {"depth_m", "m"}, {"draft_N", "N"}}));
  EXPECT_EQ(a.at("provenance").at("csv_columns").at("draft_N_sigma").at("unit"), "kN");
  // 2.88 km/h is written 0.8 m/s (not 0.7999999999999999), 0.142992 kN is 142.992 N.
  const nlohmann::json t = import_csv("speed_m_s [km/h],draft_N [kN],draft_N_sigma [N]\n2.88,0.142992,2.87\n",
                                      "t.csv", options("soil_bin"));
  EXPECT_EQ(t.at("points")[0].at("covariates").at("speed_m_s"), 0.8);
  EXPECT_EQ(t.at("points")[0].at("value"), 142.992);
  EXPECT_EQ(t.at("points")[0].at("sigma"), 2.87);

  // Headers of another name, mapped by --column, units by --unit; % strain, MPa, an ignored column.
  CsvImportOptions o = options("triaxial");
  o.columns = {{"confining_Pa", "sigma3"}, {"peak_deviator_Pa", "q_peak"}, {"peak_deviator_Pa_sigma", "dq"}};
  o.units = {{"confining_Pa", "kPa"}, {"peak_deviator_Pa", "MPa"}, {"peak_deviator_Pa_sigma", "kPa"}};
  o.ignore = {"operator"};
  const nlohmann::json x = import_csv("sigma3,q_peak,dq,operator\n50,0.125,2.5,JS\n", "x.csv", o);
  EXPECT_EQ(x.at("points")[0].at("covariates").at("confining_Pa"), 50000.0);
  EXPECT_EQ(x.at("points")[0].at("value"), 125000.0);
  EXPECT_EQ(x.at("points")[0].at("sigma"), 2500.0);
  EXPECT_EQ(x.at("provenance").at("csv_columns").at("confining_Pa").at("header"), "sigma3");
  const nlohmann::json s = import_csv("confining_Pa,axial_strain [%],deviator_Pa,deviator_Pa_sigma\n5e4,0.5,1e5,2e3\n5e4,1,1.5e5,3e3\n",
                                      "s.csv", options("triaxial"));
  EXPECT_EQ(s.at("points")[0].at("series").at("x"), nlohmann::json({0.005, 0.01}));

  // The factors themselves, against their definitions.
  EXPECT_EQ(conversion_to("Pa", "kN/m²")->to_si(2.0), 2000.0);
  EXPECT_EQ(conversion_to("Pa", "bar")->to_si(1.0), 1e5);
  EXPECT_EQ(conversion_to("m", "cm")->to_si(25.0), 0.25);
  EXPECT_EQ(conversion_to("Pa/m", "kPa/mm")->to_si(1.0), 1e6);
  EXPECT_EQ(conversion_to("N", "mN")->to_si(1500.0), 1.5);
  EXPECT_FALSE(conversion_to("N", "kPa"));
  EXPECT_EQ(canonical_of_unit("km/h"), "m/s");
}

TEST(CsvImport, AUnitOfAnotherDimensionIsRefusedAtItsColumn) {
  Fault f = fault_of("speed_m_s,draft_N [kPa],draft_N_sigma\n1,2,3\n", options("soil_bin"));
  EXPECT_EQ(f.to_string().rfind("lab.csv: line 1, column 2 (draft_N [kPa]): ", 0), 0u) << f.to_string();
  EXPECT_NE(f.message.find("'kPa' is a unit of Pa, but draft_N is in N"), std::string::npos) << f.message;
  EXPECT_NE(f.message.find("kN"), std::string::npos) << "the accepted units are listed: " << f.message;
  f = fault_of("speed_m_s [furlong/fortnight],draft_N,draft_N_sigma\n1,2,3\n", options("soil_bin"));
  EXPECT_EQ(f.field, "line 1, column 1 (speed_m_s [furlong/fortnight])");
  EXPECT_NE(f.message.find("unknown unit"), std::string::npos) << f.message;
  // By flag, too, and two different units for one column are refused.
  CsvImportOptions o = options("soil_bin");
  o.units = {{"depth_m", "kN"}};
  f = fault_of("depth_m,draft_N,draft_N_sigma\n1,2,3\n", o);
  EXPECT_EQ(f.field, "line 1, column 1 (depth_m)");
  EXPECT_NE(f.message.find("'kN' is a unit of N, but depth_m is in m"), std::string::npos) << f.message;
  o.units = {{"draft_N", "N"}};
  f = fault_of("depth_m,draft_N [kN],draft_N_sigma\n1,2,3\n", o);
  EXPECT_EQ(f.field, "line 1, column 2 (draft_N [kN])");
  EXPECT_NE(f.message.find("two units"), std::string::npos) << f.message;
}

TEST(CsvImport, EachBadInputIsOneFaultAtItsLineAndColumn) {
  struct Case {
    std::string what, text, field, message;
  };
  const std::vector<Case> cases = {
      {"empty file", "", "line 1", "empty file"},
      {"only notes", "# a note\n\n", "line 2", "no header row"},
      {"header only", kBin, "line 1", "no data rows"},
      {"missing σ column", "speed_m_s,draft_N\n1,2\n", "line 1", "no column draft_N_sigma"},
      {"σ without its value", "speed_m_s,draft_N_sigma\n1,2\n", "line 1, column 2 (draft_N_sigma)", "without its value column"},
      {"no observable", "speed_m_s,depth_m\n1,2\n", "line 1", "no observable column"},
      {"unknown header", "speed_m_s,sped,draft_N,draft_N_sigma\n1,1,2,3\n", "line 1, column 2 (sped)", "--ignore 'sped'"},
      {"semicolons", "speed_m_s;draft_N;draft_N_sigma\n1;2,5;3\n", "line 1, column 1 (speed_m_s;draft_N;draft_N_sigma)",
       "separated by commas"},
      {"duplicate column", "speed_m_s,draft_N,draft_N_sigma,speed_m_s\n1,2,3,4\n", "line 1, column 4 (speed_m_s)", "a second column"},
      {"non-numeric cell", kBin + "1,0.25,2,3\n1.5,abc,2,3\n", "line 3, column 2 (depth_m)", "'abc' is not a number"},
      {"not finite", kBin + "1,0.25,nan,3\n", "line 2, column 3 (draft_N)", "'nan' is not a number"},
      {"empty covariate", kBin + "1,,2,3\n", "line 2, column 2 (depth_m)", "empty cell"},
      {"too few cells", kBin + "1,0.25,2,3\n1,0.25,2\n", "line 3, column 4 (draft_N_sigma)", "the row ends after 3 cells"},
      {"too many cells", kBin + "1,0.25,2,3,4\n", "line 2, column 5", "the row has 5 cells"},
      {"value without σ", kBin + "1,0.25,2,\n", "line 2, column 4 (draft_N_sigma)", "every value needs σ > 0"},
      {"σ without value", kBin + "1,0.25,,3\n", "line 2, column 3 (draft_N)", "leave both empty"},
      {"σ not positive", kBin + "1,0.25,2,0\n", "line 2, column 4 (draft_N_sigma)", "expected σ > 0"},
      {"no value in a row", kBin + "1,0.25,2,3\n1,0.25,,\n", "line 3", "no observable value"},
      {"unclosed quote", kBin + "1,\"0.25,2,3\n", "line 2, column 2", "unclosed quote"},
      {"bad bracket", "speed_m_s [m/s,draft_N,draft_N_sigma\n1,2,3\n", "line 1, column 1 (speed_m_s [m/s)", "NAME [UNIT]"},
      {"decreasing curve", "normal_stress_Pa,displacement_m,shear_stress_Pa,shear_stress_Pa_sigma\n1e4,0.002,5,1\n1e4,0.001,4,1\n",
       "line 3, column 2 (displacement_m)", "is not above 0.002"},
      // Line numbers count every line of the file, notes and blank lines included.
      {"after notes", "# lab A\n# rig 2\n" + kBin + "\n1,0.25,x,3\n", "line 5, column 3 (draft_N)", "'x' is not a number"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    const Fault f = fault_of(c.text, options("soil_bin"), "lab.csv");
    EXPECT_EQ(f.file, "lab.csv");
    EXPECT_EQ(f.field, c.field) << f.to_string();
    EXPECT_NE(f.message.find(c.message), std::string::npos) << f.to_string();
  }
}

TEST(CsvImport, FlagsAndOptionsAreChecked) {
  CsvImportOptions o = options("soil_bin");
  o.columns = {{"draft_N", "Fx"}};
  Fault f = fault_of(kBin + "1,2,3,4\n", o);
  EXPECT_EQ(f.field, "line 1");
  EXPECT_NE(f.message.find("no column 'Fx' (--column draft_N=Fx)"), std::string::npos) << f.message;
  o.columns = {{"drfat_N", "Fx"}};
  f = fault_of(kBin + "1,2,3,4\n", o);
  EXPECT_EQ(f.field, "--column drfat_N=Fx");
  o = options("soil_bin");
  o.source = "";
  EXPECT_EQ(fault_of(kBin + "1,2,3,4\n", o).field, "--source");
  o = options("soil_box");
  EXPECT_EQ(fault_of(kBin + "1,2,3,4\n", o).field, "--kind");
  o = options("soil_bin");
  o.ignore = {"operator"};
  EXPECT_NE(fault_of(kBin + "1,2,3,4\n", o).message.find("no column 'operator' (--ignore)"), std::string::npos);

  EXPECT_EQ(parse_assignments({"draft_N=Fx", "depth_m=d [mm]"}, "--column"),
            (std::map<std::string, std::string>{{"draft_N", "Fx"}, {"depth_m", "d [mm]"}}));
  for (const std::vector<std::string>& bad : {std::vector<std::string>{"draft_N"}, {"=Fx"}, {"draft_N="}, {"a=1", "a=2"}})
    EXPECT_THROW(parse_assignments(bad, "--unit"), InputError) << bad.front();
}

TEST(CsvImport, SpreadsheetExportsRead) {
  // A byte-order mark, CRLF line ends, quoted cells and spaces around cells, as spreadsheets write.
  const std::string text = "\xEF\xBB\xBF\"speed_m_s [km/h]\" , depth_m,draft_N [kN],draft_N_sigma\r\n 3.6 ,\"0.25\",1.5,0.03\r\n";
  const nlohmann::json d = import_csv(text, "excel.csv", options("soil_bin"));
  ASSERT_EQ(d.at("points").size(), 1u);
  EXPECT_EQ(d.at("points")[0].at("covariates").at("speed_m_s"), 1.0);
  EXPECT_EQ(d.at("points")[0].at("covariates").at("depth_m"), 0.25);
  EXPECT_EQ(d.at("points")[0].at("value"), 1500.0);
}
