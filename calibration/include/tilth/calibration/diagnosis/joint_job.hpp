#pragma once
// The job that tests or adds a candidate: ONE joint stage over all data sets, freeing every
// parameter that was free in any stage of the fit (started at θ̂) plus the candidate's parameters
// (started at `effect_starts`, clamped into their bounds). A held parameter keeps its prior.
// `tilth diagnose --add` refits it; the diagnosis through designs fits it on an emulator
// (design_test.hpp), so the two issue the same runs and the run store serves the second.
#include <vector>

#include "tilth/calibration/effects/effect.hpp"
#include "tilth/calibration/fit/fit_result.hpp"
#include "tilth/calibration/fit/job.hpp"

namespace tilth::calibration {

Job joint_job(const Job& job, const FitResult& fit, const Effect& effect, const std::vector<double>& effect_starts);

}  // namespace tilth::calibration
