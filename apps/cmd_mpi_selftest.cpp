// `tilth mpi-selftest` (hidden): runs a fixed batch of closed-form simulations through
// make_executor and writes the results as JSON, so tests can compare a plain run with
// `mpirun -np N` runs and check that crashed simulations are re-sent. Options that make
// simulations crash need MPI workers (a crash in a plain run would take down the process).
#include <fcntl.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>

#include "command.hpp"
#include "tilth/calibration/executors.hpp"

namespace {

using namespace tilth::calibration;

struct SelftestConfig {
  std::string crash_once_dir;  // each request aborts the first time it is seen (marker file)
  int crash_always_index = -1; // the request with this index aborts every time
  std::string kill_worker_once_dir;  // the first simulation kills its whole worker rank (SIGKILL)
};
SelftestConfig& config() {
  static SelftestConfig c;
  return c;
}

// Deterministic, cheap, and sensitive to every bit of its inputs.
SimulationResult selftest_model(const SimulationRequest& r, int) {
  const int index = r.scenario.at("index").get<int>();
  if (index == config().crash_always_index) std::abort();
  if (!config().crash_once_dir.empty()) {
    const std::string marker = config().crash_once_dir + "/" + r.key();
    const int fd = ::open(marker.c_str(), O_CREAT | O_EXCL | O_WRONLY, 0644);
    if (fd >= 0) {  // first time this request is seen anywhere: die like a crashing solver
      ::close(fd);
      std::abort();
    }
  }
  if (!config().kill_worker_once_dir.empty()) {
    const std::string marker = config().kill_worker_once_dir + "/killed";
    const int fd = ::open(marker.c_str(), O_CREAT | O_EXCL | O_WRONLY, 0644);
    if (fd >= 0) {  // like losing a node: the worker rank itself dies mid-simulation
      ::close(fd);
      ::kill(::getppid(), SIGKILL);
      // A real simulation would go on computing: linger, so the test also shows that the child
      // of a dead rank is killed with it (else mpirun waits for it and the job never ends).
      for (;;) ::pause();
    }
  }
  const double a = r.parameters.at("a"), b = r.parameters.at("b");
  const double x = r.scenario.at("x").get<double>();
  SimulationResult out;
  out.ok = true;
  out.observables["draft_N"] = {a * std::exp(-b * x) + std::sin(x) / 3.0 + static_cast<double>(r.seed % 5), 1e-3 * a};
  out.observables["vertical_N"] = {std::sqrt(a * a + b * x), 0.0};
  std::vector<double> s(50);
  for (std::size_t i = 0; i < s.size(); ++i) s[i] = std::cos(a * static_cast<double>(i) + b) * x;
  out.series["force_N"] = std::move(s);
  return out;
}

std::vector<SimulationRequest> selftest_batch(int n) {
  std::vector<SimulationRequest> batch;
  for (int i = 0; i < n; ++i) {
    SimulationRequest r;
    r.simulator = "selftest.model";
    r.scenario = {{"index", i}, {"x", 0.37 * i}};
    r.parameters = {{"a", 1.0 + 0.1 * i}, {"b", 0.05 * (i % 4)}};
    r.seed = static_cast<std::uint64_t>(1000 + i);
    batch.push_back(r);
  }
  return batch;
}

tilth::app::Registration reg{{"mpi-selftest", "", [](CLI::App& sub) {
  sub.group("");  // hidden from --help: a test driver, not a user command
  auto out = std::make_shared<std::string>();
  auto requests = std::make_shared<int>(12);
  auto store = std::make_shared<std::string>();
  auto resume = std::make_shared<bool>(false);
  auto max_attempts = std::make_shared<int>(3);
  auto worker_timeout = std::make_shared<double>(60.0);
  sub.add_option("--out", *out, "Write rank 0's results (JSON) to this file")->required();
  sub.add_option("--requests", *requests, "Run a batch of this many requests")->check(CLI::Range(1, 10000));
  sub.add_option("--store", *store, "Keep the runs in this run-store directory");
  sub.add_flag("--resume", *resume, "Reuse an existing run store");
  sub.add_option("--max-attempts", *max_attempts, "Try a crashed simulation this many times");
  sub.add_option("--crash-once-dir", config().crash_once_dir, "Abort each request once, with marker files in this directory");
  sub.add_option("--kill-worker-once-dir", config().kill_worker_once_dir,
                 "Kill the first simulation's worker rank, with a marker file in this directory (needs mpirun --enable-recovery)");
  sub.add_option("--worker-timeout", *worker_timeout, "Count a worker as dead after this many seconds of silence");
  sub.add_option("--crash-always-index", config().crash_always_index, "Abort the request with this index every time");
  return [=]() -> int {
    register_simulator("selftest.model", selftest_model);
    if (mpi_active() && mpi_rank() != 0) {
      run_mpi_worker();
      return 0;
    }
    const bool crashes = !config().crash_once_dir.empty() || config().crash_always_index >= 0 ||
                         !config().kill_worker_once_dir.empty();
    if (crashes && !mpi_active())
      throw std::invalid_argument("mpi-selftest: --crash-once-dir, --crash-always-index and --kill-worker-once-dir need mpirun with at least 2 ranks");
    ExecutorOptions options;
    options.threads = 2;
    options.store_path = *store;
    options.resume = *resume;
    options.quiet = true;
    options.max_attempts = *max_attempts;
    options.worker_timeout_s = *worker_timeout;
    auto exec = make_executor(options);
    const auto results = exec->run(selftest_batch(*requests));
    nlohmann::json j;
    j["mpi_size"] = mpi_size();
    j["simulations_run"] = exec->simulations_run();
    j["cache_hits"] = exec->cache_hits();
    j["results"] = nlohmann::json::array();
    for (const auto& r : results) {
      nlohmann::json rj = r.to_json();
      rj.erase("wall_s");  // the only field that differs between equal runs
      rj["from_cache"] = r.from_cache;
      j["results"].push_back(rj);
    }
    std::ofstream f(*out);
    if (!f) throw std::runtime_error("mpi-selftest: cannot write '" + *out + "'");
    f << j.dump(1) << "\n";
    return 0;
  };
}}};

}  // namespace
