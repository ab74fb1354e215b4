// exo::rt real-time set-up where the system permits it (root, CAP_SYS_NICE or an RLIMIT_RTPRIO;
// CAP_IPC_LOCK or an RLIMIT_MEMLOCK): applied, read back from the kernel, inherited by threads
// created afterwards, and undone by make_thread_normal(). Where not permitted every test skips
// with the reason (CTest reports the binary as skipped: exit 77, SKIP_RETURN_CODE).
#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <fstream>
#include <string>
#include <thread>

#include "rt/realtime.hpp"

namespace {

std::vector<int> affinity_now() {
  cpu_set_t set;
  CPU_ZERO(&set);
  EXPECT_EQ(pthread_getaffinity_np(pthread_self(), sizeof set, &set), 0);
  std::vector<int> cpus;
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (CPU_ISSET(cpu, &set)) cpus.push_back(cpu);
  }
  return cpus;
}

// Runs the body on a fresh thread, so the test binary's main thread keeps its scheduling.
template <class Body>
void on_new_thread(Body&& body) {
  std::thread(std::forward<Body>(body)).join();
}

TEST(RealtimePrivileged, FifoPriorityIsAppliedReadBackAndUndone) {
  exo::rt::RtResult result;
  int policy = -1, priority = -1, policy_after = -1;
  on_new_thread([&] {
    result = exo::rt::set_thread_fifo(42);
    if (!result.applied) return;
    policy = sched_getscheduler(0);  // 0: the calling thread
    sched_param param{};
    int ignored = 0;
    pthread_getschedparam(pthread_self(), &ignored, &param);
    priority = param.sched_priority;
    exo::rt::make_thread_normal();
    policy_after = sched_getscheduler(0);
  });
  if (!result.applied) GTEST_SKIP() << "not permitted here: " << result.describe();
  EXPECT_EQ(result.describe(), "SCHED_FIFO priority 42");
  EXPECT_EQ(policy, SCHED_FIFO);
  EXPECT_EQ(priority, 42);
  EXPECT_EQ(policy_after, SCHED_OTHER);
}

// What run_node relies on: threads created after the main thread went real-time (Fast DDS's
// among them) run with its policy and priority.
TEST(RealtimePrivileged, ThreadsCreatedAfterwardsInheritThePolicy) {
  exo::rt::RtResult result;
  exo::rt::ThreadScheduling child;
  on_new_thread([&] {
    result = exo::rt::set_thread_fifo(17);
    if (!result.applied) return;
    std::thread([&] { child = exo::rt::current_thread_scheduling(); }).join();
  });
  if (!result.applied) GTEST_SKIP() << "not permitted here: " << result.describe();
  EXPECT_EQ(child.policy, SCHED_FIFO);
  EXPECT_EQ(child.priority, 17);
}

TEST(RealtimePrivileged, AffinityIsAppliedReadBackAndRestored) {
  const std::vector<int> before = affinity_now();
  ASSERT_FALSE(before.empty());
  exo::rt::RtResult result;
  std::vector<int> pinned, restored;
  on_new_thread([&] {
    result = exo::rt::set_thread_affinity({before.back()});
    if (!result.applied) return;
    pinned = affinity_now();
    exo::rt::make_thread_normal();
    restored = affinity_now();
  });
  if (!result.applied) GTEST_SKIP() << "not permitted here: " << result.describe();
  EXPECT_EQ(pinned, std::vector<int>{before.back()});
  EXPECT_EQ(restored, before);
}

TEST(RealtimePrivileged, MemoryIsLockedAndPrefaulted) {
  const exo::rt::RtResult result = exo::rt::lock_memory({64 * 1024, 4 * 1024 * 1024});
  if (!result.applied) GTEST_SKIP() << "not permitted here: " << result.describe();
  std::ifstream status("/proc/self/status");
  std::string line, locked;
  while (std::getline(status, line)) {
    if (line.rfind("VmLck:", 0) == 0) locked = line;
  }
  munlockall();
  ASSERT_FALSE(locked.empty());
  // "VmLck:     123456 kB": more than the pre-faulted heap.
  EXPECT_GT(std::stol(locked.substr(6)), 4 * 1024) << locked;
}

}  // namespace
