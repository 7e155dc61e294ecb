// `tilth diagnose DIR [--add EFFECT]...`: where the fitted model fails and which registered effect
// is missing (DIR/diagnosis.json, DIR/diagnosis.md, the directory's report), or refit with an
// effect switched on and compare (DIR/add_<effect>/, DIR/before_after.json); several --add refit
// each and compare the refits.
#include <algorithm>
#include <filesystem>
#include <iostream>

#include <fmt/format.h>

#include "command.hpp"
#include "executor_setup.hpp"
#include "tilth/calibration/builtin_simulators.hpp"
#include "tilth/calibration/diagnosis/add_effect.hpp"
#include "tilth/calibration/diagnosis/diagnosis.hpp"
#include "tilth/calibration/effects/analytic_surrogate.hpp"
#include "tilth/calibration/effects/effect.hpp"
#include "tilth/calibration/executors.hpp"
#include "tilth/calibration/fit/fit_result.hpp"
#include "tilth/calibration/report_writer.hpp"

namespace {
using namespace tilth::calibration;

struct DiagnoseArgs {
  std::string dir, store;
  std::vector<std::string> add;
  std::vector<std::string> effects;
  int threads = 0;
  bool no_store = false, no_report = false, quiet = false;
};

void write_report(const std::string& dir, bool quiet) {
  try {
    const ReportFiles f = write_reports_from_directory(dir);
    if (!quiet) std::cout << "report: " << f.html << (f.plots_missing.empty() ? "" : " (" + f.plots_missing + ")") << "\n";
  } catch (const std::exception& e) {
    std::cerr << "tilth: warning: report not written: " << e.what() << "\n";
  }
}

// The --add list with "best" replaced by the diagnosis's choice: its first significant candidate and
// each one whose order against it is not settled (Diagnosis::refit_to_settle), so one command ends
// on the refit that fits best. The diagnosis is rerun for that (from the run store, unless
// --no-store) and written with the directory's report, as `tilth diagnose DIR` would.
std::vector<std::string> effects_to_add(const DiagnoseArgs& a, const FitDirectory& fd, Executor& exec,
                                        const DiagnosisOptions& opt) {
  if (std::find(a.add.begin(), a.add.end(), "best") == a.add.end()) return a.add;
  const Diagnosis d = diagnose(fd.job, fd.fit, exec, opt);
  write_diagnosis(a.dir, d);
  if (d.refit_to_settle.empty()) {
    if (!a.no_report) write_report(a.dir, a.quiet);  // the report shows the diagnosis just written
    throw std::runtime_error(fmt::format(
        "--add best: no {}effect is significant in the diagnosis of '{}' (Bonferroni p < {}), so there is nothing "
        "to add; see {}, or name an effect (--add EFFECT) to refit with it anyway",
        a.effects.empty() ? "registered " : "tested ", a.dir, d.options.alpha,
        (std::filesystem::path(a.dir) / "diagnosis.md").string()));
  }
  std::cout << "--add best: " << d.refit_to_settle.front() << " (the diagnosis's first)";
  for (std::size_t k = 1; k < d.refit_to_settle.size(); ++k)
    std::cout << (k == 1 ? ", and " : ", ") << d.refit_to_settle[k];
  if (d.refit_to_settle.size() > 1) std::cout << " (their order against it is not settled): each is refitted";
  std::cout << "\n";
  std::vector<std::string> out;
  for (const auto& e : a.add) {
    if (e != "best") out.push_back(e);
    else out.insert(out.end(), d.refit_to_settle.begin(), d.refit_to_settle.end());
  }
  return out;
}

int run(const DiagnoseArgs& a) {
  register_builtin_simulators();
  register_effect_simulators();
  register_builtin_effects();
  if (tilth::app::ran_as_mpi_worker()) return 0;
  for (const auto& e : a.add)
    if (e != "best") find_effect(e);  // unknown effect: fail before reading anything else
  for (const auto& e : a.effects) find_effect(e);
  const FitDirectory fd = read_fit_directory(a.dir);  // no finished fit → clear error
  ExecutorOptions eo = tilth::app::executor_options(a.threads, a.quiet);
  if (!a.no_store) {
    // The fit's own runs answer repeated requests: DIR/store, or the store that holds them
    // elsewhere (a reproduction's OUT/diagnosis ran on OUT/store).
    eo.store_path = tilth::app::store_option_path(a.store, a.dir);
    eo.resume = !eo.store_path.empty();
  }
  auto exec = make_executor(eo);
  DiagnosisOptions opt;
  opt.effects = a.effects;
  if (a.add.empty()) {
    const Diagnosis d = diagnose(fd.job, fd.fit, *exec, opt);
    write_diagnosis(a.dir, d);
    std::cout << diagnosis_summary_text(d);
    std::cout << "wrote " << (std::filesystem::path(a.dir) / "diagnosis.json").string() << "\n";
  } else {
    // One refit per named effect, each from the same baseline; with several, they are compared on
    // what the refits reached (compare_added_effects) and the best one's before/after is the
    // directory's (DIR/before_after.json).
    std::vector<AddEffectResult> results;
    std::vector<std::string> seen;
    for (const auto& effect : effects_to_add(a, fd, *exec, opt)) {
      if (std::find(seen.begin(), seen.end(), effect) != seen.end()) continue;  // named twice: one refit
      seen.push_back(effect);
      results.push_back(add_effect(fd.job, fd.fit, effect, *exec, opt));
      const std::string sub = write_add_effect(a.dir, results.back(), fd.fit);
      std::cout << before_after_markdown(results.back());
      std::cout << "wrote " << sub << "\n";
    }
    if (results.size() > 1) {
      const AddedComparison c = compare_added_effects(results);
      std::cout << "\n# The added effects compared\n\n" << c.markdown << "\n- " << c.finding << "\n";
      write_add_effect(a.dir, results[c.order.front()], fd.fit);
    }
    std::cout << "wrote " << (std::filesystem::path(a.dir) / "before_after.json").string() << "\n";
  }
  if (!a.no_report) write_report(a.dir, a.quiet);
  return 0;
}

tilth::app::Registration reg{
    {"diagnose", "Rank the registered effects the fitted model may be missing; with --add EFFECT, refit with it",
     [](CLI::App& sub) {
       auto a = std::make_shared<DiagnoseArgs>();
       sub.add_option("DIR", a->dir, "Diagnose the fit in this output directory of `tilth fit` (holds fit.json and job.json)")->required();
       sub.add_option("--add", a->add,
                      "Refit with this effect's parameters freed and compare before/after; repeat it (--add A --add B) "
                      "to refit each and compare what the refits reach; 'best' = the diagnosis's first significant "
                      "effect and every one whose order against it is not settled")
           ->allow_extra_args(false);
       sub.add_option("--effects", a->effects, "Test only these registered effects (default: all)");
       sub.add_option("--threads", a->threads, "Run this many threads in the local pool (0 = all cores)");
       sub.add_option("--store", a->store, "Keep the runs in this run-store directory (default DIR/store; 'none' = no store)");
       sub.add_flag("--no-store", a->no_store, "Neither use nor extend DIR/store (no cache)");
       sub.add_flag("--no-report", a->no_report, "Leave DIR/report.md and report.html as they are");
       sub.add_flag("--quiet", a->quiet, "Print no executor messages");
       return [a]() { return run(*a); };
     }}};
}  // namespace
