#include "tilth/calibration/progress.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <string>

namespace tilth::calibration {

namespace {
using Clock = std::chrono::steady_clock;

bool ci_environment() {
  const char* ci = std::getenv("CI");
  if (ci == nullptr) return false;
  const std::string v = ci;
  return !v.empty() && v != "0" && v != "false" && v != "FALSE";
}

std::string format_objective(double v) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
}  // namespace

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long long s = std::llround(seconds);
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%lld:%02lld:%02lld", s / 3600, (s / 60) % 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%lld:%02lld", s / 60, s % 60);
  return buf;
}

ProgressMode resolve_progress_mode(const ProgressOptions& options) {
  if (options.mode != ProgressMode::automatic) return options.mode;
  if (options.quiet) return ProgressMode::quiet;
  if (ci_environment() || ::isatty(STDERR_FILENO) == 0) return ProgressMode::lines;
  return ProgressMode::bar;
}

Progress::Progress(ProgressOptions options)
    : options_(options),
      mode_(resolve_progress_mode(options)),
      out_(options.out ? options.out : &std::cerr),
      best_(std::numeric_limits<double>::quiet_NaN()) {}

Progress::~Progress() { finish(); }

void Progress::start(std::size_t total, const std::string& label) {
  std::lock_guard lock(mutex_);
  label_ = label;
  total_ = total;
  done_ = 0;
  best_ = std::numeric_limits<double>::quiet_NaN();
  last_decile_ = 0;
  running_ = true;
  start_ = last_draw_ = Clock::now();
  if (mode_ == ProgressMode::bar) draw_bar(false);
  if (mode_ == ProgressMode::lines) draw_line(false);
}

void Progress::set_total(std::size_t total) {
  std::lock_guard lock(mutex_);
  total_ = total;
}

void Progress::tick(double objective, std::size_t steps) { advance(steps, &objective); }
void Progress::tick_without_objective(std::size_t steps) { advance(steps, nullptr); }

void Progress::advance(std::size_t steps, const double* objective) {
  std::lock_guard lock(mutex_);
  if (!running_) return;
  done_ += steps;
  if (objective && std::isfinite(*objective) && !(best_ <= *objective)) best_ = *objective;
  const auto now = Clock::now();
  const double since_draw = std::chrono::duration<double>(now - last_draw_).count();
  if (mode_ == ProgressMode::bar && since_draw >= 0.1) draw_bar(false);
  if (mode_ == ProgressMode::lines) {
    const int decile = total_ > 0 ? static_cast<int>(10 * std::min(done_, total_) / total_) : 0;
    if (decile > last_decile_ || since_draw >= options_.line_interval_s) {
      last_decile_ = std::max(last_decile_, decile);
      draw_line(false);
    }
  }
}

void Progress::finish() {
  std::lock_guard lock(mutex_);
  if (!running_) return;
  running_ = false;
  if (mode_ == ProgressMode::bar) draw_bar(true);
  if (mode_ == ProgressMode::lines) draw_line(true);
}

std::size_t Progress::done() const {
  std::lock_guard lock(mutex_);
  return done_;
}

double Progress::best() const {
  std::lock_guard lock(mutex_);
  return best_;
}

std::string Progress::status_text() const {
  const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
  std::string s = std::to_string(done_);
  if (total_ > 0) {
    const int pct = static_cast<int>(100 * std::min(done_, total_) / total_);
    s.append("/").append(std::to_string(total_)).append(" (").append(std::to_string(pct)).append("%)");
  }
  s += "  best " + format_objective(best_) + "  elapsed " + format_duration(elapsed);
  if (total_ > 0 && done_ > 0 && done_ < total_)
    s += "  ETA " + format_duration(elapsed / static_cast<double>(done_) * static_cast<double>(total_ - done_));
  return s;
}

void Progress::draw_bar(bool final_draw) {
  last_draw_ = Clock::now();
  std::string bar;
  if (total_ > 0) {
    const int width = std::max(4, options_.bar_width);
    const auto filled = static_cast<int>(static_cast<double>(width) * static_cast<double>(std::min(done_, total_)) /
                                         static_cast<double>(total_));
    bar = std::string("[") + std::string(static_cast<std::size_t>(filled), '#') + std::string(static_cast<std::size_t>(width - filled), '.') + "] ";
  }
  // \r returns to the line start, ESC[K clears what a longer previous draw left behind.
  *out_ << "\r" << label_ << " " << bar << status_text() << "\x1b[K";
  if (final_draw) *out_ << "\n";
  out_->flush();
}

void Progress::draw_line(bool final_draw) {
  last_draw_ = Clock::now();
  *out_ << label_ << ": " << (final_draw ? "done " : "") << status_text() << "\n";
  out_->flush();
}

}  // namespace tilth::calibration
