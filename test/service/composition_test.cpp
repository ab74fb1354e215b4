// Several nodes in one process (common/service/composition.hpp): each component's stop request is
// its own, systemd hears one READY=1 once every component is ready and a WATCHDOG=1 only while
// every component pings, and a component leaves the process's default logger alone. systemd is a
// datagram socket of this test (NOTIFY_SOCKET). Nothing here sets the process-wide stop flag.
#include "service/composition.hpp"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "service/node.hpp"
#include "service/service_runtime.hpp"

namespace {

using namespace exo::service;
using namespace std::chrono_literals;

// A fake systemd: NOTIFY_SOCKET points at a datagram socket this test reads.
class FakeSystemd {
 public:
  explicit FakeSystemd(const char* watchdog_usec = nullptr) {
    path_ = "/tmp/exo_composition_test_" + std::to_string(getpid()) + ".sock";
    unlink(path_.c_str());
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    path_.copy(address.sun_path, sizeof(address.sun_path) - 1);
    EXPECT_EQ(bind(fd_, reinterpret_cast<sockaddr*>(&address), sizeof(address)), 0);
    setenv("NOTIFY_SOCKET", path_.c_str(), 1);
    if (watchdog_usec != nullptr) setenv("WATCHDOG_USEC", watchdog_usec, 1);
  }
  ~FakeSystemd() {
    unsetenv("NOTIFY_SOCKET");
    unsetenv("WATCHDOG_USEC");
    close(fd_);
    unlink(path_.c_str());
  }
  // Every message received so far.
  std::vector<std::string> messages() {
    std::vector<std::string> all;
    char buffer[4096];
    ssize_t n = 0;
    while ((n = recv(fd_, buffer, sizeof(buffer), 0)) > 0)
      all.emplace_back(buffer, static_cast<std::size_t>(n));
    return all;
  }

 private:
  std::string path_;
  int fd_ = -1;
};

int count_starting_with(const std::vector<std::string>& messages, const std::string& prefix) {
  int n = 0;
  for (const auto& m : messages) n += m.rfind(prefix, 0) == 0 ? 1 : 0;
  return n;
}

TEST(Composition, ReadyOnlyOnceEveryComponentIsReady) {
  FakeSystemd systemd;
  Composition composition;
  Component& gateway = composition.add("gateway");
  Component& controller = composition.add("controller");
  composition.ready(gateway, "bus up");
  auto messages = systemd.messages();
  EXPECT_EQ(count_starting_with(messages, "READY=1"), 0);
  EXPECT_EQ(count_starting_with(messages, "STATUS=gateway: bus up"), 1);
  EXPECT_FALSE(composition.all_ready());

  composition.ready(controller, "waiting for joint states");
  messages = systemd.messages();
  ASSERT_EQ(messages.size(), 1u);
  EXPECT_EQ(messages[0], "READY=1\nSTATUS=gateway: bus up; controller: waiting for joint states");
  EXPECT_TRUE(composition.sent_ready());

  composition.status(controller, "commands 10");
  composition.ready(controller, "again");  // READY=1 is sent once
  messages = systemd.messages();
  EXPECT_EQ(count_starting_with(messages, "READY=1"), 0);
  EXPECT_EQ(count_starting_with(messages, "STATUS=gateway: bus up; controller: commands 10"), 1);

  composition.stopping(gateway);
  composition.stopping(controller);
  EXPECT_EQ(count_starting_with(systemd.messages(), "STOPPING=1"), 1);
}

// exo-gait --joints 1 returns 0 without ever being ready: it must not hold READY=1 back.
TEST(Composition, AComponentThatFinishedDoesNotHoldReadyBack) {
  FakeSystemd systemd;
  Composition composition;
  Component& gait = composition.add("gait");
  Component& controller = composition.add("controller");
  composition.ready(controller, "running");
  EXPECT_EQ(count_starting_with(systemd.messages(), "READY=1"), 0);
  composition.finished(gait);
  EXPECT_EQ(count_starting_with(systemd.messages(), "READY=1"), 1);
}

TEST(Composition, WatchdogOnlyWhileEveryRunningComponentPings) {
  FakeSystemd systemd("200000");  // 200 ms: a WATCHDOG=1 is due every 50 ms at most
  Composition composition;
  Component& fast = composition.add("controller");
  Component& slow = composition.add("gateway");
  composition.ready(fast, "");
  composition.ready(slow, "");
  systemd.messages();
  for (int i = 0; i < 20; ++i) {  // 200 ms of the controller alone: the gateway hangs
    composition.watchdog(fast);
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(count_starting_with(systemd.messages(), "WATCHDOG=1"), 0);
  composition.watchdog(slow);
  EXPECT_EQ(count_starting_with(systemd.messages(), "WATCHDOG=1"), 1);
  // Rate-limited ...
  composition.watchdog(fast);
  EXPECT_EQ(count_starting_with(systemd.messages(), "WATCHDOG=1"), 0);
  // ... and each WATCHDOG=1 needs a ping of both since the last one.
  std::this_thread::sleep_for(60ms);
  composition.watchdog(fast);
  EXPECT_EQ(count_starting_with(systemd.messages(), "WATCHDOG=1"), 0);
  composition.watchdog(slow);
  EXPECT_EQ(count_starting_with(systemd.messages(), "WATCHDOG=1"), 1);
  // A finished component no longer counts.
  composition.finished(slow);
  std::this_thread::sleep_for(60ms);
  composition.watchdog(fast);
  EXPECT_EQ(count_starting_with(systemd.messages(), "WATCHDOG=1"), 1);
  EXPECT_EQ(composition.watchdogs_sent(), 3u);
}

TEST(Composition, WithoutSystemdNothingIsSent) {
  Composition composition;  // NOTIFY_SOCKET unset
  Component& c = composition.add("gateway");
  composition.ready(c, "x");
  composition.watchdog(c);
  EXPECT_TRUE(composition.sent_ready());  // the state is kept; only the socket is missing
  EXPECT_EQ(composition.watchdogs_sent(), 0u);
}

// A service's SystemdNotifier made on a component's thread speaks through the composition.
TEST(Composition, ANotifierOnAComponentThreadForwardsToTheComposition) {
  FakeSystemd systemd;
  Composition composition;
  Component& a = composition.add("estimator");
  Component& b = composition.add("gait");
  auto ready_on_thread = [&](Component& c) {
    std::thread([&] {
      ComponentScope scope(c);
      SystemdNotifier notifier(false);  // a component's own --notify-systemd does not matter
      notifier.ready("running");
    }).join();
  };
  ready_on_thread(a);
  EXPECT_EQ(count_starting_with(systemd.messages(), "READY=1"), 0);
  ready_on_thread(b);
  EXPECT_EQ(count_starting_with(systemd.messages(), "READY=1"), 1);
}

TEST(ComponentStop, RequestShutdownOnAComponentThreadStopsThatComponentOnly) {
  Composition composition;
  Component& a = composition.add("a");
  Component& b = composition.add("b");
  EXPECT_EQ(current_component(), nullptr);
  std::thread([&] {
    ComponentScope scope(a);
    EXPECT_EQ(current_component(), &a);
    EXPECT_FALSE(shutdown_requested());
    request_shutdown();
    EXPECT_TRUE(shutdown_requested());
  }).join();
  EXPECT_TRUE(a.stop_requested());
  EXPECT_FALSE(b.stop_requested());
  EXPECT_FALSE(shutdown_requested());  // not the process
  std::thread([&] {
    ComponentScope scope(b);
    EXPECT_FALSE(shutdown_requested());
  }).join();
}

struct Argv {
  explicit Argv(std::vector<std::string> a) : args(std::move(a)) {
    for (auto& s : args) pointers.push_back(s.data());
  }
  int argc() { return static_cast<int>(pointers.size()); }
  char** argv() { return pointers.data(); }
  std::vector<std::string> args;
  std::vector<char*> pointers;
};

// A service body's helper thread (BackgroundThread) loops on node.running(); it is not a
// component thread, so the node must remember its component.
TEST(ComponentStop, NodeRunningSeesItsComponentsStopOnEveryThread) {
  Composition composition;
  Component& component = composition.add("controller");
  std::atomic<bool> helper_stopped{false};
  int code = -1;
  std::thread([&] {
    ComponentScope scope(component);
    Argv a({"exo-test"});
    ServiceOptions options("exo-test", "composition test");
    code = run_node(options, a.argc(), a.argv(), [&](Node& node) {
      std::thread helper([&] {
        while (node.running()) std::this_thread::sleep_for(1ms);
        helper_stopped = true;
      });
      std::this_thread::sleep_for(20ms);
      EXPECT_FALSE(helper_stopped.load());
      component.request_stop();  // what the container does when another component fails
      helper.join();
      EXPECT_FALSE(node.running());
      return kExitOk;
    });
  }).join();
  EXPECT_EQ(code, 0);
  EXPECT_TRUE(helper_stopped.load());
  EXPECT_FALSE(shutdown_requested());
}

TEST(ComponentLogger, AComponentKeepsItsOwnLoggerAndLeavesTheDefaultAlone) {
  auto process_logger = make_logger("exo-chain", "info");
  EXPECT_EQ(spdlog::default_logger()->name(), "exo-chain");
  Composition composition;
  Component& component = composition.add("gateway");
  std::thread([&] {
    ComponentScope scope(component);
    auto own = make_logger("exo-gateway", "debug");
    EXPECT_EQ(own->name(), "exo-gateway");
    EXPECT_EQ(own->level(), spdlog::level::debug);
  }).join();
  EXPECT_EQ(spdlog::default_logger()->name(), "exo-chain");
  // Outside a container the service's logger is the default, as before.
  make_logger("exo-gateway", "info");
  EXPECT_EQ(spdlog::default_logger()->name(), "exo-gateway");
}

}  // namespace
