cmake_minimum_required(VERSION 3.25)
project(tilth VERSION 0.3.0 LANGUAGES C CXX)

# Release by default: the solver is the hot path of every calibration.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
include(GNUInstallDirs)  # CMAKE_INSTALL_INCLUDEDIR etc., used by the targets and the install rules

# ccache, when present, makes a rebuild of unchanged sources nearly free (scripts/build.sh sets
# CCACHE_BASEDIR so that clones in different folders share the cache).
find_program(TILTH_CCACHE ccache)
if(TILTH_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${TILTH_CCACHE})
endif()

# gold links a test executable in a quarter of GNU ld's time (0.23 s against 1.0 s, measured),
# and the suite has about a hundred of them. Linking does not change the generated code.
include(CheckLinkerFlag)
check_linker_flag(CXX "-fuse-ld=gold" TILTH_HAVE_GOLD)
if(TILTH_HAVE_GOLD)
  add_link_options(-fuse-ld=gold)
endif()

option(TILTH_WERROR "Treat warnings as errors (on in CI)" OFF)
option(TILTH_BUILD_TESTS "Build the GoogleTest suites" ON)
# The code generation is pinned, not the build machine's. GCC's choice of where to fuse a*b + c into
# one FMA depends on the tuning (for AMD Zen it avoids FMA chains: --param avoid-fma-max-bits), and
# the DEM is chaotic, so one rounding apart grows into another draw (docs/measurements.md): built with
# -march=native, the same source gave a reduced capillary soil bin 1% apart at 0.8 m/s on an Intel
# (Rocket Lake) and an AMD Zen machine, and the reproduction's refit 9.8% low at 1.1 m/s instead of 6.3%.
# The committed reference data were made on AMD Zen with -march=native; x86-64-v3 (AVX2 and FMA,
# every x86 server since 2015) tuned for znver3 reproduces them bit for bit on the Intel machine too
# (tests/apps/test_reproduce_reference.cpp). TILTH_NATIVE=ON trades that for the machine's own
# tuning: faster by a few per cent at most, and its results are that machine's alone.
option(TILTH_NATIVE "Tune for the build machine (-march=native); results then differ between machines" OFF)
set(TILTH_ARCH_FLAGS "-march=x86-64-v3 -mtune=znver3" CACHE STRING
    "Code generation of Release builds when TILTH_NATIVE is OFF (pinned so that results do not depend on the machine)")

add_compile_options(-Wall -Wextra -Wpedantic)
# GCC 12 reports known false positives from inside libstdc++ and Eigen at -O3 (std::string
# concatenation trips -Wrestrict, GCC bug 105329; fixed-size Eigen temporaries trip
# -Warray-bounds / -Wstringop-overflow). They are not in our code, so they must not fail -Werror.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-restrict -Wno-array-bounds -Wno-stringop-overflow)
endif()
if(TILTH_WERROR)
  add_compile_options(-Werror)
endif()
# No -ffast-math: results must be bit-identical for the same seed and thread count.
if(TILTH_NATIVE)
  add_compile_options($<$<CONFIG:Release>:-march=native>)
elseif(CMAKE_BUILD_TYPE STREQUAL "Release" OR CMAKE_CONFIGURATION_TYPES)
  # A machine without AVX2 and FMA cannot run that code (SIGILL at the first such instruction):
  # say so at configure time instead.
  separate_arguments(tilth_arch UNIX_COMMAND "${TILTH_ARCH_FLAGS}")
  include(CheckCXXSourceRuns)
  set(CMAKE_REQUIRED_FLAGS "${TILTH_ARCH_FLAGS}")
  check_cxx_source_runs("int main() { __builtin_cpu_init(); return __builtin_cpu_supports(\"avx2\") && __builtin_cpu_supports(\"fma\") ? 0 : 1; }"
                        TILTH_ARCH_RUNS)
  unset(CMAKE_REQUIRED_FLAGS)
  if(NOT TILTH_ARCH_RUNS)
    message(FATAL_ERROR "this machine cannot run code built with TILTH_ARCH_FLAGS='${TILTH_ARCH_FLAGS}' (it needs AVX2 "
                        "and FMA). Configure with -DTILTH_ARCH_FLAGS=-march=x86-64 (or -DTILTH_NATIVE=ON); the DEM "
                        "results will then differ from the committed reference data, which "
                        "tests/apps/test_reproduce_reference.cpp reports.")
  endif()
  add_compile_options("$<$<CONFIG:Release>:${tilth_arch}>")
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(nlohmann_json 3 REQUIRED)
find_package(NLopt REQUIRED)
find_package(Ceres REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(fmt REQUIRED)
find_package(MPI REQUIRED COMPONENTS CXX)
find_package(Threads REQUIRED)
# Boost.Math (header-only) for the distribution functions, OpenSSL's libcrypto for SHA-256.
find_package(Boost 1.74 REQUIRED)
find_package(OpenSSL REQUIRED)

# Where tests and the CLI find shipped data and the shared reference.
set(TILTH_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")

add_subdirectory(solver)
add_subdirectory(calibration)
add_subdirectory(apps)
# `cmake --install build --prefix P`: the binary, the headers and the tilth CMake package.
include(cmake/TilthInstall.cmake)
if(TILTH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
