#pragma once
// LoopHeartbeat: the systemd watchdog for a real-time loop without a system call on it. The loop
// beat()s (one relaxed atomic increment); a helper thread asks advanced() now and then and sends
// WATCHDOG=1 only when the loop moved since it last asked, so a stuck loop still lets the
// watchdog fire, while the notification's socket write happens off the 1 kHz thread.
#include <atomic>
#include <cstdint>

namespace exo::service {

class LoopHeartbeat {
 public:
  void beat() noexcept { beats_.fetch_add(1, std::memory_order_relaxed); }
  // The helper thread: true when beat() was called since the previous advanced().
  bool advanced() noexcept {
    const std::uint64_t now = beats_.load(std::memory_order_relaxed);
    const bool moved = now != seen_;
    seen_ = now;
    return moved;
  }

 private:
  std::atomic<std::uint64_t> beats_{0};
  std::uint64_t seen_ = 0;  // the helper thread's
};

}  // namespace exo::service
