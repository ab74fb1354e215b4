#pragma once
// The controller's loop timing over new samples (real-time mode): the period between arrivals of
// new joint states, its running mean and standard deviation (Welford), and deadline misses: a
// period over 1.5 ms counts round(period / 1 ms) - 1 missed samples. Repeated samples (lock-step
// handshakes) are not new; lock-step runs measure nothing (they are not paced).
#include <atomic>
#include <cmath>
#include <cstdint>

namespace exo::controller {

class LoopTiming {
 public:
  explicit LoopTiming(bool measure) : measure_(measure) {}

  // Every processed state. Returns true when it was a new sample.
  bool on_state(std::uint64_t sample_index, std::uint64_t now_ns) {
    if (sample_index == last_sample_ && samples_ > 0) return false;
    if (measure_ && last_arrival_ns_ != 0) {
      const double period_us = static_cast<double>(now_ns - last_arrival_ns_) / 1e3;
      ++periods_;
      const double delta = period_us - mean_us_;
      mean_us_ += delta / static_cast<double>(periods_);
      m2_ += delta * (period_us - mean_us_);
      if (period_us > 1500.0)
        deadline_misses_ += static_cast<std::uint64_t>(period_us / 1000.0 - 0.5);
    }
    last_arrival_ns_ = now_ns;
    last_sample_ = sample_index;
    ++samples_;
    return true;
  }

  std::uint64_t samples() const { return samples_; }
  std::uint64_t last_sample() const { return last_sample_; }
  std::uint64_t deadline_misses() const { return deadline_misses_; }
  double mean_period_us() const { return mean_us_; }
  double jitter_us() const {
    return periods_ > 1 ? std::sqrt(m2_ / static_cast<double>(periods_ - 1)) : 0.0;
  }

 private:
  bool measure_;
  std::uint64_t last_sample_ = 0, samples_ = 0, last_arrival_ns_ = 0;
  std::uint64_t periods_ = 0, deadline_misses_ = 0;
  double mean_us_ = 0.0, m2_ = 0.0;
};

}  // namespace exo::controller
