#pragma once
// RtEventLog<Event>: what a 1 kHz thread has to say, logged by another thread. The real-time
// thread post()s a small trivially-copyable event into a preallocated rt::SpscRing (no
// formatting, no allocation, no system call, never blocks; a full ring drops the event and
// counts it); a helper thread drain()s the ring and formats each event into the log, and reports
// the drops. One producer thread and one consumer thread at a time (SpscRing).
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include <spdlog/logger.h>

#include "rt/spsc_ring.hpp"

namespace exo::service {

template <class Event>
class RtEventLog {
  static_assert(std::is_trivially_copyable_v<Event>,
                "RtEventLog events are copied on the real-time thread: keep them plain data");

 public:
  using Format = void (*)(spdlog::logger& log, const Event& event);

  RtEventLog(spdlog::logger& log, Format format, std::size_t capacity = 256)
      : log_(log), format_(format), ring_(capacity) {}
  RtEventLog(const RtEventLog&) = delete;
  RtEventLog& operator=(const RtEventLog&) = delete;

  // The real-time thread. False (and counted) when the ring is full.
  bool post(const Event& event) noexcept {
    if (ring_.push(event)) return true;
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }

  // The logging thread: formats every queued event, then one warning if events were dropped
  // since the last drain. Returns the number logged.
  std::size_t drain() {
    std::size_t n = 0;
    Event event;
    while (ring_.pop(event)) {
      format_(log_, event);
      ++n;
    }
    const std::uint64_t dropped = dropped_.load(std::memory_order_relaxed);
    if (dropped != reported_dropped_) {
      log_.warn("{} real-time events dropped (event ring full)", dropped - reported_dropped_);
      reported_dropped_ = dropped;
    }
    return n;
  }

  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

 private:
  spdlog::logger& log_;
  Format format_;
  rt::SpscRing<Event> ring_;
  std::atomic<std::uint64_t> dropped_{0};
  std::uint64_t reported_dropped_ = 0;  // the logging thread's
};

}  // namespace exo::service
