#pragma once
// The real-time options every service shares and their application by run_node():
//   --rt auto|on|off     auto (default): lock memory and run SCHED_FIFO where permitted, else
//                        one warning saying what was refused and why, and carry on; on: the
//                        same, but refused is a failure (exit 1); off: nothing.
//   --rt-priority N      SCHED_FIFO priority 1..99 of the service's real-time threads; 0: not
//                        real-time. The default is the service's own (default_rt_priority).
//   --cpu-affinity LIST  pin them to these CPUs ("1", "0,1", "0-1"); empty: no pinning.
// run_node() applies them to the main thread before the DDS participant is created, so every
// thread created later -- Fast DDS's receive and event threads, whose callbacks are the
// estimator's and gait classifier's 1 kHz path -- inherits the policy (glibc creates threads
// with PTHREAD_INHERIT_SCHED). Our helper threads off the 1 kHz path (BackgroundThread) return to
// SCHED_OTHER.
#include <string>
#include <vector>

#include <spdlog/logger.h>

#include "service/service_options.hpp"

namespace exo::service {

enum class RtMode { kAuto, kOn, kOff };

// The default SCHED_FIFO priority of each service; 0: never real-time unless asked for.
//   exo-sim-nodes 80 > exo-gateway 70 > exo-estimator 60 > exo-controller 50 > exo-gait 40;
//   exo-learner, exo-monitor: 0.
// Why this order: a sample travels sim-nodes -> gateway -> estimator -> controller -> gateway,
// and each stage only runs for microseconds once its input is there. Upstream above downstream
// means a stage never preempts the one that is producing its next input, so on a shared CPU a
// sample goes through the chain in order, and the work of a downstream stage cannot delay the
// next sample's entry. The simulated nodes are on top because they stand in for the node
// controllers' hardware timers: their 1 kHz clock is the reference every latency is measured
// against. The gateway is the chain's first and last hop (feedback in, the command frame out):
// above everything it serves. The gait classifier is below the controller because the
// controller takes the newest gait phase (plantar pressure is 100 Hz) and never waits for it.
// The learner (DDPG updates of milliseconds) and the monitor (files, plots) are not on the 1 kHz
// path: SCHED_OTHER, so they can never delay it.
int default_rt_priority(const std::string& service_name);

// The options, checked (a bad mode, priority or CPU list throws ConfigError: exit 2).
struct RealtimePlan {
  RtMode mode = RtMode::kAuto;
  int priority = 0;
  std::vector<int> cpus;
};
RealtimePlan realtime_plan(const CommonSettings& settings);

// What run_node() applied to the main thread and the process.
struct RealtimeState {
  bool memory_locked = false;
  bool fifo = false;      // the main thread runs SCHED_FIFO
  int priority = 0;       // its priority (0: not real-time)
  std::vector<int> cpus;  // pinned to these CPUs (empty: not pinned)
  std::string summary;    // the one start-up line
};

// Applies `plan` to the calling thread (and the process's memory) and logs one line: info with
// what was applied, or under --rt auto one warning with what was refused and why. Under
// --rt on anything refused throws std::runtime_error (exit 1).
RealtimeState apply_realtime(const RealtimePlan& plan, const std::string& service_name,
                             spdlog::logger& log);

}  // namespace exo::service
