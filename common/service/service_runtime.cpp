#include "service/service_runtime.hpp"

#include <signal.h>
#include <systemd/sd-daemon.h>
#include <time.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>

#include <spdlog/sinks/stdout_sinks.h>

#include "service/composition.hpp"

namespace exo::service {
namespace {

std::atomic<bool> g_shutdown{false};

extern "C" void on_shutdown_signal(int) {
  if (g_shutdown.exchange(true)) _exit(128 + SIGTERM);
}

}  // namespace

uint64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000000000ULL + static_cast<uint64_t>(ts.tv_nsec);
}

std::shared_ptr<spdlog::logger> make_logger(const std::string& service, const std::string& level,
                                            bool insecure) {
  auto sink = std::make_shared<spdlog::sinks::stderr_sink_mt>();
  auto logger = std::make_shared<spdlog::logger>(service, sink);
  // --insecure: every line of the run says so, not only the first.
  logger->set_pattern(insecure ? "%Y-%m-%dT%H:%M:%S.%e level=%l service=%n msg=\"%v\" security=OFF"
                               : "%Y-%m-%dT%H:%M:%S.%e level=%l service=%n msg=\"%v\"");
  logger->set_level(spdlog::level::from_str(level));
  logger->flush_on(spdlog::level::warn);
  // A component of a container leaves the process's default logger to the container.
  if (current_component() == nullptr) spdlog::set_default_logger(logger);
  return logger;
}

void install_shutdown_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_shutdown_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
}

bool shutdown_requested() {
  if (g_shutdown.load(std::memory_order_relaxed)) return true;
  const Component* component = current_component();
  return component != nullptr && component->stop_requested();
}
void request_shutdown() {
  if (Component* component = current_component()) return component->request_stop();
  g_shutdown.store(true);
}

SystemdNotifier::SystemdNotifier(bool enabled)
    : enabled_(enabled && std::getenv("NOTIFY_SOCKET") != nullptr), component_(current_component()) {
  uint64_t usec = 0;
  if (enabled_ && sd_watchdog_enabled(0, &usec) > 0) watchdog_interval_ns_ = usec * 1000ULL;
}

// A component's notifications go to its container's Composition, which speaks for the process.
void SystemdNotifier::ready(const std::string& s) {
  if (component_ != nullptr) return component_->composition().ready(*component_, s);
  if (enabled_) sd_notifyf(0, "READY=1\nSTATUS=%s", s.c_str());
}
void SystemdNotifier::status(const std::string& s) {
  if (component_ != nullptr) return component_->composition().status(*component_, s);
  if (enabled_) sd_notifyf(0, "STATUS=%s", s.c_str());
}
void SystemdNotifier::watchdog() {
  if (component_ != nullptr) return component_->composition().watchdog(*component_);
  if (!enabled_ || watchdog_interval_ns_ == 0) return;
  const uint64_t now = monotonic_ns();
  if (now - last_watchdog_ns_ < watchdog_interval_ns_ / 2) return;
  last_watchdog_ns_ = now;
  sd_notify(0, "WATCHDOG=1");
}
void SystemdNotifier::stopping() {
  if (component_ != nullptr) return component_->composition().stopping(*component_);
  if (enabled_) sd_notify(0, "STOPPING=1");
}

PeriodicTimer::PeriodicTimer(uint64_t period_ns)
    : period_ns_(period_ns), next_ns_(monotonic_ns() + period_ns) {}

bool PeriodicTimer::wait() {
  bool on_time = true;
  uint64_t now = monotonic_ns();
  if (now > next_ns_) {
    // Missed: count every whole period we are late and resume on the grid.
    const uint64_t late = (now - next_ns_) / period_ns_ + 1;
    misses_ += late;
    next_ns_ += late * period_ns_;
    on_time = false;
  }
  timespec ts{static_cast<time_t>(next_ns_ / 1000000000ULL), static_cast<long>(next_ns_ % 1000000000ULL)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    if (shutdown_requested()) break;
  }
  now = monotonic_ns();
  if (last_wake_ns_ != 0) {
    const double period_us = static_cast<double>(now - last_wake_ns_) / 1e3;
    ++n_;
    const double d = period_us - mean_;
    mean_ += d / static_cast<double>(n_);
    m2_ += d * (period_us - mean_);
  }
  last_wake_ns_ = now;
  next_ns_ += period_ns_;
  ++ticks_;
  return on_time;
}

double PeriodicTimer::mean_period_us() const { return mean_; }
double PeriodicTimer::jitter_us() const { return n_ > 1 ? std::sqrt(m2_ / static_cast<double>(n_ - 1)) : 0.0; }
void PeriodicTimer::reset_statistics() {
  n_ = 0;
  mean_ = m2_ = 0.0;
}

}  // namespace exo::service
