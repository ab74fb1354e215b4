#pragma once

#include <cstdint>

namespace exo::can {

// Verdict on one received rolling counter (4 bits; 8 for the torque commands).
enum class CounterVerdict : std::uint8_t {
  kAccepted,  // first frame, the next counter, or a forward jump of at most max_delta
  kRepeated,  // same counter as the last accepted frame: a duplicate or a stuck sender
  kStale,     // behind the last accepted counter (or too far ahead to tell): old or reordered data
};

struct CounterStatistics {
  std::uint64_t accepted = 0;
  std::uint64_t repeated = 0;
  std::uint64_t stale = 0;
  std::uint64_t skipped = 0;             // frames missing between accepted ones
  std::uint64_t resynchronizations = 0;  // restarts of the sequence after a jump, see below
};

// Tracks the rolling counter of one stream (one CAN id). A 4-bit counter cannot tell "3 frames
// lost" from "13 frames old", so, as in AUTOSAR E2E profile 1, a forward step
// delta = (counter - last) mod 16 in 1..max_delta is accepted (delta - 1 frames counted as
// skipped) and delta in max_delta+1..15 is stale. The default max_delta = 7 splits the ring in
// half: at 1 kHz, losing 7 frames in a row already trips the gateway's watchdog. The torque
// command streams count modulo 256 (8-bit counter, protocol.hpp) with max_delta 127.
//
// Resynchronization: after a sender restart or a long gap every counter may look stale. Two
// consecutive stale frames whose counters are themselves consecutive are taken as a new, live
// sequence: the second is accepted and becomes the reference. A single delayed frame cannot do
// that. reset() (e.g. when a watchdog declares the node lost) makes the next frame a first frame.
class RollingCounterTracker {
 public:
  static constexpr std::uint16_t kModulus = 16;  // the default: a 4-bit counter

  // modulus: 16 (4-bit counter) or 256 (8-bit); max_delta in 1 .. modulus - 1. Throws
  // std::invalid_argument otherwise.
  explicit RollingCounterTracker(std::uint8_t max_delta = 7, std::uint16_t modulus = kModulus);

  struct Result {
    CounterVerdict verdict;
    std::uint8_t skipped;  // frames missing before this one (only when accepted)
  };

  Result check(std::uint8_t counter) noexcept;
  void reset() noexcept;

  bool has_reference() const noexcept { return has_last_; }
  std::uint8_t last_counter() const noexcept { return last_; }
  std::uint16_t modulus() const noexcept { return modulus_; }
  const CounterStatistics& statistics() const noexcept { return statistics_; }

 private:
  std::uint8_t max_delta_;
  std::uint16_t modulus_;
  bool has_last_ = false;
  std::uint8_t last_ = 0;
  bool has_stale_candidate_ = false;
  std::uint8_t stale_candidate_ = 0;
  CounterStatistics statistics_;
};

}  // namespace exo::can
