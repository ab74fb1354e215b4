#include "service/composition.hpp"

#include <systemd/sd-daemon.h>

#include <cstdlib>

#include "service/service_runtime.hpp"

namespace exo::service {
namespace {

thread_local Component* t_component = nullptr;

}  // namespace

Component* current_component() { return t_component; }

ComponentScope::ComponentScope(Component& component) : previous_(t_component) {
  t_component = &component;
}
ComponentScope::~ComponentScope() { t_component = previous_; }

Composition::Composition(bool notify)
    : enabled_(notify && std::getenv("NOTIFY_SOCKET") != nullptr) {
  std::uint64_t usec = 0;
  if (enabled_ && sd_watchdog_enabled(0, &usec) > 0) watchdog_interval_ns_ = usec * 1000ULL;
}

Component& Composition::add(std::string name) {
  std::lock_guard<std::mutex> lock(mutex_);
  components_.push_back(std::make_unique<Component>(*this, std::move(name)));
  return *components_.back();
}

bool Composition::all_ready_locked() const {
  bool any_ready = false;
  for (const auto& c : components_) {
    if (c->state_ == Component::State::starting) return false;
    any_ready = any_ready || c->state_ == Component::State::ready;
  }
  return any_ready;
}

bool Composition::all_ready() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return all_ready_locked();
}
bool Composition::sent_ready() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return sent_ready_;
}
bool Composition::sent_stopping() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return sent_stopping_;
}

void Composition::notify_locked(const std::string& message) {
  if (enabled_) sd_notify(0, message.c_str());
}

std::string Composition::joined_status_locked() const {
  std::string joined;
  for (const auto& c : components_) {
    if (c->status_.empty()) continue;
    joined += (joined.empty() ? "" : "; ") + c->name_ + ": " + c->status_;
  }
  return joined;
}

void Composition::ready(Component& component, const std::string& status) {
  std::lock_guard<std::mutex> lock(mutex_);
  component.state_ = Component::State::ready;
  component.status_ = status;
  if (!sent_ready_ && all_ready_locked()) {
    sent_ready_ = true;
    notify_locked("READY=1\nSTATUS=" + joined_status_locked());
  } else {
    notify_locked("STATUS=" + joined_status_locked());
  }
}

void Composition::status(Component& component, const std::string& status) {
  std::lock_guard<std::mutex> lock(mutex_);
  component.status_ = status;
  notify_locked("STATUS=" + joined_status_locked());
}

void Composition::watchdog(Component& component) {
  if (watchdog_interval_ns_ == 0) return;
  component.pinged_.store(true, std::memory_order_relaxed);
  // A quarter of the interval: the slowest component's own ping period (e.g. the gateway's
  // status period) then sets the rate, with margin below systemd's limit.
  const std::uint64_t now = monotonic_ns();
  if (now - last_watchdog_ns_.load(std::memory_order_relaxed) < watchdog_interval_ns_ / 4) return;
  std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock() || !sent_ready_) return;
  for (const auto& c : components_) {
    if (c->state_ != Component::State::finished && !c->pinged_.load(std::memory_order_relaxed)) {
      return;  // one component silent: systemd must see the container as hung
    }
  }
  for (const auto& c : components_) c->pinged_.store(false, std::memory_order_relaxed);
  last_watchdog_ns_.store(now, std::memory_order_relaxed);
  watchdogs_sent_.fetch_add(1);
  notify_locked("WATCHDOG=1");
}

void Composition::stopping(Component&) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (sent_stopping_) return;
  sent_stopping_ = true;
  notify_locked("STOPPING=1");
}

void Composition::finished(Component& component) {
  std::lock_guard<std::mutex> lock(mutex_);
  component.state_ = Component::State::finished;
  if (!sent_ready_ && !sent_stopping_ && all_ready_locked()) {
    sent_ready_ = true;
    notify_locked("READY=1\nSTATUS=" + joined_status_locked());
  }
}

}  // namespace exo::service
