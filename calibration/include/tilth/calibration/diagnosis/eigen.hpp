#pragma once
// Eigen/Dense for the diagnosis code. g++ 12 with -march=native (AVX-512) reports false
// -Wmaybe-uninitialized warnings inside Eigen's GEMM packing kernels (GCC bug 105593), which
// -Werror would turn into a build failure; they are silenced for Eigen's code only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <Eigen/Dense>
#pragma GCC diagnostic pop
