#pragma once
// Scenario files of kind "shear_box" and "triaxial" (run by `tilth simulate`): one test, or a
// series over normal / confining stresses and seeds. Strict JSON: unknown fields, wrong types and
// bad values are errors naming the file and the field. Schema: docs/solver.md, "Static test
// scenario files".
//
// Results (run_static_scenario): every run's curve as CSV (shear box: displacement_m,
// shear_stress_Pa, normal_stress_Pa, dilation_m; triaxial: axial_strain, deviator_Pa,
// volumetric_strain, lateral_stress_Pa) and a JSON with per-run observables, per-stress summaries
// and, for a shear box at two or more normal stresses, the σ–τ (Mohr–Coulomb) line on the peaks
// and on the residuals with 95% intervals.
//
// Error bars: with two or more seeds a stress's peak is the mean over seeds and its standard error
// the seed-to-seed one, sd/sqrt(n) ("se_source": "seeds"); with one seed it is the within-run
// standard error of shear_box.hpp ("se_source": "within_run"), which leaves out the larger
// packing-to-packing noise. The σ–τ line is a weighted least-squares fit whose standard errors are
// scaled by max(1, χ²/(n − 2)) (so scatter about the line beyond the stated errors widens them)
// and whose 95% intervals use Student's t with n − 2 degrees of freedom (n = 2: the normal 1.96).
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tilth/solver/scenarios/shear_box.hpp"
#include "tilth/solver/scenarios/triaxial.hpp"

namespace tilth::solver {

struct StaticScenario {
  std::string source;                 // file name (for messages)
  std::string kind;                   // "shear_box" or "triaxial"
  std::string name;
  ShearBoxSpec shear_box;             // kind "shear_box" (normal_stress set per run)
  TriaxialSpec triaxial;              // kind "triaxial" (confining set per run)
  std::vector<double> stresses;       // normal (shear box) or confining (triaxial) stresses [Pa]
  std::vector<std::uint64_t> seeds;   // one run per stress and seed
};

// True when the file's "kind" is "shear_box" or "triaxial".
bool is_static_scenario(const nlohmann::json& j);
// Throws std::invalid_argument "<source>: <field>: <problem>" (the test's own checks, e.g. the
// servo limit, are reported under the file name too).
StaticScenario parse_static_scenario(const nlohmann::json& j, const std::string& source);

// Two-sided 95% quantile of Student's t with `dof` degrees of freedom (dof <= 0: the normal 1.96).
double student_t95(int dof);

struct StaticRunSettings {
  std::string out_dir;   // empty: write no files
  int threads = 0;       // 0: as in the scenario
  bool with_series = false;  // include the curves in the returned JSON
};

// Runs every stress x seed; writes <out_dir>/<kind>_<stress>Pa_seed<seed>.csv and result.json;
// returns the result JSON. Progress and the σ–τ line go to `log` when given.
nlohmann::json run_static_scenario(const StaticScenario& sc, const StaticRunSettings& settings, std::ostream* log);

}  // namespace tilth::solver
