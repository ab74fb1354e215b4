#pragma once
// What every service process needs around its core: structured logs on stderr, clean shutdown on
// SIGINT/SIGTERM, systemd readiness/watchdog notifications, and an absolute-time periodic timer.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include <spdlog/spdlog.h>

namespace exo::service {

class Component;  // composition.hpp: a node that shares its process with others

// A logger writing one line per event to stderr:
//   2026-12-13T03:25:01.123 level=info service=exo-controller msg="..."
// Flushes on warn and above, and on shutdown.
// `insecure`: DDS-Security is off; every line then ends with security=OFF.
std::shared_ptr<spdlog::logger> make_logger(const std::string& service, const std::string& level,
                                            bool insecure = false);

// Installs SIGINT/SIGTERM handlers that set the flag (async-signal-safe); a second signal while
// shutting down exits immediately.
void install_shutdown_handlers();
bool shutdown_requested();
void request_shutdown();  // the same from code (tests, fatal errors)
// (On a component's thread both also mean that component's own stop request: composition.hpp.)

// sd_notify wrappers; no-ops outside systemd (NOTIFY_SOCKET unset) or when disabled.
class SystemdNotifier {
 public:
  explicit SystemdNotifier(bool enabled);
  void ready(const std::string& status);
  void status(const std::string& status);
  void watchdog();  // call from the main loop; rate-limited to half the watchdog interval
  void stopping();

 private:
  bool enabled_;
  Component* component_;  // non-null: forward to the component's Composition instead
  uint64_t watchdog_interval_ns_ = 0;
  uint64_t last_watchdog_ns_ = 0;
};

// Periodic wake-ups on CLOCK_MONOTONIC with absolute deadlines (clock_nanosleep TIMER_ABSTIME),
// so a late wake-up does not shift every later one. Counts overruns; measures period and jitter.
class PeriodicTimer {
 public:
  explicit PeriodicTimer(uint64_t period_ns);
  // Sleeps until the next deadline. Returns false if that deadline had already passed (a missed
  // period, counted); the schedule then skips ahead rather than bursting.
  bool wait();
  uint64_t period_ns() const { return period_ns_; }
  uint64_t deadline_misses() const { return misses_; }
  uint64_t ticks() const { return ticks_; }
  // Mean and standard deviation of the measured wake-to-wake period since the last reset.
  double mean_period_us() const;
  double jitter_us() const;
  void reset_statistics();

 private:
  uint64_t period_ns_;
  uint64_t next_ns_;
  uint64_t last_wake_ns_ = 0;
  uint64_t misses_ = 0;
  uint64_t ticks_ = 0;
  uint64_t n_ = 0;
  double mean_ = 0.0, m2_ = 0.0;
};

uint64_t monotonic_ns();

}  // namespace exo::service
