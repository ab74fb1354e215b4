#pragma once
// Progress of a long command on stderr, never on stdout (stdout may carry JSON or a table):
// one bar redrawn in place ('\r') when the stream is a terminal, otherwise plain lines, one per
// finished unit of work but at most one per 5 % (a log file or a CI transcript stays short).
// advance() may be called from any thread (the experiments' runs finish on worker threads).
#include <chrono>
#include <cstddef>
#include <cstdio>
#include <mutex>
#include <string>

namespace exo::sim {

class ProgressReporter {
 public:
  enum class Style { kAuto, kBar, kLines, kNone };  // kAuto: kBar on a terminal, else kLines

  // `what` names the units ("runs"); `total` of them make 100 %.
  ProgressReporter(std::string label, std::size_t total, std::string what = "runs",
                   std::FILE* out = stderr, Style style = Style::kAuto);
  ~ProgressReporter();
  ProgressReporter(const ProgressReporter&) = delete;
  ProgressReporter& operator=(const ProgressReporter&) = delete;

  void advance(std::size_t units = 1);
  // The last line (the bar ends with a newline); idempotent, also run by the destructor.
  void finish();

  Style style() const { return style_; }
  std::size_t done() const;

 private:
  void print_locked(bool final_line);

  std::string label_, what_;
  std::size_t total_;
  std::FILE* out_;
  Style style_;
  std::chrono::steady_clock::time_point start_;
  mutable std::mutex mutex_;
  std::size_t done_ = 0;
  int last_printed_step_ = -1;                               // lines: the last 5 % step printed
  std::size_t printed_done_ = static_cast<std::size_t>(-1);  // lines: done_ of the last line
  bool finished_ = false;
};

}  // namespace exo::sim
