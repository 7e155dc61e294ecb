#pragma once
// Progress of a long job: a redrawn bar with the best objective so far and an ETA on a terminal,
// plain occasional lines when stderr is not a terminal or CI=true, nothing when quiet.
//
//   Progress p;                       // mode chosen from the environment
//   p.start(200, "fit stage static");
//   for (...) p.tick(best_objective); // thread safe; any thread
//   p.finish();                       // final line (also done by the destructor)
#include <chrono>
#include <cstddef>
#include <iosfwd>
#include <mutex>
#include <string>

namespace tilth::calibration {

enum class ProgressMode {
  automatic,  // quiet if asked; lines when CI is set or stderr is not a terminal; else bar
  bar,        // one line redrawn in place (\r), at most 10 times a second
  lines,      // a line at every 10% and at least every `line_interval_s`
  quiet,      // nothing
};

struct ProgressOptions {
  ProgressMode mode = ProgressMode::automatic;
  bool quiet = false;             // forces quiet in automatic mode
  std::ostream* out = nullptr;    // default std::cerr
  double line_interval_s = 30.0;  // lines mode: longest gap between lines
  int bar_width = 24;
};

// The mode `automatic` resolves to in this process (reads CI and isatty(stderr)).
ProgressMode resolve_progress_mode(const ProgressOptions& options);

class Progress {
 public:
  explicit Progress(ProgressOptions options = {});
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void start(std::size_t total, const std::string& label);  // total 0 = unknown
  void set_total(std::size_t total);                        // when a budget changes mid-run
  void tick(double objective, std::size_t steps = 1);        // records min(objective) as best
  void tick_without_objective(std::size_t steps = 1);
  void finish();

  std::size_t done() const;
  double best() const;  // NaN until a finite objective was ticked
  ProgressMode mode() const { return mode_; }

 private:
  void advance(std::size_t steps, const double* objective);
  void draw_bar(bool final_draw);
  void draw_line(bool final_draw);
  std::string status_text() const;

  ProgressOptions options_;
  ProgressMode mode_;
  std::ostream* out_;
  mutable std::mutex mutex_;
  std::string label_;
  std::size_t total_ = 0, done_ = 0;
  double best_;
  bool running_ = false;
  int last_decile_ = 0;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

// "1:02:03" / "2:03": a duration for people.
std::string format_duration(double seconds);

}  // namespace tilth::calibration
