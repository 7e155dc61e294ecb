#pragma once
// One free parameter spec in a line, for tests that build parameter spaces by hand rather than
// from a job file.
#include "tilth/calibration/params/parameters.hpp"

namespace tilth::calibration::testing {

inline ParameterSpec make_spec(const char* name, double lo, double hi, Scale scale, double start) {
  ParameterSpec s;
  s.name = name;
  s.lower = lo;
  s.upper = hi;
  s.scale = scale;
  s.start = start;
  return s;
}

}  // namespace tilth::calibration::testing
