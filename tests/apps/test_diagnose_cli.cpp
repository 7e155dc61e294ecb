// `tilth diagnose DIR` and `tilth diagnose DIR --add EFFECT` end to end on the analytic surrogate:
// soil-bin data generated in the test with the damping line on (c0 = 30, c1 = −8, 2% noise); `tilth
// fit` without it misses; the diagnosis written to DIR ranks damping_line first, significant; the
// refit brings the RMS whitened residual to ≤ 1.5 with the drop within ×2 of the predicted one and
// writes the before/after files and the side-by-side report; diagnosing the refit's directory (the
// next round) finds nothing else missing. Bad input: unknown effect, no fit.
#include <gtest/gtest.h>

#include "../calibration/test_diag_support.hpp"
#include "cli_support.hpp"

namespace fs = std::filesystem;

namespace {
using cliapp::CliRun;
using cliapp::run;
using cliapp::read_json;

// Soil-bin data with the damping line on (c0 = 30, c1 = −8, 2% noise, `seed`) in `dir`, fitted
// without it by `tilth fit` into dir/fit (no store); returns that directory.
fs::path fit_undamped_baseline(const fs::path& dir, std::uint64_t seed) {
  auto truth = diagtest::soil();
  truth["damping_c0"] = 30.0;
  truth["damping_c1"] = -8.0;
  const std::string data = diagtest::write_draft_data(dir, truth, seed);
  const std::string job = diagtest::write_job(dir, data, {"gamma_kg_m3"});
  const fs::path out = dir / "fit";
  const CliRun r = run("fit " + job + " --out " + out.string() + " --threads 2 --store none --quiet");
  EXPECT_EQ(r.code, 0) << r.out;
  return out;
}
}  // namespace

TEST(DiagnoseCli, FitDiagnoseAddDampingLine) {
  diagtest::register_all();
  const fs::path dir = diagtest::temp_dir("cli");
  const fs::path out = fit_undamped_baseline(dir, 301);
  ASSERT_TRUE(fs::exists(out / "fit.json"));
  const auto fit = read_json(out / "fit.json");
  EXPECT_LT(fit.at("p_value").get<double>(), 1e-4) << "the undamped baseline must miss";

  CliRun r = run("diagnose " + out.string() + " --threads 2 --no-store --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto d = read_json(out / "diagnosis.json");
  EXPECT_EQ(d.at("format"), "tilth.diagnosis/1");
  const auto& top = d.at("candidates").at(0);
  EXPECT_EQ(top.at("effect"), "damping_line");
  EXPECT_EQ(top.at("rank"), 1);
  EXPECT_TRUE(top.at("significant").get<bool>());
  EXPECT_LT(top.at("p_value").get<double>(), 0.01);
  EXPECT_TRUE(fs::exists(out / "diagnosis.md"));

  r = run("diagnose " + out.string() + " --add damping_line --threads 2 --no-store --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto ba = read_json(out / "before_after.json");
  EXPECT_EQ(ba.at("format"), "tilth.before_after/1");
  EXPECT_EQ(ba.at("effect"), "damping_line");
  const double rms_after = ba.at("error_after").at("rms_whitened_residual").get<double>();
  EXPECT_LE(rms_after, 1.5) << ba.at("error_after");
  EXPECT_LT(rms_after, ba.at("error_before").at("rms_whitened_residual").get<double>());
  const double ratio = ba.at("drop").at("ratio").get<double>();
  EXPECT_GT(ratio, 0.5);
  EXPECT_LT(ratio, 2.0);
  EXPECT_TRUE(fs::exists(out / "add_damping_line" / "fit.json"));
  EXPECT_TRUE(fs::exists(out / "report.html"));

  // The next round: the refit's directory is a fit directory, so the user asks what is still
  // missing with the damping line in the model. The data have nothing else: no candidate is
  // significant, and the damping line is listed as in the model, not tested again.
  const fs::path refit = out / "add_damping_line";
  r = run("diagnose " + refit.string() + " --threads 2 --no-store --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto next = read_json(refit / "diagnosis.json");
  bool listed_in_model = false;
  for (const auto& c : next.at("candidates")) {
    if (c.at("effect") == "damping_line") {
      listed_in_model = true;
      EXPECT_EQ(c.at("status"), "in_model") << c;
      continue;
    }
    EXPECT_FALSE(c.at("significant").get<bool>()) << c.at("effect") << " after the planted effect was added";
  }
  EXPECT_TRUE(listed_in_model);

  // Bad input: an unknown effect and a directory with no finished fit are clear errors.
  r = run("diagnose " + out.string() + " --add no_such_effect --quiet");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("no_such_effect"), std::string::npos) << r.out;
  const fs::path empty = dir / "empty";
  fs::create_directories(empty);
  r = run("diagnose " + empty.string() + " --quiet");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("no finished fit"), std::string::npos) << r.out;
}

// `--store PATH`: the diagnosis reads and extends the store the fit ran on, wherever it is (a
// reproduction's OUT/diagnosis ran on OUT/store), and makes no DIR/store of its own.
TEST(DiagnoseCli, StoreOptionUsesTheGivenRunStore) {
  diagtest::register_all();
  const fs::path dir = diagtest::temp_dir("cli_store");
  auto truth = diagtest::soil();
  truth["damping_c0"] = 30.0;
  const std::string data = diagtest::write_draft_data(dir, truth, 302);
  const std::string job = diagtest::write_job(dir, data, {"gamma_kg_m3"});
  const fs::path out = dir / "fit", store = dir / "elsewhere";
  CliRun r = run("fit " + job + " --out " + out.string() + " --threads 2 --store " + store.string() + " --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  auto entries = [&] {
    std::size_t n = 0;
    for (const auto& e : fs::recursive_directory_iterator(store)) n += e.is_regular_file();
    return n;
  };
  const std::size_t before = entries();
  r = run("diagnose " + out.string() + " --threads 2 --store " + store.string() + " --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_FALSE(fs::exists(out / "store"));
  EXPECT_GT(entries(), before) << "the sensitivity runs are stored beside the fit's";
  EXPECT_EQ(read_json(out / "diagnosis.json").at("candidates").at(0).at("effect"), "damping_line");
}

// Two effects added in one call: each is refitted from the same baseline and written to its own
// DIR/add_<effect>/; the comparison names the one whose refit reached the lower BIC on the tested
// rows (on damping-line data, the damping line), and DIR/before_after.json is that one's.
TEST(DiagnoseCli, TwoAddedEffectsAreRefittedAndComparedOnWhatTheRefitsReach) {
  diagtest::register_all();
  const fs::path dir = diagtest::temp_dir("cli_compare");
  const fs::path out = fit_undamped_baseline(dir, 303);
  ASSERT_TRUE(fs::exists(out / "fit.json"));
  const CliRun r = run("diagnose " + out.string() + " --add rolling_resistance --add damping_line --threads 2 --no-store --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(out / "add_damping_line" / "before_after.json"));
  EXPECT_TRUE(fs::exists(out / "add_rolling_resistance" / "before_after.json"));
  EXPECT_NE(r.out.find("The added effects compared"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("refitted, damping_line fits best"), std::string::npos) << r.out;
  const auto ba = read_json(out / "before_after.json");
  EXPECT_EQ(ba.at("effect"), "damping_line") << "the directory's before/after is the best refit's";
  const auto rolling = read_json(out / "add_rolling_resistance" / "before_after.json");
  EXPECT_LT(ba.at("drop").at("rows_weighted_ss_after").get<double>(),
            rolling.at("drop").at("rows_weighted_ss_after").get<double>());
}

// `--add best` refits the diagnosis's choice without the user naming it; with nothing significant
// (data from the baseline model itself) it says so and exits 2, adding nothing.
TEST(DiagnoseCli, AddBestRefitsTheDiagnosisChoiceAndRefusesWhenNothingIsSignificant) {
  diagtest::register_all();
  const fs::path dir = diagtest::temp_dir("cli_best");
  const fs::path out = fit_undamped_baseline(dir, 304);
  ASSERT_TRUE(fs::exists(out / "fit.json"));
  CliRun r = run("diagnose " + out.string() + " --add best --threads 2 --no-store --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("--add best: damping_line (the diagnosis's first)"), std::string::npos) << r.out;
  const auto dg = read_json(out / "diagnosis.json");
  const auto& settle = dg.at("rules").at("refit_to_settle");
  ASSERT_FALSE(settle.empty());
  EXPECT_EQ(settle.front(), "damping_line");
  const auto ba = read_json(out / "before_after.json");
  EXPECT_EQ(ba.at("effect"), "damping_line");
  for (const auto& e : settle) EXPECT_TRUE(fs::exists(out / ("add_" + e.get<std::string>()) / "before_after.json")) << e;

  const fs::path null_dir = diagtest::temp_dir("cli_best_null");
  const std::string data = diagtest::write_draft_data(null_dir, diagtest::soil(), 305);
  const std::string job = diagtest::write_job(null_dir, data, {"gamma_kg_m3"});
  const fs::path null_fit = null_dir / "fit";
  r = run("fit " + job + " --out " + null_fit.string() + " --threads 2 --store none --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  r = run("diagnose " + null_fit.string() + " --add best --threads 2 --no-store --quiet");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--add best: no registered effect is significant"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(null_fit / "before_after.json"));
}
