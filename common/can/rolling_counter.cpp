#include "can/rolling_counter.hpp"

#include <stdexcept>
#include <string>

namespace exo::can {

RollingCounterTracker::RollingCounterTracker(std::uint8_t max_delta, std::uint16_t modulus)
    : max_delta_(max_delta), modulus_(modulus) {
  if (modulus != 16 && modulus != 256) {
    throw std::invalid_argument("rolling counter modulus must be 16 or 256, got " +
                                std::to_string(modulus));
  }
  if (max_delta < 1 || max_delta >= modulus) {
    throw std::invalid_argument("rolling counter max_delta must be in 1.." +
                                std::to_string(modulus - 1) + ", got " + std::to_string(max_delta));
  }
}

RollingCounterTracker::Result RollingCounterTracker::check(std::uint8_t counter) noexcept {
  counter = static_cast<std::uint8_t>(counter & (modulus_ - 1));
  if (!has_last_) {
    has_last_ = true;
    last_ = counter;
    has_stale_candidate_ = false;
    ++statistics_.accepted;
    return {CounterVerdict::kAccepted, 0};
  }
  const auto delta = static_cast<std::uint8_t>((counter - last_) & (modulus_ - 1));
  if (delta == 0) {
    ++statistics_.repeated;
    return {CounterVerdict::kRepeated, 0};
  }
  if (delta <= max_delta_) {
    const auto skipped = static_cast<std::uint8_t>(delta - 1);
    last_ = counter;
    has_stale_candidate_ = false;
    ++statistics_.accepted;
    statistics_.skipped += skipped;
    return {CounterVerdict::kAccepted, skipped};
  }
  if (has_stale_candidate_ &&
      counter == static_cast<std::uint8_t>((stale_candidate_ + 1) & (modulus_ - 1))) {
    last_ = counter;
    has_stale_candidate_ = false;
    ++statistics_.accepted;
    ++statistics_.resynchronizations;
    return {CounterVerdict::kAccepted, 0};
  }
  has_stale_candidate_ = true;
  stale_candidate_ = counter;
  ++statistics_.stale;
  return {CounterVerdict::kStale, 0};
}

void RollingCounterTracker::reset() noexcept {
  has_last_ = false;
  has_stale_candidate_ = false;
}

}  // namespace exo::can
