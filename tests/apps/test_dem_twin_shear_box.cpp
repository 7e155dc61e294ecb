// DEM twin test (issue 5), ctest label "slow": `tilth synthesize` makes shear-box data with the
// reduced-fidelity dem.shear_box at known E_c, pb_tau (pb_sigma tied to 2 pb_tau) and mu, with 2%
// noise (noise seed 11, model seed 7), then `tilth fit` recovers them by Levenberg–Marquardt from
// starts ~25% off. Each parameter must land within 5% of the truth AND its reported 95% interval
// must contain the truth. The spec and job are the benchmark's own files
// (tests/bench/dem_twin_shear_box/), so the script and this test cannot drift apart; the script
// takes another noise seed for robustness checks (measured: seeds 11, 12 and 13 all pass).
// Costs 147 DEM simulations (LM capped at 42 objective evaluations), about 2 min on two free
// cores, 3.5–4 min on one busy core. Figures per seed: docs/measurements.md, "DEM twin fit of the shear box".
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>

#include "cli_support.hpp"
#include "scratch_dir.hpp"

namespace fs = std::filesystem;

namespace {

fs::path fresh_dir() { return tilth::testing_support::scratch_dir("dem_twin"); }

}  // namespace

TEST(DemTwinShearBox, FitRecoversEcPbTauAndMuWithinFivePercentAndInsideTheirIntervals) {
  const fs::path bench = fs::path(TILTH_SOURCE_DIR) / "tests/bench/dem_twin_shear_box";
  const fs::path dir = fresh_dir();
  fs::copy_file(bench / "spec.json", dir / "spec.json");
  fs::copy_file(bench / "job.json", dir / "job.json");

  // Two threads: the DEM runs one thread per simulation in every batch of more than one, and
  // the figures are the same with --threads 1 (checked), so this only sets the wall time.
  const auto synth = cliapp::run_in("synthesize spec.json --out data.json --quiet --threads 2", dir);
  ASSERT_EQ(synth.status, 0) << synth.out << synth.err;
  const auto fit = cliapp::run_in("fit job.json --out fit --threads 2 --store none --quiet", dir);
  ASSERT_EQ(fit.status, 0) << fit.out << fit.err;

  // The truth is what the data were generated at, read from the spec, not from the fit.
  const auto spec = cliapp::read_json(dir / "spec.json");
  const auto& truth_json = spec.at("parameters");
  ASSERT_DOUBLE_EQ(truth_json.at("pb_sigma").get<double>(), 2.0 * truth_json.at("pb_tau").get<double>());
  const std::map<std::string, double> truth{{"E_c", truth_json.at("E_c").get<double>()},
                                            {"pb_tau", truth_json.at("pb_tau").get<double>()},
                                            {"mu", truth_json.at("mu").get<double>()}};

  const auto report = cliapp::read_json(dir / "fit" / "fit.json");
  EXPECT_EQ(report.at("failed_simulations").get<int>(), 0);
  const int simulations = report.at("simulations").get<int>();
  EXPECT_GT(simulations, 0);
  std::map<std::string, double> fitted;
  double pb_sigma = 0.0;
  for (const auto& p : report.at("parameters")) {
    const std::string name = p.at("name");
    if (name == "pb_sigma") {  // tied, checked below
      pb_sigma = p.at("value").get<double>();
      continue;
    }
    ASSERT_TRUE(truth.count(name)) << "unexpected free parameter " << name;
    const double t = truth.at(name), v = p.at("value").get<double>();
    const double lo = p.at("interval").at(0).get<double>(), hi = p.at("interval").at(1).get<double>();
    fitted[name] = v;
    std::cout << name << ": truth " << t << ", fit " << v << " (" << 100.0 * (v / t - 1.0) << "%), 95% [" << lo
              << ", " << hi << "]\n";
    EXPECT_TRUE(p.at("identified").get<bool>()) << name;
    EXPECT_LT(std::abs(v / t - 1.0), 0.05) << name << " fitted " << v << ", truth " << t;
    EXPECT_LE(lo, t) << name << " interval [" << lo << ", " << hi << "] misses the truth " << t;
    EXPECT_GE(hi, t) << name << " interval [" << lo << ", " << hi << "] misses the truth " << t;
  }
  ASSERT_EQ(fitted.size(), 3u);
  EXPECT_DOUBLE_EQ(pb_sigma, 2.0 * fitted.at("pb_tau"));  // the tie held through the fit
  std::cout << "simulations " << simulations << ", chi2 " << report.at("chi2").get<double>() << " on "
            << report.at("dof").get<int>() << " dof, fit wall " << report.at("wall_s").get<double>() << " s\n";
  ::testing::Test::RecordProperty("simulations", simulations);
}
