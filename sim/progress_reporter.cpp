#include "progress_reporter.hpp"

#include <unistd.h>

#include <algorithm>

namespace exo::sim {
namespace {

constexpr int kBarWidth = 30;
constexpr int kLineStepPercent = 5;

}  // namespace

ProgressReporter::ProgressReporter(std::string label, std::size_t total, std::string what,
                                   std::FILE* out, Style style)
    : label_(std::move(label)),
      what_(std::move(what)),
      total_(std::max<std::size_t>(total, 1)),
      out_(out),
      style_(style),
      start_(std::chrono::steady_clock::now()) {
  if (style_ == Style::kAuto) {
    style_ = out_ != nullptr && isatty(fileno(out_)) ? Style::kBar : Style::kLines;
  }
  if (out_ == nullptr) style_ = Style::kNone;
  std::lock_guard<std::mutex> lock(mutex_);
  if (style_ != Style::kNone) print_locked(false);
}

ProgressReporter::~ProgressReporter() { finish(); }

std::size_t ProgressReporter::done() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return done_;
}

void ProgressReporter::advance(std::size_t units) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  done_ = std::min(total_, done_ + units);
  if (style_ == Style::kBar) {
    print_locked(false);
  } else if (style_ == Style::kLines) {
    const int step = static_cast<int>(100 * done_ / total_) / kLineStepPercent;
    if (step > last_printed_step_) print_locked(false);
  }
}

void ProgressReporter::finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  // A last line, unless the last one already said that all is done.
  if (style_ == Style::kBar ||
      (style_ == Style::kLines && (done_ < total_ || printed_done_ != done_))) {
    print_locked(true);
  }
}

void ProgressReporter::print_locked(bool final_line) {
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const int percent = static_cast<int>(100 * done_ / total_);
  // The remaining time if the rest goes as fast as what is done (unknown before the first unit).
  char eta[32] = "";
  if (done_ > 0 && done_ < total_) {
    std::snprintf(eta, sizeof eta, ", ~%.0f s left",
                  elapsed_s * static_cast<double>(total_ - done_) / static_cast<double>(done_));
  }
  if (style_ == Style::kBar) {
    char bar[kBarWidth + 1];
    const int filled = kBarWidth * percent / 100;
    for (int i = 0; i < kBarWidth; ++i) bar[i] = i < filled ? '#' : '.';
    bar[kBarWidth] = '\0';
    // \033[K clears what a longer previous line left behind.
    std::fprintf(out_, "\r%s [%s] %3d %% %zu/%zu %s, %.0f s%s\033[K%s", label_.c_str(), bar,
                 percent, done_, total_, what_.c_str(), elapsed_s, eta, final_line ? "\n" : "");
  } else {
    std::fprintf(out_, "%s: %zu/%zu %s (%d %%), %.1f s%s%s\n", label_.c_str(), done_, total_,
                 what_.c_str(), percent, elapsed_s, eta,
                 final_line && done_ < total_ ? ", stopped" : "");
    last_printed_step_ = percent / kLineStepPercent;
    printed_done_ = done_;
  }
  std::fflush(out_);
}

}  // namespace exo::sim
