#pragma once
// `tilth synthesize SPEC.json --out FILE`: a synthetic data set from a model at stated parameters.
//
// Spec (JSON, "format": "tilth.synthesis_spec/1"; every other key is an error):
//   name         data-set name (default: the spec file stem)
//   description  optional text copied to the data set
//   kind         shear_box | triaxial | soil_bin | points (the data-set kind)
//   simulator    registered simulator name, e.g. "dem.soil_bin", "analytic.draft_effects"
//   scenario     fixed conditions (fidelity, sizes, tool, ...): becomes the data set's "scenario"
//   parameters   {name: value} incl. effect parameters (NAMES.md names)
//   points       [ {"covariates": {...}, "observables": ["draft_N", ...]}          scalar points
//                | {"covariates": {...}, "series": {"axis": "displacement_m",
//                                                   "x": [...], "observable": "shear_stress_Pa"}} ]
//   noise        {"relative": 0.02, "absolute": {"draft_N": 5.0}}: the measurement noise added,
//                σ_noise = sqrt((relative·|f|)² + absolute²) (at least one must be > 0);
//                "sigma_includes_model_se": false makes a point's σ the noise alone (default
//                true: σ = sqrt(σ_noise² + se_model²))
//   seed         seed of the measurement-noise generator (std::mt19937_64, normal draws in data order)
//   model_seeds  optional [s1, s2, ...]: the model's own seeds (packings); f = mean over them.
//                Default [seed]. With k > 1 seeds the model scatter se = sd/sqrt(k) (else the
//                simulator's own std_error) is added to the stated σ: σ = sqrt(σ_noise² + se²).
//   min_replicates optional, 2 to the number of model_seeds: how many of them must succeed for
//                a point, as in a fit's data-set entry (JobDataSet::min_replicates). A point then
//                is the mean of the seeds that succeeded (a DEM cut now and then finds no steady
//                state); the data set's provenance.replicates_dropped names each point that left
//                seeds out and why, and SynthesisResult::dropped says the same for the user.
//                Default: every seed must succeed, else the synthesis fails.
//
// The requests are built exactly as the fitting engine builds them (plan_requests of
// models/evaluate.hpp with the spec's scenario as the data set's scenario), so a fit at the true
// parameters sees the same model. All runs go to the executor as one batch (parallel, cached).
// Output: a data set in the data-set schema (docs/datasets.md) whose provenance block
// says type "synthetic" and records the command, the spec, parameters, seeds, noise and solver
// version. No time stamps: the same spec gives a byte-identical file.
#include <string>

#include <nlohmann/json.hpp>

#include "tilth/calibration/simulation.hpp"

namespace tilth::calibration {

struct SynthesisResult {
  nlohmann::json dataset;       // the data-set document
  std::size_t simulations = 0;  // requests issued (incl. cache hits)
  // One line per data-set point whose mean left model seeds out (min_replicates): the point, its
  // covariates and "seed S: why".
  std::vector<std::string> dropped;
};

// Validates the spec (every fault named "FILE: FIELD: problem", thrown as InputError) before any
// simulation runs. `spec_file` is used in messages and for the default name; `command` is the
// command line recorded in the provenance.
SynthesisResult synthesize(const nlohmann::json& spec, const std::string& spec_file, const std::string& command,
                           Executor& executor);

// The text written to a data-set file: dump(2) plus a final newline (the byte-exact format).
std::string dataset_file_text(const nlohmann::json& dataset);

}  // namespace tilth::calibration
