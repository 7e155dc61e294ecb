// tilth fit job.json --out DIR: runs the job's stages and writes DIR/job.json, DIR/fit.json
// (written last), DIR/report.json, DIR/report.md and DIR/report.html. Every simulation goes
// through the run store DIR/store (cache; --resume continues an interrupted fit).
#include <filesystem>
#include <iomanip>
#include <iostream>

#include "command.hpp"
#include "executor_setup.hpp"
#include "tilth/calibration/builtin_simulators.hpp"
#include "tilth/calibration/executors.hpp"
#include "tilth/calibration/fit/fit.hpp"
#include "tilth/calibration/models/scenario_check.hpp"
#include "tilth/calibration/progress.hpp"
#include "tilth/calibration/report_writer.hpp"

namespace {
using namespace tilth::calibration;

struct FitArgs {
  std::string job, out, store;
  int threads = 0;
  bool resume = false, quiet = false, no_report = false;
};

void print_summary(const FitResult& r, std::ostream& os) {
  os << "fit: " << r.job_name << " (" << r.optimiser << ")" << (r.converged ? "" : " — not converged") << "\n";
  for (const auto& p : r.parameters) {
    os << "  " << std::left << std::setw(14) << p.name << std::setw(13) << std::setprecision(6) << p.value;
    if (!p.tie.empty()) os << " tied: " << p.tie;
    else if (!p.free) os << " fixed";
    else if (!p.identified) os << " NOT identified (interval = bounds)";
    else os << " 95% [" << p.interval_lo << ", " << p.interval_hi << "]";
    if (p.at_bound) os << " at bound";
    os << " " << p.unit << "\n";
  }
  for (const auto& w : r.identifiability.widened_steps) os << "  ~ " << describe_widened_step(w) << "\n";
  for (const auto& d : r.identifiability.null_space) os << "  ! " << d.description << "\n";
  os << "  chi2 " << r.chi2 << " on " << r.dof << " dof, p = " << r.p_value << "; " << r.simulations << " simulations ("
     << r.failed_simulations << " failed), " << std::setprecision(3) << r.wall_s << " s\n";
  for (const auto& [why, n] : failure_reasons(r.failures))
    os << "  ! " << n << " evaluation" << (n == 1 ? "" : "s") << " with failed runs: " << why << "\n";
  for (const auto& p : r.points)
    if (!p.dropped.empty()) os << "  ~ " << describe_dropped_replicates(p) << "\n";
}

int run(const FitArgs& a) {
  register_builtin_simulators();
  if (tilth::app::ran_as_mpi_worker()) return 0;
  const Job job = load_job(a.job);  // every input fault, before any simulation
  if (auto faults = check_job_scenarios(job, a.job); !faults.empty()) throw InputError(std::move(faults));
  check_emulator_budgets(job);  // a design or budget too small: refused before DIR or its store exists
  std::filesystem::create_directories(a.out);
  // A previous finished fit in DIR is replaced only when this one finishes (atomic rename).
  ExecutorOptions eo = tilth::app::executor_options(a.threads, a.quiet);
  eo.store_path = tilth::app::store_option_path(a.store, a.out);
  eo.resume = a.resume;
  auto executor = make_executor(eo);
  ProgressOptions po;
  po.quiet = a.quiet;
  Progress progress(po);
  std::string current_stage;
  FitOptions fo;
  fo.progress = [&](const FitProgress& p) {
    if (p.stage != current_stage) {
      if (!current_stage.empty()) progress.finish();
      current_stage = p.stage;
      progress.start(static_cast<std::size_t>(p.max_evaluations), "fit " + p.stage);
    }
    progress.tick(p.objective);
  };
  const FitResult r = run_fit(job, *executor, fo);
  if (!current_stage.empty()) progress.finish();
  write_fit_directory(a.out, job, r);
  if (!a.no_report) {
    const auto files = write_reports_from_directory(a.out);
    if (!a.quiet && !files.plots_missing.empty()) std::cerr << "tilth fit: report without some plots: " << files.plots_missing << "\n";
  }
  if (!a.quiet) print_summary(r, std::cout);
  return 0;
}

tilth::app::Registration reg{{"fit", "Fit a job's parameters to its data sets (write DIR/fit.json and reports)",
                              [](CLI::App& sub) {
                                auto a = std::make_shared<FitArgs>();
                                sub.add_option("job", a->job, "Fit this job file (JSON)")->required()->check(CLI::ExistingFile);
                                sub.add_option("--out,-o", a->out, "Write fit.json, job.json and the reports into this directory")->required();
                                sub.add_option("--threads,-j", a->threads, "Run this many threads in the local pool (0 = all cores)");
                                sub.add_option("--store", a->store, "Keep the runs in this run-store directory (default DIR/store; 'none' = no store)");
                                sub.add_flag("--resume", a->resume, "Continue from an existing run store");
                                sub.add_flag("--quiet,-q", a->quiet, "Print no progress or summary");
                                sub.add_flag("--no-report", a->no_report, "Skip report.md and report.html");
                                return std::function<int()>([a] { return run(*a); });
                              }}};
}  // namespace
