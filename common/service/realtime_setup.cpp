#include "service/realtime_setup.hpp"

#include <map>
#include <stdexcept>

#include "rt/realtime.hpp"

namespace exo::service {
namespace {

std::string join(const std::vector<std::string>& parts, const char* separator) {
  std::string text;
  for (const auto& p : parts) text += (text.empty() ? "" : separator) + p;
  return text;
}

}  // namespace

int default_rt_priority(const std::string& service_name) {
  // The order and why: realtime_setup.hpp.
  static const std::map<std::string, int> kPriorities{{"exo-sim-nodes", 80},
                                                      {"exo-gateway", 70},
                                                      {"exo-estimator", 60},
                                                      {"exo-controller", 50},
                                                      {"exo-gait", 40}};
  const auto it = kPriorities.find(service_name);
  return it == kPriorities.end() ? 0 : it->second;
}

RealtimePlan realtime_plan(const CommonSettings& settings) {
  RealtimePlan plan;
  if (settings.rt == "auto") {
    plan.mode = RtMode::kAuto;
  } else if (settings.rt == "on") {
    plan.mode = RtMode::kOn;
  } else if (settings.rt == "off") {
    plan.mode = RtMode::kOff;
  } else {
    throw ConfigError("rt must be auto, on or off, got '" + settings.rt + "'");
  }
  if (settings.rt_priority < 0 || settings.rt_priority > 99) {
    throw ConfigError("rt_priority must be 1..99 (0: not real-time), got " +
                      std::to_string(settings.rt_priority));
  }
  plan.priority = settings.rt_priority;
  if (plan.mode == RtMode::kOn && plan.priority == 0) {
    throw ConfigError(
        "--rt on needs a SCHED_FIFO priority: this service is not real-time by "
        "default, give --rt-priority 1..99");
  }
  try {
    plan.cpus = rt::parse_cpu_list(settings.cpu_affinity);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(std::string("cpu_affinity: ") + e.what());
  }
  return plan;
}

RealtimeState apply_realtime(const RealtimePlan& plan, const std::string& service_name,
                             spdlog::logger& log) {
  RealtimeState state;
  if (plan.mode == RtMode::kOff) {
    state.summary = "real-time: off (--rt off)";
    log.info("{}", state.summary);
    return state;
  }
  if (plan.priority == 0) {
    state.summary = "real-time: off (" + service_name +
                    " is not on the 1 kHz path; --rt-priority N makes it real-time)";
    log.info("{}", state.summary);
    return state;
  }
  const rt::MemoryLockConfig memory;
#ifdef EXO_SANITIZER_BUILD
  // ASan and TSan reserve terabytes of shadow address space at start-up; mlockall(MCL_CURRENT)
  // would try to make it resident. Sanitizer trees check correctness, not latency: no lock.
  const rt::RtResult memory_result{true, 0, "memory locked (mlockall)", ""};
  const bool memory_lock_skipped = true;
#else
  const rt::RtResult memory_result = rt::lock_memory(memory);
  const bool memory_lock_skipped = false;
#endif
  std::vector<rt::RtResult> results{memory_result, rt::set_thread_fifo(plan.priority)};
  if (!plan.cpus.empty()) results.push_back(rt::set_thread_affinity(plan.cpus));
  state.memory_locked = results[0].applied && !memory_lock_skipped;
  state.fifo = results[1].applied;
  state.priority = state.fifo ? plan.priority : 0;
  if (results.size() > 2 && results[2].applied) state.cpus = plan.cpus;

  std::vector<std::string> applied, refused;
  if (state.fifo) applied.push_back("SCHED_FIFO priority " + std::to_string(plan.priority));
  if (memory_lock_skipped) applied.push_back("memory not locked (sanitizer build)");
  if (state.memory_locked) {
    applied.push_back("memory locked (" + std::to_string(memory.prefault_heap_bytes >> 20) +
                      " MiB heap, " + std::to_string(memory.prefault_stack_bytes >> 10) +
                      " KiB stack pre-faulted)");
  }
  if (!state.cpus.empty()) applied.push_back("CPUs " + rt::format_cpu_list(state.cpus));
  for (const auto& r : results) {
    if (!r.applied) refused.push_back(r.describe());
  }
  const char* mode = plan.mode == RtMode::kOn ? "--rt on" : "--rt auto";
  if (refused.empty()) {
    state.summary = "real-time: " + join(applied, ", ") + " (" + mode + ")";
    log.info("{}", state.summary);
    return state;
  }
  if (plan.mode == RtMode::kOn) {
    throw std::runtime_error("real-time (--rt on) refused: " + join(refused, "; ") +
                             " (--rt auto runs without it, --rt off turns it off)");
  }
  state.summary = "real-time: not applied: " + join(refused, "; ") +
                  (applied.empty() ? "" : "; applied: " + join(applied, ", ")) +
                  "; running without it (--rt auto; --rt on makes this an error, --rt off "
                  "asks for none)";
  log.warn("{}", state.summary);
  return state;
}

}  // namespace exo::service
