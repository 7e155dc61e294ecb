// `tilth import` as a user meets it: the shipped example CSV becomes a data set that `tilth
// validate` accepts, that holds the points of the committed data set it was written from, and that
// the shipped job fits to the values that data set was generated at; a bad CSV is one error line
// naming file, line and column, exit 2, and no output file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "cli_support.hpp"
#include "tilth/calibration/data/dataset.hpp"

namespace fs = std::filesystem;

namespace {
using cliapp::run;
fs::path examples() { return fs::path(TILTH_SOURCE_DIR) / "experiments_data" / "examples"; }
// `tilth import CSV FLAGS --out OUT`.
cliapp::CliRun import(const fs::path& csv, const std::string& flags, const fs::path& out) {
  return run("import " + csv.string() + " " + flags + " --out " + out.string());
}
}  // namespace

TEST(ImportCli, ExampleCsvImportsValidatesAndFits) {
  const fs::path dir = cliapp::fresh_dir("import", "example");
  for (const char* f : {"soil_bin_draft.csv", "job_draft_csv.json"}) fs::copy_file(examples() / f, dir / f);
  // The command the job's description gives.
  const auto imp = import(dir / "soil_bin_draft.csv",
                          "--kind soil_bin --source 'illustrative example: the rows of soil_bin_analytic.json, not a measurement'",
                          dir / "soil_bin_draft.json");
  ASSERT_EQ(imp.code, 0) << imp.out;
  EXPECT_NE(imp.out.find("12 entries"), std::string::npos) << imp.out;
  const auto val = run("validate " + (dir / "soil_bin_draft.json").string() + " " + (dir / "job_draft_csv.json").string());
  EXPECT_EQ(val.code, 0) << val.out;
  EXPECT_NE(val.out.find("soil_bin_draft.json: ok (data set, 12 entries)"), std::string::npos) << val.out;
  EXPECT_NE(val.out.find("job_draft_csv.json: ok (job)"), std::string::npos) << val.out;

  // km/h, mm and kN converted back: the points of the file the CSV was written from, bit for bit.
  using tilth::calibration::load_dataset;
  const auto imported = load_dataset((dir / "soil_bin_draft.json").string());
  const auto source = load_dataset((examples() / "soil_bin_analytic.json").string());
  ASSERT_EQ(imported.points.size(), source.points.size());
  for (std::size_t i = 0; i < source.points.size(); ++i) {
    EXPECT_EQ(imported.points[i].value, source.points[i].value) << i;
    EXPECT_EQ(imported.points[i].sigma, source.points[i].sigma) << i;
    EXPECT_EQ(imported.points[i].covariates, source.points[i].covariates) << i;
  }
  EXPECT_EQ(imported.provenance.type, "measured");
  const auto doc = cliapp::read_json(dir / "soil_bin_draft.json");
  EXPECT_NE(doc["provenance"]["command"].get<std::string>().find("tilth import "), std::string::npos);
  EXPECT_NE(doc["provenance"]["csv_notes"][0].get<std::string>().find("NOT a measurement"), std::string::npos);

  // The job fits it: the intervals hold the values soil_bin_analytic.json was generated at.
  const auto fit = run("fit " + (dir / "job_draft_csv.json").string() + " --out " + (dir / "fit").string() + " --threads 2");
  ASSERT_EQ(fit.code, 0) << fit.out;
  const auto result = cliapp::read_json(dir / "fit" / "fit.json");
  const std::map<std::string, double> truth = {{"phi_deg", 28.0}, {"cohesion_Pa", 4000.0}, {"gamma_kg_m3", 1700.0}};
  int checked = 0;
  for (const auto& p : result["parameters"]) {
    const std::string name = p["name"];
    if (!truth.count(name)) continue;
    EXPECT_LE(p["interval"][0].get<double>(), truth.at(name)) << name;
    EXPECT_GE(p["interval"][1].get<double>(), truth.at(name)) << name;
    ++checked;
  }
  EXPECT_EQ(checked, 3);
}

TEST(ImportCli, BadCsvIsOneErrorLineWithFileLineAndColumn) {
  const fs::path dir = cliapp::fresh_dir("import", "bad");
  std::ofstream(dir / "bad.csv") << "# rig 2\nspeed_m_s [km/h],draft_N [kN],draft_N_sigma\n3.6,1.5,0.03\n7.2,1.6 kN,0.03\n";
  const auto r = import(dir / "bad.csv", "--kind soil_bin --source 'lab A'", dir / "out.json");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(r.out, "tilth: error: " + (dir / "bad.csv").string() +
                       ": line 4, column 2 (draft_N [kN]): '1.6 kN' is not a number; expected a finite number in kN\n");
  EXPECT_FALSE(fs::exists(dir / "out.json"));
  // A unit of another dimension given by flag, for a column mapped by flag.
  std::ofstream(dir / "mapped.csv") << "v,Fx,dFx\n1,2,0.1\n";
  const std::string mapping = "--kind soil_bin --source 'lab A' --column speed_m_s=v --column draft_N=Fx --column draft_N_sigma=dFx";
  const auto m = import(dir / "mapped.csv", mapping + " --unit draft_N=kPa", dir / "out.json");
  EXPECT_EQ(m.code, 2) << m.out;
  EXPECT_NE(m.out.find("mapped.csv: line 1, column 2 (Fx): 'kPa' is a unit of Pa, but draft_N is in N"), std::string::npos) << m.out;
  // Without --source the command refuses before reading anything.
  const auto s = import(dir / "mapped.csv", "--kind soil_bin", dir / "out.json");
  EXPECT_NE(s.code, 0);
  EXPECT_NE(s.out.find("--source"), std::string::npos) << s.out;
  EXPECT_FALSE(fs::exists(dir / "out.json"));
  // The mapping works once the unit is a force.
  const auto ok = import(dir / "mapped.csv", mapping + " --unit draft_N=kN --quiet", dir / "out.json");
  ASSERT_EQ(ok.code, 0) << ok.out;
  EXPECT_EQ(ok.out, "");
  const auto d = tilth::calibration::load_dataset((dir / "out.json").string());
  ASSERT_EQ(d.points.size(), 1u);
  EXPECT_EQ(d.points[0].value, 2000.0);
  EXPECT_EQ(d.points[0].sigma, 100.0);  // the σ column takes its value column's kN
}
