// exo::rt real-time set-up that needs no privilege: the absolute sleep never returns early (also
// when signals interrupt it), refused settings say why, CPU lists parse or fail clearly.
#include "rt/realtime.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/time.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <random>
#include <stdexcept>

namespace {

using exo::rt::monotonic_ns;
using exo::rt::sleep_until_ns;

std::atomic<int> g_alarms{0};
extern "C" void on_alarm(int) { g_alarms.fetch_add(1, std::memory_order_relaxed); }

TEST(AbsoluteSleep, NeverReturnsBeforeItsDeadline) {
  std::mt19937 random(7);
  std::uniform_int_distribution<std::uint64_t> offset_ns(0, 2'000'000);
  for (int i = 0; i < 300; ++i) {
    const std::uint64_t deadline = monotonic_ns() + offset_ns(random);
    sleep_until_ns(deadline);
    const std::uint64_t woke = monotonic_ns();
    ASSERT_GE(woke, deadline) << "iteration " << i << ": " << (deadline - woke) << " ns early";
  }
}

TEST(AbsoluteSleep, SignalsDoNotCutItShort) {
  // SIGALRM every 150 us without SA_RESTART: clock_nanosleep returns EINTR again and again.
  struct sigaction action {};
  action.sa_handler = on_alarm;
  sigemptyset(&action.sa_mask);
  struct sigaction previous {};
  ASSERT_EQ(sigaction(SIGALRM, &action, &previous), 0);
  itimerval timer{};
  timer.it_interval.tv_usec = 150;
  timer.it_value.tv_usec = 150;
  ASSERT_EQ(setitimer(ITIMER_REAL, &timer, nullptr), 0);
  int early = 0;
  for (int i = 0; i < 100; ++i) {
    const std::uint64_t deadline = monotonic_ns() + 1'000'000;
    sleep_until_ns(deadline);
    if (monotonic_ns() < deadline) ++early;
  }
  timer = {};
  setitimer(ITIMER_REAL, &timer, nullptr);
  sigaction(SIGALRM, &previous, nullptr);
  EXPECT_EQ(early, 0);
  EXPECT_GT(g_alarms.load(), 100) << "the sleeps were not interrupted: the test proves nothing";
}

TEST(AbsoluteSleep, APassedDeadlineReturnsAtOnce) {
  const std::uint64_t start = monotonic_ns();
  sleep_until_ns(start - 5'000'000);
  sleep_until_ns(0);
  EXPECT_LT(monotonic_ns() - start, 1'000'000u);
}

TEST(ThreadScheduling, AnImpossiblePriorityIsRefusedWithTheReason) {
  for (int priority : {0, 100, -3}) {
    const exo::rt::RtResult r = exo::rt::set_thread_fifo(priority);
    EXPECT_FALSE(r.applied) << priority;
    EXPECT_EQ(r.error, EINVAL) << priority;
    EXPECT_NE(r.describe().find("1..99"), std::string::npos) << r.describe();
    EXPECT_NE(r.describe().find("EINVAL"), std::string::npos) << r.describe();
  }
}

TEST(ThreadScheduling, AnEmptyOrImpossibleCpuSetIsRefused) {
  EXPECT_FALSE(exo::rt::set_thread_affinity({}).applied);
  const exo::rt::RtResult r = exo::rt::set_thread_affinity({CPU_SETSIZE - 1});
  EXPECT_FALSE(r.applied);
  EXPECT_EQ(r.error, EINVAL);
  EXPECT_FALSE(r.reason.empty());
}

TEST(CpuList, ParsesSinglesListsAndRanges) {
  const long cpus = sysconf(_SC_NPROCESSORS_CONF);
  EXPECT_EQ(exo::rt::parse_cpu_list(""), std::vector<int>{});
  EXPECT_EQ(exo::rt::parse_cpu_list("0"), std::vector<int>{0});
  EXPECT_EQ(exo::rt::parse_cpu_list("0,0"), std::vector<int>{0});
  if (cpus >= 2) {
    EXPECT_EQ(exo::rt::parse_cpu_list("1,0"), (std::vector<int>{0, 1}));
    EXPECT_EQ(exo::rt::parse_cpu_list("0-1"), (std::vector<int>{0, 1}));
    EXPECT_EQ(exo::rt::format_cpu_list(exo::rt::parse_cpu_list("0-1")), "0,1");
  }
}

TEST(CpuList, RejectsWhatIsNotACpuListAndNamesIt) {
  for (const char* text : {"a", "-1", "1-", ",", "0,,1", "1.5", "0 1", "99999", "4096"}) {
    try {
      exo::rt::parse_cpu_list(text);
      ADD_FAILURE() << "accepted '" << text << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  }
  const long cpus = sysconf(_SC_NPROCESSORS_CONF);
  EXPECT_THROW(exo::rt::parse_cpu_list(std::to_string(cpus)), std::invalid_argument);
  if (cpus >= 2) {
    EXPECT_THROW(exo::rt::parse_cpu_list("1-0"), std::invalid_argument);
  }
}

}  // namespace
