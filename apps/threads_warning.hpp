#pragma once
// `--threads N` above the machine's cores is accepted (a run may be timed oversubscribed on
// purpose, or its results wanted at a thread count this machine lacks: a run is bit-identical only
// at the same thread count), but oversubscribed OpenMP threads spin at barriers and run slower, so
// one line on stderr says so. Checked once after parsing, for whichever sub-command has the option.
#include <ostream>
#include <thread>

#include <CLI/CLI.hpp>

namespace tilth::app {

inline void warn_if_threads_exceed_cores(const CLI::App& app, std::ostream& err) {
  const unsigned cores = std::thread::hardware_concurrency();
  if (cores == 0) return;  // unknown: nothing to compare with
  for (const CLI::App* sub : app.get_subcommands()) {
    const CLI::Option* opt = sub->get_option_no_throw("--threads");
    if (opt == nullptr || opt->count() == 0) continue;
    const long long n = opt->as<long long>();
    if (n > static_cast<long long>(cores))
      err << "tilth: warning: --threads " << n << " is more than the " << cores
          << " cores of this machine; the threads will share cores and run slower\n";
  }
}

}  // namespace tilth::app
