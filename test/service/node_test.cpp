#include "service/node.hpp"

#include <gtest/gtest.h>

#include <sched.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace {

using namespace exo::service;

struct Argv {
  explicit Argv(std::vector<std::string> a) : args(std::move(a)) {
    for (auto& s : args) pointers.push_back(s.data());
  }
  int argc() { return static_cast<int>(pointers.size()); }
  char** argv() { return pointers.data(); }
  std::vector<std::string> args;
  std::vector<char*> pointers;
};

template <class Body>
int run(std::vector<std::string> args, Body&& body) {
  Argv a(std::move(args));
  ServiceOptions options("exo-test", "node runtime test");
  return run_node(options, a.argc(), a.argv(), body);
}

TEST(RunNode, BodyResultIsTheExitCode) {
  EXPECT_EQ(run({"exo-test"}, [](Node&) { return kExitOk; }), 0);
  EXPECT_EQ(run({"exo-test"}, [](Node&) { return kExitFailure; }), 1);
}

TEST(RunNode, HelpIsZeroAndABadCommandLineIsTwo) {
  bool ran = false;
  EXPECT_EQ(run({"exo-test", "--help"}, [&](Node&) { return ran = true, 1; }), 0);
  EXPECT_EQ(run({"exo-test", "--no-such-option"}, [&](Node&) { return ran = true, 1; }), 2);
  EXPECT_EQ(run({"exo-test", "--log-level", "loud"}, [&](Node&) { return ran = true, 1; }), 2);
  EXPECT_FALSE(ran);
}

TEST(RunNode, ConfigurationErrorsAreTwoAndOtherFailuresOne) {
  EXPECT_EQ(run({"exo-test"}, [](Node&) -> int { throw ConfigError("bad"); }), 2);
  EXPECT_EQ(run({"exo-test"}, [](Node&) -> int { throw exo::dds::DdsError("no profile"); }), 2);
  EXPECT_EQ(run({"exo-test"}, [](Node&) -> int { throw std::runtime_error("bus gone"); }), 1);
  EXPECT_EQ(run({"exo-test"},
                [](Node&) -> int {
                  validate_config([] { throw std::invalid_argument("joints must be 1 or 4"); });
                  return 0;
                }),
            2);
}

TEST(RunNode, ValidateConfigPassesResultsThroughAndKeepsTheMessage) {
  EXPECT_EQ(validate_config([] { return 42; }), 42);
  try {
    validate_config([]() -> int { throw std::out_of_range("alpha must be >= 1"); });
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "alpha must be >= 1");
  }
}

// DDS problems are configuration: the context rejects these before creating a participant.
TEST(RunNode, UnusableDdsSettingsAreTwo) {
  const std::string qos = std::string(EXO_SOURCE_DIR) + "/deploy/qos/exo_qos.xml";
  auto touch_dds = [](Node& node) {
    node.dds();
    return 0;
  };
  EXPECT_EQ(run({"exo-test", "--qos-file", qos, "--domain", "233"}, touch_dds), 2);
  EXPECT_EQ(run({"exo-test", "--qos-file", "/nonexistent/exo_qos.xml"}, touch_dds), 2);
  EXPECT_EQ(run({"exo-test", "--qos-file", qos, "--participant-profile", "no_such"}, touch_dds), 2);
}

TEST(RunNode, NodeCarriesTheCommonSettingsAndCreatesNoParticipantUnlessAsked) {
  EXPECT_EQ(run({"exo-test", "--domain", "233", "--topic-prefix", "p"},
                [](Node& node) {
                  EXPECT_EQ(node.name(), "exo-test");
                  EXPECT_EQ(node.common().domain_id, 233u);
                  EXPECT_EQ(node.common().topic_prefix, "p");
                  EXPECT_TRUE(node.running());
                  return 0;  // dds() never called: the bad domain does not matter
                }),
            0);
}

std::vector<pid_t> thread_ids() {
  std::vector<pid_t> ids;
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/task")) {
    ids.push_back(static_cast<pid_t>(std::stoi(entry.path().filename().string())));
  }
  std::sort(ids.begin(), ids.end());
  return ids;
}

// Node::dds() creates the participant's threads (receive, event: the security handshakes' OpenSSL
// locks) at SCHED_OTHER, then the caller runs SCHED_FIFO again for the loop and its readers.
TEST(Realtime, TheParticipantsThreadsRunNormalAndTheCallerStaysRealTime) {
  const std::string qos = std::string(EXO_SOURCE_DIR) + "/deploy/qos/exo_qos.xml";
  bool fifo = false;
  int caller_policy_after = -1;
  std::vector<int> participant_policies;
  std::thread([&] {
    run({"exo-test", "--qos-file", qos, "--domain", "184", "--insecure", "--rt", "auto",
         "--rt-priority", "20", "--log-level", "error"},
        [&](Node& node) {
          fifo = node.realtime().fifo;
          if (!fifo) return 0;
          const std::vector<pid_t> before = thread_ids();
          node.dds();
          caller_policy_after = sched_getscheduler(0);
          for (pid_t id : thread_ids()) {
            if (!std::binary_search(before.begin(), before.end(), id)) {
              participant_policies.push_back(sched_getscheduler(id));
            }
          }
          return 0;
        });
  }).join();
  if (!fifo) GTEST_SKIP() << "SCHED_FIFO is not permitted here";
  EXPECT_EQ(caller_policy_after, SCHED_FIFO);
  ASSERT_FALSE(participant_policies.empty());
  for (int policy : participant_policies) EXPECT_EQ(policy, SCHED_OTHER);
}

// Sets the process-wide shutdown flag: keep it after every test that needs node.running().
TEST(BackgroundThread, AnExceptionUnwindingTheBodyStopsAndJoinsTheThread) {
  std::atomic<bool> stopped{false};
  EXPECT_EQ(run({"exo-test"},
                [&](Node& node) -> int {
                  BackgroundThread worker([&] {
                    while (node.running())
                      std::this_thread::sleep_for(std::chrono::milliseconds(1));
                    stopped = true;
                  });
                  throw std::runtime_error("control loop failed");
                }),
            1);
  EXPECT_TRUE(stopped.load());
  EXPECT_TRUE(shutdown_requested());
}

TEST(PeriodicSchedule, DueOncePerPeriodAndResumesOnTheGridAfterAStall) {
  PeriodicSchedule p(10, 100);
  EXPECT_FALSE(p.due(100));
  EXPECT_FALSE(p.due(109));
  EXPECT_TRUE(p.due(110));
  EXPECT_FALSE(p.due(119));
  EXPECT_TRUE(p.due(121));   // next was 120
  EXPECT_FALSE(p.due(125));  // next is 130
  EXPECT_TRUE(p.due(175));   // stalled: fires once ...
  EXPECT_FALSE(p.due(176));  // ... not a burst of catch-ups
  EXPECT_TRUE(p.due(185));
}

// Real time: each service's default priority (the chain order), checked options, and what
// apply_realtime reports when it is off.
TEST(Realtime, EachServiceHasItsDefaultPriorityInChainOrder) {
  EXPECT_EQ(default_rt_priority("exo-sim-nodes"), 80);
  EXPECT_EQ(default_rt_priority("exo-gateway"), 70);
  EXPECT_EQ(default_rt_priority("exo-estimator"), 60);
  EXPECT_EQ(default_rt_priority("exo-controller"), 50);
  EXPECT_EQ(default_rt_priority("exo-gait"), 40);
  EXPECT_EQ(default_rt_priority("exo-learner"), 0);
  EXPECT_EQ(default_rt_priority("exo-monitor"), 0);
  ServiceOptions gateway("exo-gateway", "test");
  EXPECT_EQ(gateway.common().rt_priority, 70);
  EXPECT_EQ(gateway.common().rt, "auto");
}

TEST(Realtime, OptionsAreCheckedIntoAPlan) {
  CommonSettings c;
  c.rt = "on";
  c.rt_priority = 55;
  c.cpu_affinity = "0";
  const RealtimePlan plan = realtime_plan(c);
  EXPECT_EQ(plan.mode, RtMode::kOn);
  EXPECT_EQ(plan.priority, 55);
  EXPECT_EQ(plan.cpus, std::vector<int>{0});
  c.rt = "yes";
  EXPECT_THROW(realtime_plan(c), ConfigError);
  c.rt = "auto";
  c.rt_priority = 100;
  EXPECT_THROW(realtime_plan(c), ConfigError);
  c.rt_priority = 10;
  c.cpu_affinity = "0-";
  EXPECT_THROW(realtime_plan(c), ConfigError);
  c.cpu_affinity = "";
  c.rt = "on";
  c.rt_priority = 0;  // on, but no priority to run at
  EXPECT_THROW(realtime_plan(c), ConfigError);
}

TEST(Realtime, OffAndNotRealTimeServicesApplyNothingAndSaySo) {
  auto log = make_logger("exo-test", "warn");
  RealtimePlan off;
  off.mode = RtMode::kOff;
  off.priority = 50;
  RealtimeState state = apply_realtime(off, "exo-test", *log);
  EXPECT_FALSE(state.fifo);
  EXPECT_FALSE(state.memory_locked);
  EXPECT_EQ(state.summary, "real-time: off (--rt off)");
  RealtimePlan none;  // auto, priority 0
  state = apply_realtime(none, "exo-learner", *log);
  EXPECT_FALSE(state.fifo);
  EXPECT_NE(state.summary.find("exo-learner is not on the 1 kHz path"), std::string::npos);
  // The in-process node of these tests is "exo-test": priority 0, nothing applied.
  EXPECT_EQ(run({"exo-test"},
                [](Node& node) {
                  EXPECT_FALSE(node.realtime().fifo);
                  EXPECT_EQ(node.realtime().priority, 0);
                  return 0;
                }),
            0);
}

}  // namespace
