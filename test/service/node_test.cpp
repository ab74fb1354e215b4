#include "service/node.hpp"

#include <gtest/gtest.h>

#include <atomic>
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

}  // namespace
