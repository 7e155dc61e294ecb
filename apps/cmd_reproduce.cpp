// `tilth reproduce`: the paper's whole calibration (static stage, undamped dynamic baseline,
// diagnosis, added damping line and refit) on the committed reference data, driven by a plan
// file (experiments_data/reference/reproduce_<fidelity>.json), with a report beside the paper's
// values. Resumable from its run store (OUT/store).
#include <filesystem>
#include <iostream>
#include <string>

#include "command.hpp"
#include "executor_setup.hpp"
#include "tilth/calibration/executors.hpp"
#include "tilth/calibration/reproduce/paths.hpp"
#include "tilth/calibration/reproduce/pipeline.hpp"
#include "tilth/calibration/reproduce/plan.hpp"
#include "tilth/calibration/reproduce/report.hpp"
#include "tilth/calibration/reproduce/standin.hpp"

namespace {

using namespace tilth::calibration;

struct Args {
  std::string fidelity = "reduced", path = "lm", plan, out;
  bool resume = false, quiet = false, refresh = false;
  // One thread per simulation by default: a DEM run's last bits depend on its thread count, and
  // a reproduction must give the same numbers on a machine with more cores.
  int threads = 0, threads_per_simulation = 1;
};

// One plan into `out` with its own run store; prints its findings and summary.
Reproduction reproduce_plan(const Args& a, const std::string& plan_path, const std::string& out_dir) {
  const ReproducePlan plan = load_plan(plan_path);
  if (!a.plan.empty() && a.fidelity != "reduced" && plan.fidelity != a.fidelity)
    throw std::runtime_error("plan '" + plan_path + "' is for fidelity '" + plan.fidelity + "', not '" + a.fidelity + "'");
  verify_plan_files(plan);  // before the store is even opened
  const std::string out = out_dir.empty() ? "out/reproduce_" + plan.fidelity : out_dir;
  ExecutorOptions eo = tilth::app::executor_options(a.threads, a.quiet);
  eo.store_path = (std::filesystem::path(out) / "store").string();
  eo.resume = a.resume;
  eo.threads_per_simulation = a.threads_per_simulation;
  auto exec = make_executor(eo);
  ReproduceOptions o;
  o.out_dir = out;
  o.progress.quiet = a.quiet;
  if (!a.quiet) o.log = [](const std::string& s) { std::cerr << "tilth reproduce: " << s << "\n"; };
  Reproduction r = run_reproduction(plan, *exec, o);
  if (!a.quiet) {
    for (const auto& f : r.report["findings"]) std::cerr << "tilth reproduce: " << f.get<std::string>() << "\n";
    std::cerr << "tilth reproduce: " << r.simulations << " simulations run, " << r.cache_hits << " from the store, "
              << r.wall_s << " s; report: " << out << "/report.html\n";
    std::cout << "\nSummary (" << out << "/report.html):\n" << reproduction_summary_text(r);
  }
  return r;
}

std::string existing_plan(const std::string& path) {
  if (!std::filesystem::exists(path))
    throw std::runtime_error("plan file '" + path + "' does not exist (--plan, or --fidelity reduced|paper with --path lm|emulator|both)");
  return path;
}

int run(const Args& a) {
  register_reproduce_simulators();
  if (tilth::app::ran_as_mpi_worker()) return 0;
  const std::string lm_plan = a.plan.empty() ? default_plan_path(TILTH_SOURCE_DIR, a.fidelity) : a.plan;
  // The emulator path's plan is the sibling file <stem>_emulator.json (paths.hpp); --plan names
  // the finite-difference one.
  const std::string plan_path = existing_plan(a.path == "emulator" ? emulator_plan_path(lm_plan) : lm_plan);
  if (a.refresh) {
    const int changed = refresh_plan_checksums(plan_path);
    std::cerr << "tilth reproduce: " << plan_path << ": " << changed << " checksum(s) updated\n";
    return 0;
  }
  if (a.path != "both") {
    reproduce_plan(a, plan_path, a.out);
    return 0;
  }
  const std::string emu_plan = existing_plan(emulator_plan_path(lm_plan));
  verify_plan_files(load_plan(emu_plan));  // its faults before the finite-difference path's minutes of runs
  const std::filesystem::path out(a.out.empty() ? "out/reproduce_" + load_plan(lm_plan).fidelity + "_paths" : a.out);
  std::vector<PathReport> reports;
  reports.push_back({"lm", reproduce_plan(a, lm_plan, (out / "lm").string()).report});
  reports.push_back({"emulator", reproduce_plan(a, emu_plan, (out / "emulator").string()).report});
  const nlohmann::json c = compare_paths(reports);
  const std::string md = paths_markdown(c);
  write_file_atomically((out / "paths.json").string(), c.dump(2) + "\n");
  write_file_atomically((out / "paths.md").string(), md);
  if (!a.quiet) std::cout << "\n" << md;
  return 0;
}

const tilth::app::Registration reg{
    {"reproduce", "Reproduce the paper's calibration (static, baseline, diagnosis, damping line, refit) with a report",
     [](CLI::App& sub) {
       auto a = std::make_shared<Args>();
       sub.add_option("--fidelity", a->fidelity, "Run at reduced fidelity (minutes) or the paper's sizes (paper)")
           ->check(CLI::IsMember({"reduced", "paper"}));
       sub.add_option("--path", a->path,
                      "Calibrate on the finite-difference path (lm), on designs of runs and an emulator (emulator: the plan's "
                      "sibling <stem>_emulator.json), or both, side by side in OUT/paths.md (default lm)")
           ->check(CLI::IsMember({"lm", "emulator", "both"}));
       sub.add_option("--plan", a->plan, "Follow this plan file (default experiments_data/reference/reproduce_<fidelity>.json)");
       sub.add_option("--out", a->out, "Write the report and the run store into this directory (default out/reproduce_<fidelity>)");
       sub.add_flag("--resume", a->resume, "Reuse the run store of an interrupted run (redo no finished run)");
       sub.add_option("--threads", a->threads, "Run this many threads in the local pool (0 = all cores)");
       sub.add_option("--threads-per-simulation", a->threads_per_simulation, "Give each simulation this many threads (default 1, so results do not depend on the core count; 0 = split the pool automatically)");
       sub.add_flag("--quiet", a->quiet, "Print no progress or messages");
       sub.add_flag("--refresh-checksums", a->refresh, "Rewrite the plan's data-file checksums (after an intended regeneration) and exit");
       return [a] { return run(*a); };
     }}};

}  // namespace
