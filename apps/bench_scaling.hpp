#pragma once
// `tilth bench scaling` (apps/cmd_bench_scaling.cpp): how the solver's cost per particle-step
// grows with the ball count, and what a second thread buys. Declared here so cmd_bench.cpp, which
// owns the `bench` sub-command and its shared options, can hand the mode over.
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace tilth::app {

struct ScalingOpts {
  std::vector<long long> sizes{10000, 40000, 160000};
  // Short runs: the mode times the cost per particle-step, not a settled cut (three sizes and the
  // thread comparison in a few minutes on 2 cores). By 4000 steps (0.16 s) the lower half of the
  // fill has landed, so contacts are in the work; a full settle takes about 10000.
  long long settle = 4000, cut = 1000;
  bool threads_compare = false;
  long long compare_size = 40000;
};

// The options only the scaling mode reads.
void add_scaling_options(CLI::App& sub, ScalingOpts& o);

// Runs the sizes (and the thread comparison), prints the JSON to stdout and a line per run to
// stderr; returns the exit code.
int run_bench_scaling(const ScalingOpts& o, const std::string& scenario, int threads, long long seed, double v,
                      double c);

}  // namespace tilth::app
