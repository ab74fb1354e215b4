#pragma once
// The controller's state watchdog: no joint state for `timeout` (20 ms by default, longer in
// lock-step) and the actuators are disabled (zero torque, enable = false) until states come
// back. Pure: the loop reports each wait's outcome, the watchdog says what changed, so the shell
// logs each transition once.
#include <chrono>
#include <cstdint>
#include <stdexcept>

namespace exo::controller {

class StateWatchdog {
 public:
  enum class Change : std::uint8_t { kNone, kLost, kResumed };

  explicit StateWatchdog(double timeout_ms) : timeout_ms_(timeout_ms) {
    if (!(timeout_ms > 0)) throw std::invalid_argument("state_timeout_ms must be > 0");
  }

  // How long the loop waits for a state before calling on_silence().
  std::chrono::microseconds timeout() const {
    return std::chrono::microseconds(static_cast<std::int64_t>(timeout_ms_ * 1000));
  }
  double timeout_ms() const { return timeout_ms_; }

  // A state arrived within the timeout. kResumed when it ends an outage after states had
  // already flowed (the very first state is not a resumption: the actuators start disabled).
  Change on_state() {
    const bool resumed = disabled_ && states_ > 0;
    disabled_ = false;
    ++states_;
    return resumed ? Change::kResumed : Change::kNone;
  }
  // The wait timed out. kLost on the first timeout while enabled.
  Change on_silence() {
    ++silences_;
    const bool lost = !disabled_;
    disabled_ = true;
    return lost ? Change::kLost : Change::kNone;
  }

  bool disabled() const { return disabled_; }
  std::uint64_t states() const { return states_; }
  std::uint64_t silences() const { return silences_; }  // disabled commands sent

 private:
  double timeout_ms_;
  bool disabled_ = true;
  std::uint64_t states_ = 0;
  std::uint64_t silences_ = 0;
};

}  // namespace exo::controller
