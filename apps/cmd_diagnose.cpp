// `tilth diagnose DIR [--add EFFECT]...`: where the fitted model fails and which registered effect
// is missing (DIR/diagnosis.json, DIR/diagnosis.md, the directory's report), or refit with an
// effect switched on and compare (DIR/add_<effect>/, DIR/before_after.json); several --add refit
// each and compare the refits.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <optional>

#include <fmt/format.h>

#include "command.hpp"
#include "executor_setup.hpp"
#include "tilth/calibration/builtin_simulators.hpp"
#include "tilth/calibration/diagnosis/add_effect.hpp"
#include "tilth/calibration/diagnosis/diagnosis.hpp"
#include "tilth/calibration/diagnosis/held_parameters.hpp"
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
  std::string method = "auto";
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
// `full` receives the diagnosis when it is run.
std::vector<std::string> effects_to_add(const DiagnoseArgs& a, const FitDirectory& fd, Executor& exec,
                                        const DiagnosisOptions& opt, std::optional<Diagnosis>& full) {
  if (std::find(a.add.begin(), a.add.end(), "best") == a.add.end()) return a.add;
  full = diagnose(fd.job, fd.fit, exec, opt);
  const Diagnosis& d = *full;
  write_diagnosis(a.dir, d);
  if (d.refit_to_settle.empty()) {
    if (!a.no_report) write_report(a.dir, a.quiet);  // the report shows the diagnosis just written
    throw std::runtime_error(fmt::format(
        "--add best: no {} is significant in the diagnosis of '{}' (Bonferroni p < {}), so there is nothing "
        "to add; see {}, or name an effect (--add EFFECT) to refit with it anyway",
        !a.effects.empty()                          ? "tested effect"
        : held_parameter_candidates(fd.job, fd.fit).empty() ? "registered effect"
                                                    : "registered effect or held parameter",
        a.dir, d.options.alpha,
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
  // An unknown effect fails before anything else is read; a held parameter (held:NAME) is the
  // job's, checked once the fit directory is read.
  for (const auto& e : a.add)
    if (e != "best" && !is_held_candidate(e)) find_effect(e);
  for (const auto& e : a.effects)
    if (!is_held_candidate(e)) find_effect(e);
  const FitDirectory fd = read_fit_directory(a.dir);  // no finished fit → clear error
  for (const auto& e : a.add)
    if (is_held_candidate(e)) resolve_candidate(fd.job, fd.fit, e);
  for (const auto& e : a.effects)
    if (is_held_candidate(e)) resolve_candidate(fd.job, fd.fit, e);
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
  opt.method = a.method;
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
    std::optional<Diagnosis> full;
    for (const auto& effect : effects_to_add(a, fd, *exec, opt, full)) {
      if (std::find(seen.begin(), seen.end(), effect) != seen.end()) continue;  // named twice: one refit
      seen.push_back(effect);
      results.push_back(add_effect(fd.job, fd.fit, effect, *exec, opt));
      // A refit stretched to its limit names the diagnosis's significant runner-up; the diagnosis
      // is run for that when --add best has not run it (its runs come from the store).
      if (!results.back().stretched.empty()) {
        if (!full) full = diagnose(fd.job, fd.fit, *exec, opt);
        note_alternative(results.back(), *full);
      }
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
    {"diagnose", "Rank the registered effects (and held parameters) the fitted model may be missing; with --add EFFECT, refit with it",
     [](CLI::App& sub) {
       auto a = std::make_shared<DiagnoseArgs>();
       sub.add_option("DIR", a->dir, "Diagnose the fit in this output directory of `tilth fit` (holds fit.json and job.json)")->required();
       sub.add_option("--add", a->add,
                      "Refit with this effect's parameters freed and compare before/after; held:NAME frees a "
                      "parameter the job holds with a stated range; repeat it (--add A --add B) to refit each and "
                      "compare what the refits reach; 'best' = the diagnosis's first significant candidate and every "
                      "one whose order against it is not settled")
           ->allow_extra_args(false);
       sub.add_option("--effects", a->effects,
                      "Test only these candidates: registered effects and held:NAME (default: all effects and every "
                      "parameter the job holds with a stated range)");
       sub.add_option("--method", a->method,
                      "How candidates are tested: 'designs' (each one's joint fit on the emulator path and a "
                      "likelihood-ratio test), 'score' (finite-difference sensitivities and the score test), or "
                      "'auto' (designs when the job fits on the emulator path)")
           ->check(CLI::IsMember({"auto", "designs", "score"}));
       sub.add_option("--threads", a->threads, "Run this many threads in the local pool (0 = all cores)");
       sub.add_option("--store", a->store, "Keep the runs in this run-store directory (default DIR/store; 'none' = no store)");
       sub.add_flag("--no-store", a->no_store, "Neither use nor extend DIR/store (no cache)");
       sub.add_flag("--no-report", a->no_report, "Leave DIR/report.md and report.html as they are");
       sub.add_flag("--quiet", a->quiet, "Print no executor messages");
       return [a]() { return run(*a); };
     }}};
}  // namespace
