#pragma once
// Real-time set-up of a process and its threads (Linux): memory locking with pre-faulting,
// SCHED_FIFO priority and CPU affinity of the calling thread (and the way back to SCHED_OTHER for
// a helper thread), and an absolute CLOCK_MONOTONIC sleep.
//
// Every set-up step returns an RtResult: applied, or not and why (the errno and a sentence a user
// can act on), so a caller logs one clear warning and carries on, or fails -- the choice is the
// caller's (the services' --rt auto | on, common/service/realtime_setup.hpp). None of these
// functions is meant for the real-time loop itself except sleep_until_ns() and monotonic_ns(),
// which neither allocate nor lock.
//
// Scheduling attributes are per thread. A thread created with the default attributes (glibc:
// PTHREAD_INHERIT_SCHED) inherits its creator's policy, priority and affinity: set them on the
// main thread before any other thread exists (the DDS participant's threads included) and every
// later thread runs real-time too; a helper that is not on the real-time path calls
// make_thread_normal() first.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace exo::rt {

// The outcome of one set-up step.
struct RtResult {
  bool applied = false;
  int error = 0;       // errno of the failing call (0 when applied)
  std::string step;    // what was attempted, e.g. "SCHED_FIFO priority 50"
  std::string reason;  // why it was not applied, in words (empty when applied)

  explicit operator bool() const { return applied; }
  // "SCHED_FIFO priority 50" or "SCHED_FIFO priority 50: not permitted (EPERM): ..."
  std::string describe() const;
};

struct MemoryLockConfig {
  // Touched once so the pages are resident before the loop runs: the calling thread's stack
  // below the current frame, and a heap block that is freed again but, with trimming off, stays
  // in the process for later allocations of non-real-time threads.
  std::size_t prefault_stack_bytes = 256 * 1024;
  std::size_t prefault_heap_bytes = 16 * 1024 * 1024;
};

// mlockall(MCL_CURRENT | MCL_FUTURE), then mallopt(M_TRIM_THRESHOLD = -1, M_MMAP_MAX = 0) so
// freed heap is kept and reused instead of being returned to the kernel (a later allocation
// would fault it in again), then pre-faults the configured stack and heap. Process-wide.
RtResult lock_memory(const MemoryLockConfig& config = {});

// SCHED_FIFO at `priority` (1..99) for the calling thread.
RtResult set_thread_fifo(int priority);
// Pins the calling thread to `cpus` (CPU numbers, e.g. {1} or {0, 1}). The first call remembers
// the affinity the thread had before, for restore in make_thread_normal().
RtResult set_thread_affinity(const std::vector<int>& cpus);
// SCHED_OTHER (nice unchanged) and, if set_thread_affinity() pinned a thread of this process
// before, the affinity from before that pinning. For helper threads that inherited a real-time
// thread's attributes. Dropping priority never needs a privilege.
RtResult make_thread_normal();

// The calling thread's scheduling, read back from the kernel.
struct ThreadScheduling {
  int policy = 0;         // SCHED_OTHER, SCHED_FIFO, ...
  int priority = 0;       // sched_priority (0 for SCHED_OTHER)
  std::vector<int> cpus;  // the CPUs it may run on
};
ThreadScheduling current_thread_scheduling();
const char* policy_name(int policy);  // "SCHED_FIFO", "SCHED_OTHER", ...

// "1", "0,1", "0-3", "0,2-3" -> CPU numbers (sorted, unique); "" -> {} (no pinning). Throws
// std::invalid_argument with the offending text for anything else, or for a CPU this machine
// does not have.
std::vector<int> parse_cpu_list(const std::string& text);
std::string format_cpu_list(const std::vector<int>& cpus);  // {0, 1} -> "0,1"

// CLOCK_MONOTONIC now, in ns.
std::uint64_t monotonic_ns() noexcept;
// Sleeps until CLOCK_MONOTONIC reaches `deadline_ns` (clock_nanosleep TIMER_ABSTIME): a late
// wake-up does not shift the next deadline of a loop that adds its period to the last deadline,
// and a signal (EINTR) resumes the sleep, so it never returns before the deadline. Returns at
// once when the deadline has passed.
void sleep_until_ns(std::uint64_t deadline_ns) noexcept;

}  // namespace exo::rt
