#pragma once
// Several nodes in one process: the node runtime's per-process parts, made per component when a
// container (services/chain, exo-chain) runs service entry points on threads of its own, the way
// a ROS 2 component container does.
//
//                      a service's own process          a component of a container
//   stop               SIGINT/SIGTERM (process flag)    the same signals stop every component;
//                      request_shutdown()               request_shutdown() on a component's thread
//                                                       and Component::request_stop() stop that
//                                                       component only
//   systemd notify     sd_notify from the service       through the Composition: READY=1 once
//                                                       every component is ready, WATCHDOG=1 only
//                                                       while every running component pings,
//                                                       STOPPING=1 once, STATUS joined per name
//   spdlog default     the service's logger             the container's (each component keeps its
//                                                       own named logger for its lines)
//   DDS participant    one                              one per component: Fast DDS delivers
//                                                       between participants of one process
//                                                       intra-process (README, "Composition")
//
// A component is "the component of a thread" (ComponentScope); Node and SystemdNotifier pick it
// up when they are constructed, so a service's main needs no change to run as a component.
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace exo::service {

class Composition;

class Component {
 public:
  Component(Composition& owner, std::string name) : owner_(owner), name_(std::move(name)) {}
  Component(const Component&) = delete;
  Component& operator=(const Component&) = delete;

  const std::string& name() const { return name_; }
  Composition& composition() { return owner_; }

  // This component's own stop request (the process-wide one stops every component).
  void request_stop() { stop_.store(true); }
  bool stop_requested() const { return stop_.load(std::memory_order_relaxed); }

 private:
  friend class Composition;
  enum class State { starting, ready, finished };
  Composition& owner_;
  std::string name_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> pinged_{false};  // watchdog() since the last WATCHDOG=1
  State state_ = State::starting;    // guarded by the composition's mutex
  std::string status_;               // guarded by the composition's mutex
};

// The components of one process and their joint systemd state. The notify calls are what a
// component's SystemdNotifier forwards; watchdog() is cheap enough for a 1 kHz loop (an atomic
// store, and no lock unless a WATCHDOG=1 is due).
class Composition {
 public:
  // notify: talk to systemd at all (it also needs NOTIFY_SOCKET, as for a service).
  explicit Composition(bool notify = true);
  Composition(const Composition&) = delete;
  Composition& operator=(const Composition&) = delete;

  // Before any component runs; the reference stays valid for the composition's lifetime.
  Component& add(std::string name);
  const std::vector<std::unique_ptr<Component>>& components() const { return components_; }

  void ready(Component& component, const std::string& status);
  void status(Component& component, const std::string& status);
  void watchdog(Component& component);
  void stopping(Component& component);
  // Its entry point returned: it no longer holds READY=1 or the watchdog back.
  void finished(Component& component);

  // Every component ready or finished, at least one ready (READY=1 was due).
  bool all_ready() const;
  // What the composition sent to systemd so far (READY=1, STOPPING=1, WATCHDOG=1 counts).
  bool sent_ready() const;
  bool sent_stopping() const;
  std::uint64_t watchdogs_sent() const { return watchdogs_sent_.load(); }

 private:
  bool all_ready_locked() const;
  void notify_locked(const std::string& message);
  std::string joined_status_locked() const;

  bool enabled_;
  std::uint64_t watchdog_interval_ns_ = 0;
  std::atomic<std::uint64_t> last_watchdog_ns_{0};
  std::atomic<std::uint64_t> watchdogs_sent_{0};
  mutable std::mutex mutex_;
  std::vector<std::unique_ptr<Component>> components_;
  bool sent_ready_ = false;
  bool sent_stopping_ = false;
};

// The component whose thread this is: nullptr in a service's own process and on threads the
// component did not start itself through ComponentScope (Fast DDS's, a helper thread's; Node
// keeps the component it was made on, so node.running() is right on those too).
Component* current_component();

// Makes `component` this thread's component until the scope ends.
class ComponentScope {
 public:
  explicit ComponentScope(Component& component);
  ~ComponentScope();
  ComponentScope(const ComponentScope&) = delete;
  ComponentScope& operator=(const ComponentScope&) = delete;

 private:
  Component* previous_;
};

}  // namespace exo::service
