// `tilth diagnose` with a parameter held fixed with a stated range (held:NAME) on the analytic
// surrogate: soil-bin data from the baseline soil (bulk density 1700 kg/m³, 2% noise), a job that
// fits cohesion and holds the bulk density at 1500 in [1300, 2100]. The printed ranking and
// diagnosis.json put held:gamma_kg_m3 first with its marker; `--add best` refits it into
// DIR/add_held_gamma_kg_m3/ with an RMS whitened residual ≤ 1.5. Bad input: a held value outside
// its stated range (exit 2 naming the job file and parameters.NAME.bounds) and --add held:NAME of
// a parameter held without a range (exit 2 naming the field). A refit stretched to its bound names
// the runner-up.
#include <gtest/gtest.h>

#include "../calibration/test_diag_held_support.hpp"
#include "cli_support.hpp"

namespace fs = std::filesystem;

namespace {
using cliapp::CliRun;
using cliapp::read_json;
using cliapp::run;

std::string held_gamma_job(const fs::path& dir, double value, double lower, double upper) {
  const std::string data = diagtest::write_draft_data(dir, diagtest::soil(), 461);
  return diagtest::write_job_holding(dir, data, {"cohesion_Pa"}, {{"gamma_kg_m3", {value, lower, upper}}});
}
}  // namespace

TEST(DiagnoseHeldCli, HeldBulkDensityRanksFirstAndAddBestFreesIt) {
  diagtest::register_all();
  const fs::path dir = diagtest::temp_dir("cli_held");
  const fs::path out = dir / "fit";
  CliRun r = run("fit " + held_gamma_job(dir, 1500.0, 1300.0, 2100.0) + " --out " + out.string() +
                 " --threads 2 --store none --quiet");
  ASSERT_EQ(r.code, 0) << r.out;

  r = run("diagnose " + out.string() + " --threads 2 --no-store --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("held:gamma_kg_m3: held parameter gamma_kg_m3, held at 1500, range [1300, 2100]"),
            std::string::npos)
      << r.out;
  const auto d = read_json(out / "diagnosis.json");
  const auto& top = d.at("candidates").at(0);
  EXPECT_EQ(top.at("effect"), "held:gamma_kg_m3");
  EXPECT_EQ(top.at("kind"), "held_parameter");
  EXPECT_TRUE(top.at("significant").get<bool>());
  EXPECT_EQ(d.at("rules").at("family_size"), 5);

  r = run("diagnose " + out.string() + " --add best --threads 2 --no-store --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("--add best: held:gamma_kg_m3 (the diagnosis's first)"), std::string::npos) << r.out;
  const auto ba = read_json(out / "before_after.json");
  EXPECT_EQ(ba.at("effect"), "held:gamma_kg_m3");
  EXPECT_LE(ba.at("error_after").at("rms_whitened_residual").get<double>(), 1.5);
  EXPECT_TRUE(ba.at("stretched_to_limit").empty());
  EXPECT_TRUE(fs::exists(out / "add_held_gamma_kg_m3" / "fit.json"));

  // The next round: the bulk density is free in the refit, so it is no candidate any more.
  r = run("diagnose " + (out / "add_held_gamma_kg_m3").string() + " --threads 2 --no-store --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  for (const auto& c : read_json(out / "add_held_gamma_kg_m3" / "diagnosis.json").at("candidates"))
    EXPECT_NE(c.at("effect"), "held:gamma_kg_m3");
}

TEST(DiagnoseHeldCli, HeldValueOutsideItsRangeAndAddOfABareNumberAreErrors) {
  diagtest::register_all();
  const fs::path dir = diagtest::temp_dir("cli_held_bad");
  const std::string job = held_gamma_job(dir, 1500.0, 1600.0, 2100.0);
  CliRun r = run("fit " + job + " --out " + (dir / "out").string() + " --threads 2 --store none --quiet");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find(job + ": parameters.gamma_kg_m3.bounds"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("does not contain the held value 1500"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "out" / "fit.json"));

  // phi_deg is held as a bare number: no range, no candidate.
  const fs::path ok = dir / "ok";
  r = run("fit " + held_gamma_job(dir, 1700.0, 1300.0, 2100.0) + " --out " + ok.string() +
          " --threads 2 --store none --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  r = run("diagnose " + ok.string() + " --add held:phi_deg --threads 2 --no-store --quiet");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("parameters.phi_deg: 'held:phi_deg' is not a held-parameter candidate: it is held without "
                       "a range"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("held:gamma_kg_m3"), std::string::npos) << r.out;  // the candidates it has
  EXPECT_FALSE(fs::exists(ok / "before_after.json"));
}

// `--add EFFECT` whose refit ends on a bound: the CLI runs the diagnosis (the runner-up is its)
// and before_after.json names held:delta_deg as the alternative. On the analytic surrogate the
// tool friction scales tan δ, so a soil-tool angle held at 20° against the data's 3° asks for
// tool_mu_ratio ≈ 0.14, below its bound 0.2.
TEST(DiagnoseHeldCli, StretchedRefitNamesTheRunnerUp) {
  diagtest::register_all();
  const fs::path dir = diagtest::temp_dir("cli_held_stretched");
  auto truth = diagtest::soil();
  truth["delta_deg"] = 3.0;
  const std::string data = diagtest::write_draft_data(dir, truth, 462);
  const std::string job = diagtest::write_job_holding(dir, data, {"cohesion_Pa"}, {{"delta_deg", {20.0, 0.0, 35.0}}});
  const fs::path out = dir / "fit";
  CliRun r = run("fit " + job + " --out " + out.string() + " --threads 2 --store none --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  r = run("diagnose " + out.string() + " --add tool_friction --threads 2 --no-store --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("tool_mu_ratio ended on its lower bound 0.2: stretched to its limit; the runner-up held:delta_deg"),
            std::string::npos)
      << r.out;
  const auto ba = read_json(out / "add_tool_friction" / "before_after.json");
  EXPECT_EQ(ba.at("stretched_to_limit").at(0).at("name"), "tool_mu_ratio");
  EXPECT_EQ(ba.at("alternative"), "held:delta_deg");
}
