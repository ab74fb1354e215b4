#pragma once
// The node runtime every service main runs on, in this order:
//
//   1. options   ServiceOptions parses the command line and the YAML config (--help: exit 0; a bad
//                option, value or config key: one line on stderr, exit 2)
//   2. logger    one structured line per event on stderr (make_logger), level from --log-level
//   3. signals   SIGINT/SIGTERM request a clean stop (node.running() turns false)
//      (configure: with run_node(options, argc, argv, configure, body), the service's own
//                checks and cores are built here, so a bad configuration is one line, exit 2,
//                before the security check and anything below runs; exo-learner does, the
//                others still validate inside their body, after the real-time line)
//   4. real time --rt auto|on|off, --rt-priority, --cpu-affinity (service/realtime_setup.hpp):
//                memory locked and SCHED_FIFO (and pinning) on the calling thread, so every
//                thread created later inherits it -- but the DDS participant's own threads, which
//                node.dds() creates at SCHED_OTHER (see Node::dds()); one log line
//   5. systemd   sd_notify READY / STATUS / WATCHDOG / STOPPING (no-ops outside systemd)
//   6. DDS       node.dds(): the process's one DdsContext, created on first use from the common
//                options (a service that exits early, e.g. exo-gait --joints 1, never joins DDS)
//   7. status    PeriodicSchedule: periodic status/log lines on the absolute monotonic grid
//   8. exit code one map for every service:
//        0  clean stop (signal, --duration reached, --help)
//        1  runtime failure: any other exception escaping the body (a CAN bus that cannot be
//           opened, an unusable checkpoint, a diverged plant, real time refused under
//           --rt on, ...) or the body returning 1
//        2  bad configuration or command line: a CLI/YAML error, ConfigError (validate_config()
//           turns any exception of a validation step into one; exo-learner throws one for a
//           checkpoint of another state size than it builds), and DdsError, i.e. an unusable
//           QoS file or profile or a bad DDS domain id (those are configuration too)
//
//   int main(int argc, char** argv) {
//     service::ServiceOptions options("exo-x", "what it does");
//     options.add("joints", joints, "...");
//     return service::run_node(options, argc, argv, [&](service::Node& node) {
//       auto core = service::validate_config([&] { return std::make_unique<Core>(config); });
//       topics::kJointState::Writer writer(node.dds(), topics::kJointState);   // endpoints
//       node.ready("running");
//       while (node.running()) { ...; node.watchdog(); }
//       node.stopping();
//       return service::kExitOk;
//     });
//   }
//
// The endpoints are the body's locals, so they are destroyed before the context that Node owns.
#include <memory>
#include <string>
#include <thread>
#include <type_traits>
#include <utility>

#include <spdlog/logger.h>

#include "dds/context.hpp"
#include "rt/realtime.hpp"
#include "service/composition.hpp"
#include "service/realtime_setup.hpp"
#include "service/run_service.hpp"
#include "service/service_options.hpp"
#include "service/service_runtime.hpp"

namespace exo::service {

class Node {
 public:
  Node(const ServiceOptions& options, std::shared_ptr<spdlog::logger> log,
       RealtimeState realtime = {});
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  const std::string& name() const { return name_; }
  spdlog::logger& log() { return *log_; }
  const CommonSettings& common() const { return common_; }
  // What run_node() applied to the main thread (SCHED_FIFO, priority, memory lock, CPUs).
  const RealtimeState& realtime() const { return realtime_; }

  // The process's DDS participant, created on the first call (throws DdsError: exit 2).
  dds::DdsContext& dds();

  // False once SIGINT/SIGTERM arrived (or request_shutdown()); in a container also once this
  // node's component was asked to stop, on whichever thread asks (composition.hpp).
  bool running() const {
    return !shutdown_requested() && !(component_ != nullptr && component_->stop_requested());
  }

  SystemdNotifier& notifier() { return notifier_; }
  void ready(const std::string& status) { notifier_.ready(status); }
  void status(const std::string& status) { notifier_.status(status); }
  void watchdog() { notifier_.watchdog(); }
  void stopping() { notifier_.stopping(); }

 private:
  std::string name_;
  Component* component_;  // the container's component this node runs as (nullptr: a process)
  CommonSettings common_;
  RealtimeState realtime_;
  void restore_realtime();  // the calling thread back to realtime_ (throws if refused)
  std::shared_ptr<spdlog::logger> log_;
  SystemdNotifier notifier_;
  std::unique_ptr<dds::DdsContext> dds_;
};

// Runs a configuration step; any exception it throws becomes a ConfigError (exit 2) with the
// same message. Returns what the step returns.
template <class Step>
auto validate_config(Step&& step) -> decltype(step()) {
  try {
    return step();
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    throw ConfigError(e.what());
  }
}

// Steps 1-8 above around `body(Node&, C&) -> int`, with a configuration step between the options
// (1) and the rest: `configure() -> C` builds what the service runs on from its options (checked
// configs, cores) before anything else happens, so a bad configuration is its one line and exit 2
// (validate_config) before the security check, real time (and its log line) or the node exist.
template <class Configure, class Body>
int run_node(ServiceOptions& options, int argc, char** argv, Configure&& configure, Body&& body) {
  if (!options.parse(argc, argv)) return options.exit_code();
  auto log = make_logger(options.service_name(), options.common().log_level,
                         options.common().insecure);
  install_shutdown_handlers();
  return run_service(*log, [&]() -> int {
    try {
      auto configured = validate_config(std::forward<Configure>(configure));
      // Before the Node (and so before any DDS thread): a bad value is exit 2, refused under
      // --rt on exit 1; missing DDS-Security credentials exit 2.
      validate_config([&] { check_security(options.common(), options.service_name()); });
      if (options.common().insecure) {
        log->warn("DDS-Security OFF (--insecure): any process on this host can join this domain, "
                  "command the actuators and read every topic");
      }
      const RealtimePlan plan = validate_config([&] { return realtime_plan(options.common()); });
      Node node(options, log, apply_realtime(plan, options.service_name(), *log));
      return body(node, configured);
    } catch (const ConfigError& e) {
      // A check across keys (the options' own ranges are checked while parsing): say where the
      // values came from.
      if (options.common().config_file.empty()) throw;
      throw ConfigError(options.common().config_file + " (or the command line): " + e.what());
    }
  });
}

// Steps 1-8 above around `body(Node&) -> int` (a body that validates its own configuration, after
// real time is applied).
template <class Body>
int run_node(ServiceOptions& options, int argc, char** argv, Body&& body) {
  return run_node(
      options, argc, argv, [] { return 0; }, [&](Node& node, int&) { return body(node); });
}

// A service's helper thread (e.g. the controller's batch publisher) that loops while
// node.running(). It is off the 1 kHz path by definition: it starts by returning to SCHED_OTHER
// (and the affinity from before --cpu-affinity), whatever it inherited from the real-time thread
// that created it. Destroying it requests the shutdown and joins, so an exception that unwinds the
// body stops the thread instead of terminating the process (std::thread's destructor would).
class BackgroundThread {
 public:
  template <class Loop>
  explicit BackgroundThread(Loop&& loop)
      : thread_([loop = std::forward<Loop>(loop)]() mutable {
          rt::make_thread_normal();
          loop();
        }) {}
  ~BackgroundThread() { join(); }
  BackgroundThread(const BackgroundThread&) = delete;
  BackgroundThread& operator=(const BackgroundThread&) = delete;
  // Waits for the loop to end (it must be ending: node.running() false or its own condition).
  void join() {
    if (!thread_.joinable()) return;
    request_shutdown();
    thread_.join();
  }

 private:
  std::thread thread_;
};

// Due once per period on CLOCK_MONOTONIC (first due one period after construction); after a
// stall it resumes on the grid instead of firing a burst of catch-up periods.
class PeriodicSchedule {
 public:
  explicit PeriodicSchedule(std::uint64_t period_ns, std::uint64_t now_ns = monotonic_ns())
      : period_ns_(period_ns), next_ns_(now_ns + period_ns) {}
  bool due(std::uint64_t now_ns = monotonic_ns()) {
    if (now_ns < next_ns_) return false;
    next_ns_ += period_ns_;
    if (next_ns_ <= now_ns) next_ns_ = now_ns + period_ns_;
    return true;
  }
  std::uint64_t period_ns() const { return period_ns_; }

 private:
  std::uint64_t period_ns_;
  std::uint64_t next_ns_;
};

}  // namespace exo::service
