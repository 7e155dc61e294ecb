// Calls into both installed libraries: a χ² tail (calibration, Boost.Math underneath), a SHA-256
// (calibration, OpenSSL underneath) and the solver's version.
#include <cstdio>

#include "tilth/calibration/diagnosis/distributions.hpp"
#include "tilth/calibration/reproduce/sha256.hpp"
#include "tilth/solver/version.hpp"

int main() {
  std::printf("chi2_upper_tail(20, 2) = %.12g\n", tilth::calibration::chi2_upper_tail(20.0, 2.0));
  std::printf("sha256(abc) = %s\n", tilth::calibration::sha256_hex("abc").c_str());
  std::printf("solver version = %s\n", tilth::solver::version());
  return 0;
}
