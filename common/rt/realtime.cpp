#include "rt/realtime.hpp"

#include <alloca.h>
#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace exo::rt {
namespace {

std::string errno_label(int error) {
  const char* name = strerrorname_np(error);
  return name != nullptr ? std::string(name) : "errno " + std::to_string(error);
}

RtResult applied(std::string step) {
  RtResult r;
  r.applied = true;
  r.step = std::move(step);
  return r;
}

RtResult failed(std::string step, int error, std::string why) {
  RtResult r;
  r.step = std::move(step);
  r.error = error;
  r.reason = why + " (" + errno_label(error) + ")";
  return r;
}

std::string limit_text(int resource) {
  rlimit limit{};
  if (getrlimit(resource, &limit) != 0) return "unknown";
  if (limit.rlim_cur == RLIM_INFINITY) return "unlimited";
  return std::to_string(limit.rlim_cur);
}

// The affinity a thread had before this process first pinned one (for make_thread_normal).
cpu_set_t g_affinity_before_pinning;
std::atomic<bool> g_pinned{false};

std::vector<int> cpus_of(const cpu_set_t& set) {
  std::vector<int> cpus;
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (CPU_ISSET(cpu, &set)) cpus.push_back(cpu);
  }
  return cpus;
}

// Touches `bytes` of stack below the caller's frame. noinline and a volatile write per page so
// the compiler cannot drop it.
__attribute__((noinline)) void prefault_stack(std::size_t bytes) {
  if (bytes == 0) return;
  volatile char* stack = static_cast<volatile char*>(alloca(bytes));
  const std::size_t page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  for (std::size_t i = 0; i < bytes; i += page) stack[i] = 0;
  stack[bytes - 1] = 0;
}

void prefault_heap(std::size_t bytes) {
  if (bytes == 0) return;
  auto* heap = static_cast<volatile char*>(std::malloc(bytes));
  if (heap == nullptr) return;
  const std::size_t page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  for (std::size_t i = 0; i < bytes; i += page) heap[i] = 0;
  std::free(const_cast<char*>(heap));
}

}  // namespace

std::string RtResult::describe() const { return applied ? step : step + ": " + reason; }

RtResult lock_memory(const MemoryLockConfig& config) {
  const std::string step = "memory locked (mlockall)";
#ifdef EXO_SANITIZER_BUILD
  // ASan and TSan reserve terabytes of shadow address space at start-up, which MCL_CURRENT would
  // try to make resident (as root nothing stops it).
  (void)config;
  return failed(step, ENOTSUP, "not in a sanitizer build (its shadow memory cannot be locked)");
#endif
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    const int error = errno;
    if (error == ENOMEM) {
      return failed(step, error,
                    "the locked-memory limit is too small (RLIMIT_MEMLOCK " +
                        limit_text(RLIMIT_MEMLOCK) +
                        " bytes: ulimit -l unlimited, systemd LimitMEMLOCK=infinity, or run as "
                        "root)");
    }
    if (error == EPERM) return failed(step, error, "not permitted (needs root or CAP_IPC_LOCK)");
    return failed(step, error, std::strerror(error));
  }
  // Freed memory stays in the heap (no trim) and large blocks come from the heap, not from
  // fresh mmaps that would fault in again: what was touched once stays resident.
  mallopt(M_TRIM_THRESHOLD, -1);
  mallopt(M_MMAP_MAX, 0);
  prefault_stack(config.prefault_stack_bytes);
  prefault_heap(config.prefault_heap_bytes);
  return applied(step);
}

RtResult set_thread_fifo(int priority) {
  const std::string step = "SCHED_FIFO priority " + std::to_string(priority);
  const int min = sched_get_priority_min(SCHED_FIFO), max = sched_get_priority_max(SCHED_FIFO);
  if (priority < min || priority > max) {
    return failed(step, EINVAL,
                  "the priority must be " + std::to_string(min) + ".." + std::to_string(max));
  }
  sched_param param{};
  param.sched_priority = priority;
  const int error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  if (error == 0) return applied(step);
  if (error == EPERM) {
    return failed(step, error,
                  "not permitted: needs root or CAP_SYS_NICE, or RLIMIT_RTPRIO >= " +
                      std::to_string(priority) + " (now " + limit_text(RLIMIT_RTPRIO) +
                      "; ulimit -r, systemd LimitRTPRIO=); a container or cgroup without a "
                      "real-time budget refuses it even to root");
  }
  return failed(step, error, std::strerror(error));
}

RtResult set_thread_affinity(const std::vector<int>& cpus) {
  const std::string step = "CPU affinity " + format_cpu_list(cpus);
  if (cpus.empty()) return failed(step, EINVAL, "no CPU given");
  cpu_set_t set;
  CPU_ZERO(&set);
  for (int cpu : cpus) {
    if (cpu < 0 || cpu >= CPU_SETSIZE) return failed(step, EINVAL, "no such CPU");
    CPU_SET(cpu, &set);
  }
  cpu_set_t before;
  CPU_ZERO(&before);
  const bool have_before = pthread_getaffinity_np(pthread_self(), sizeof before, &before) == 0;
  const int error = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
  if (error == EINVAL) {
    return failed(step, error,
                  "none of these CPUs is online or allowed for this process (allowed: " +
                      (have_before ? format_cpu_list(cpus_of(before)) : std::string("?")) + ")");
  }
  if (error != 0) return failed(step, error, std::strerror(error));
  if (have_before && !g_pinned.load(std::memory_order_acquire)) {
    g_affinity_before_pinning = before;
    g_pinned.store(true, std::memory_order_release);
  }
  return applied(step);
}

RtResult make_thread_normal() {
  sched_param param{};
  param.sched_priority = 0;
  const int error = pthread_setschedparam(pthread_self(), SCHED_OTHER, &param);
  if (error != 0) return failed("SCHED_OTHER", error, std::strerror(error));
  if (g_pinned.load(std::memory_order_acquire)) {
    const int affinity_error = pthread_setaffinity_np(
        pthread_self(), sizeof g_affinity_before_pinning, &g_affinity_before_pinning);
    if (affinity_error != 0) {
      return failed("SCHED_OTHER, affinity restored", affinity_error,
                    std::strerror(affinity_error));
    }
    return applied("SCHED_OTHER, affinity restored");
  }
  return applied("SCHED_OTHER");
}

ThreadScheduling current_thread_scheduling() {
  ThreadScheduling s;
  sched_param param{};
  if (pthread_getschedparam(pthread_self(), &s.policy, &param) == 0)
    s.priority = param.sched_priority;
  cpu_set_t set;
  CPU_ZERO(&set);
  if (pthread_getaffinity_np(pthread_self(), sizeof set, &set) == 0) s.cpus = cpus_of(set);
  return s;
}

const char* policy_name(int policy) {
  switch (policy) {
    case SCHED_OTHER:
      return "SCHED_OTHER";
    case SCHED_FIFO:
      return "SCHED_FIFO";
    case SCHED_RR:
      return "SCHED_RR";
    case SCHED_BATCH:
      return "SCHED_BATCH";
    case SCHED_IDLE:
      return "SCHED_IDLE";
    default:
      return "unknown";
  }
}

std::vector<int> parse_cpu_list(const std::string& text) {
  std::vector<int> cpus;
  if (text.empty()) return cpus;
  const long configured = sysconf(_SC_NPROCESSORS_CONF);
  auto bad = [&](const std::string& why) {
    return std::invalid_argument("CPU list '" + text + "': " + why +
                                 " (expected e.g. 1, 0,1 or 0-3; this machine has CPUs 0-" +
                                 std::to_string(configured - 1) + ")");
  };
  auto number = [&](const std::string& item) {
    if (item.empty() || item.find_first_not_of("0123456789") != std::string::npos) {
      throw bad("'" + item + "' is not a CPU number");
    }
    if (item.size() > 6) throw bad("CPU " + item + " does not exist");
    const int cpu = std::stoi(item);
    if (cpu >= configured || cpu >= CPU_SETSIZE) throw bad("CPU " + item + " does not exist");
    return cpu;
  };
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, comma - start);
    const std::size_t dash = item.find('-');
    if (dash == std::string::npos) {
      cpus.push_back(number(item));
    } else {
      const int first = number(item.substr(0, dash)), last = number(item.substr(dash + 1));
      if (last < first) throw bad("range '" + item + "' runs backwards");
      for (int cpu = first; cpu <= last; ++cpu) cpus.push_back(cpu);
    }
    start = comma + 1;
  }
  std::sort(cpus.begin(), cpus.end());
  cpus.erase(std::unique(cpus.begin(), cpus.end()), cpus.end());
  return cpus;
}

std::string format_cpu_list(const std::vector<int>& cpus) {
  std::string text;
  for (int cpu : cpus) text += (text.empty() ? "" : ",") + std::to_string(cpu);
  return text;
}

std::uint64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000'000ULL +
         static_cast<std::uint64_t>(ts.tv_nsec);
}

void sleep_until_ns(std::uint64_t deadline_ns) noexcept {
  const timespec deadline{static_cast<time_t>(deadline_ns / 1'000'000'000ULL),
                          static_cast<long>(deadline_ns % 1'000'000'000ULL)};
  // clock_nanosleep returns the error number (not -1/errno). With TIMER_ABSTIME an interrupted
  // sleep is simply repeated with the same deadline.
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR) {
  }
}

}  // namespace exo::rt
