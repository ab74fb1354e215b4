// DDS layer over real participants on a private domain (exo_localhost: SHM + UDP on 127.0.0.1).
// No timing assertions: every wait is "eventually, within a generous bound".

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "dds/context.hpp"
#include "dds/reader.hpp"
#include "dds/wait.hpp"
#include "support/scaled_waits.hpp"
#include "dds/writer.hpp"
#include "dds_test_support.hpp"
#include "exo_msgs/jointPubSubTypes.h"

extern char** environ;

namespace exo::dds {
namespace {

using namespace std::chrono_literals;
using JointStateWriter = Writer<exo::msg::JointState, exo::msg::JointStatePubSubType>;
using JointStateReader = Reader<exo::msg::JointState, exo::msg::JointStatePubSubType>;

constexpr auto kDiscoveryTimeout = 5000ms;

std::string suite_name() {
  return ::testing::UnitTest::GetInstance()->current_test_info()->test_suite_name();
}

DdsContextConfig config_for(const std::string& name) {
  return test::test_context_config(suite_name(), name);
}

std::string error_of(const DdsContextConfig& config) {
  try {
    DdsContext context(config);
  } catch (const DdsError& error) {
    return error.what();
  }
  return "";
}

exo::msg::JointState joint_state_sample(double offset) {
  exo::msg::JointState state;
  state.joint_count(4);
  for (std::size_t joint = 0; joint < 4; ++joint) {
    state.position()[joint] = offset + 0.1 * static_cast<double>(joint);
    state.velocity()[joint] = -offset - static_cast<double>(joint);
    state.acceleration()[joint] = 10.0 * offset + static_cast<double>(joint);
  }
  state.walking_speed(offset * 0.5);
  return state;
}

// ---------------------------------------------------------------------------------------------
// QoS file errors

TEST(DdsQosFile, MissingFileNamesThePath) {
  auto config = config_for("missing");
  config.qos_file = "/nonexistent/exo_qos_missing.xml";
  const std::string message = error_of(config);
  EXPECT_NE(message.find("/nonexistent/exo_qos_missing.xml"), std::string::npos) << message;
  EXPECT_NE(message.find("does not exist"), std::string::npos) << message;
}

TEST(DdsQosFile, InvalidXmlNamesThePath) {
  const std::string path = std::string(EXO_BINARY_DIR) + "/test_dds_invalid_qos_" +
                           std::to_string(getpid()) + ".xml";
  {
    std::ofstream file(path);
    file << "<dds><profiles><participant profile_name=\"broken\"><rtps>"
            "<useBuiltinTransports>maybe</useBuiltinTransports></rtps>";  // truncated, bad value
  }
  auto config = config_for("invalid");
  config.qos_file = path;
  config.participant_profile = "broken";
  const std::string message = error_of(config);
  std::remove(path.c_str());
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find("not a valid"), std::string::npos) << message;
}

TEST(DdsQosFile, UnknownParticipantProfileIsNamed) {
  auto config = config_for("unknown");
  config.participant_profile = "exo_no_such_profile";
  const std::string message = error_of(config);
  EXPECT_NE(message.find("exo_no_such_profile"), std::string::npos) << message;
  EXPECT_NE(message.find(test::qos_file()), std::string::npos) << message;
}

TEST(DdsQosFile, UnknownEndpointProfileIsNamed) {
  DdsContext context(config_for("endpoint"));
  try {
    JointStateWriter writer(context, "joint_state", "no_such_stream");
    FAIL() << "expected DdsError";
  } catch (const DdsError& error) {
    EXPECT_NE(std::string(error.what()).find("no_such_stream"), std::string::npos);
  }
}

TEST(DdsQosFile, AllEndpointProfilesLoadAndMatch) {
  DdsContext context(config_for("profiles"));
  for (const char* profile : {"stream_1khz", "policy", "status", "batch"}) {
    JointStateWriter writer(context, std::string("p_") + profile, profile);
    JointStateReader reader(context, std::string("p_") + profile, profile);
    // Same-named writer and reader profiles must be QoS-compatible, or they never match.
    EXPECT_TRUE(exo::test::wait_for_matched(writer, 1, kDiscoveryTimeout)) << profile;
    EXPECT_TRUE(exo::test::wait_for_matched(reader, 1, kDiscoveryTimeout)) << profile;
    EXPECT_EQ(writer.counters().incompatible_qos, 0U) << profile;
  }
}

TEST(DdsContextNames, TopicNameIsPrefixed) {
  auto config = config_for("names");
  config.topic_prefix = "cluster7";
  DdsContext context(config);
  EXPECT_EQ(context.topic_name("joint_state"), "cluster7/joint_state");
  EXPECT_THROW(context.topic_name(""), DdsError);
}

// ---------------------------------------------------------------------------------------------
// Network hygiene

// Fast DDS filters what a participant learns about a peer on the same host: when both have SHM
// it keeps only the SHM data locators and drops the UDP ones. A SHM-capable observer would
// therefore never see a stray UDP data locator of an exo_localhost peer, so the check uses a
// UDP-only observer on 127.0.0.1 (transport "udp") besides the two SHM-capable participants.
TEST(DdsNetworkHygiene, LocalhostProfileAnnouncesOnlyLoopbackOrShm) {
  DdsContext first(config_for("hygiene_a"));
  DdsContext second(config_for("hygiene_b"));
  auto observer_config = config_for("hygiene_observer");
  observer_config.transport.kind = TransportKind::udp;
  observer_config.transport.interface_whitelist = {"127.0.0.1"};
  observer_config.transport.initial_peers = {"127.0.0.1"};
  DdsContext observer(observer_config);
  std::vector<DdsContext*> contexts = {&first, &second, &observer};
  ASSERT_TRUE(exo::test::wait_until([&] {
    for (auto* context : contexts) {
      if (context->discovery().participants_discovered() < 2) return false;
    }
    return true;
  }, kDiscoveryTimeout)) << "the three participants did not discover each other over loopback";

  std::vector<AnnouncedLocator> seen;
  std::string unexpected;
  for (auto* context : contexts) {
    const auto locators = context->discovery().locators();
    seen.insert(seen.end(), locators.begin(), locators.end());
    for (const auto& locator : context->discovery().unexpected_locators()) {
      unexpected += locator.describe() + "\n";
    }
  }
  ASSERT_FALSE(seen.empty()) << "no locators recorded: the check would pass vacuously";
  EXPECT_TRUE(unexpected.empty()) << unexpected;

  bool loopback_metatraffic = false;
  bool udp_data_locator_seen = false;
  for (const auto& locator : seen) {
    EXPECT_TRUE(locator.local_only) << locator.describe();
    EXPECT_EQ(locator.role.find("multicast"), std::string::npos)
        << "multicast locator announced: " << locator.describe();
    const bool udp_loopback = locator.kind == LOCATOR_KIND_UDPv4 && locator.address == "127.0.0.1";
    if (locator.role == "metatraffic unicast" && udp_loopback) loopback_metatraffic = true;
    if (locator.role == "default unicast" && udp_loopback &&
        locator.participant_name == "hygiene_a") {
      udp_data_locator_seen = true;
    }
  }
  EXPECT_TRUE(loopback_metatraffic) << "discovery is expected on 127.0.0.1 unicast";
  EXPECT_TRUE(udp_data_locator_seen)
      << "the UDP-only observer should see the UDP data locator of an exo_localhost peer";
}

// ---------------------------------------------------------------------------------------------
// Data flow and counters

TEST(DdsRoundTrip, JointStateArrivesIntact) {
  DdsContext producer(config_for("estimator"));
  DdsContext consumer(config_for("controller"));
  JointStateWriter writer(producer, "joint_state", "stream_1khz");
  JointStateReader reader(consumer, "joint_state", "stream_1khz");
  ASSERT_TRUE(exo::test::wait_for_matched(writer, 1, kDiscoveryTimeout));
  ASSERT_TRUE(exo::test::wait_for_matched(reader, 1, kDiscoveryTimeout));

  exo::msg::JointState sent = joint_state_sample(0.25);
  exo::msg::JointState received;
  // Best effort: the very first sample may go out before the reader side finished matching,
  // so keep publishing until one arrives.
  const bool arrived = exo::test::wait_until([&] {
    writer.publish(sent, 123456789ULL);
    return reader.take(received);
  }, kDiscoveryTimeout);
  ASSERT_TRUE(arrived);

  EXPECT_EQ(received.header().stamp_ns(), 123456789ULL);
  EXPECT_LT(received.header().sequence_number(), writer.stamper().next_sequence_number());
  EXPECT_EQ(received.joint_count(), 4U);
  for (std::size_t joint = 0; joint < 4; ++joint) {
    EXPECT_DOUBLE_EQ(received.position()[joint], sent.position()[joint]);
    EXPECT_DOUBLE_EQ(received.velocity()[joint], sent.velocity()[joint]);
    EXPECT_DOUBLE_EQ(received.acceleration()[joint], sent.acceleration()[joint]);
  }
  EXPECT_DOUBLE_EQ(received.walking_speed(), sent.walking_speed());
  EXPECT_GE(reader.counters().received, 1U);
  EXPECT_GE(writer.counters().written, 1U);
  EXPECT_EQ(writer.counters().write_failures, 0U);
}

TEST(DdsSequence, GapsAndReorderingAreCounted) {
  DdsContext producer(config_for("producer"));
  DdsContext consumer(config_for("consumer"));
  // Reliable, keep-last 32: every written sample arrives, so the only gaps are the ones we make.
  JointStateWriter writer(producer, "gaps", "batch");
  JointStateReader reader(consumer, "gaps", "batch");
  ASSERT_TRUE(exo::test::wait_for_matched(writer, 1, kDiscoveryTimeout));
  ASSERT_TRUE(exo::test::wait_for_matched(reader, 1, kDiscoveryTimeout));

  exo::msg::JointState sample = joint_state_sample(1.0);
  for (std::uint64_t seq : {0ULL, 1ULL, 2ULL, 5ULL, 6ULL, 9ULL}) {  // skips 3, 4, 7, 8
    sample.header().sequence_number(seq);
    ASSERT_TRUE(writer.write(sample));
  }
  exo::msg::JointState taken;
  std::uint64_t gaps_seen_in_meta = 0;
  ASSERT_TRUE(exo::test::wait_until([&] {
    SampleMeta meta;
    while (reader.take_next(taken, &meta)) gaps_seen_in_meta += meta.lost_before;
    return reader.counters().received >= 6;
  }, kDiscoveryTimeout));
  EXPECT_EQ(reader.counters().received, 6U);
  EXPECT_EQ(reader.counters().lost, 4U);
  EXPECT_EQ(gaps_seen_in_meta, 4U);
  EXPECT_EQ(reader.counters().reordered, 0U);

  sample.header().sequence_number(4);  // late
  ASSERT_TRUE(writer.write(sample));
  ASSERT_TRUE(exo::test::wait_until([&] {
    while (reader.take_next(taken)) {
    }
    return reader.counters().received >= 7;
  }, kDiscoveryTimeout));
  EXPECT_EQ(reader.counters().reordered, 1U);
  EXPECT_EQ(reader.counters().lost, 4U);
}

TEST(DdsDeadline, MissIsReportedWhenTheWriterStops) {
  DdsContext producer(config_for("producer"));
  DdsContext consumer(config_for("consumer"));
  JointStateWriter writer(producer, "deadline", "stream_1khz");
  JointStateReader reader(consumer, "deadline", "stream_1khz");
  ASSERT_TRUE(exo::test::wait_for_matched(writer, 1, kDiscoveryTimeout));
  ASSERT_TRUE(exo::test::wait_for_matched(reader, 1, kDiscoveryTimeout));

  exo::msg::JointState sample = joint_state_sample(0.0);
  exo::msg::JointState taken;
  ASSERT_TRUE(exo::test::wait_until([&] {
    writer.publish(sample);
    return reader.take(taken);
  }, kDiscoveryTimeout));
  // The writer now stays silent: the 5 ms deadline of the stream must be reported (the
  // deadline clock of an instance starts with its first sample).
  EXPECT_TRUE(exo::test::wait_until([&] { return reader.counters().deadline_missed > 0; }, 3000ms));
  EXPECT_TRUE(exo::test::wait_until([&] { return writer.counters().deadline_missed > 0; }, 3000ms));
}

TEST(DdsLiveliness, LostWhenTheWritersParticipantIsDestroyed) {
  auto producer = std::make_unique<DdsContext>(config_for("producer"));
  DdsContext consumer(config_for("consumer"));
  auto writer = std::make_unique<JointStateWriter>(*producer, "liveliness", "stream_1khz");
  JointStateReader reader(consumer, "liveliness", "stream_1khz");
  ASSERT_TRUE(exo::test::wait_for_matched(*writer, 1, kDiscoveryTimeout));
  ASSERT_TRUE(exo::test::wait_for_matched(reader, 1, kDiscoveryTimeout));

  exo::msg::JointState sample = joint_state_sample(0.0);
  exo::msg::JointState taken;
  ASSERT_TRUE(exo::test::wait_until([&] {
    writer->publish(sample);
    return reader.take(taken) && reader.counters().alive_writers == 1;
  }, kDiscoveryTimeout));
  EXPECT_EQ(reader.counters().liveliness_lost, 0U);

  producer.reset();  // the writer outlives its context on purpose: it must become inert
  EXPECT_FALSE(writer->publish(sample));
  EXPECT_GE(writer->counters().write_failures, 1U);
  writer.reset();

  EXPECT_TRUE(exo::test::wait_until([&] {
    const auto counters = reader.counters();
    return counters.liveliness_lost >= 1 && counters.alive_writers == 0;
  }, 5000ms)) << "liveliness_lost=" << reader.counters().liveliness_lost
              << " alive_writers=" << reader.counters().alive_writers;
}

TEST(DdsCallback, EverySampleReachesTheCallbackInOrder) {
  DdsContext producer(config_for("producer"));
  DdsContext consumer(config_for("consumer"));
  std::mutex mutex;
  std::vector<std::uint64_t> sequence_numbers;
  JointStateReader reader(consumer, "callback", "batch",
                          [&](const exo::msg::JointState& state, const SampleMeta&) {
                            std::lock_guard<std::mutex> lock(mutex);
                            sequence_numbers.push_back(state.header().sequence_number());
                          });
  JointStateWriter writer(producer, "callback", "batch");
  ASSERT_TRUE(exo::test::wait_for_matched(writer, 1, kDiscoveryTimeout));
  ASSERT_TRUE(exo::test::wait_for_matched(reader, 1, kDiscoveryTimeout));

  exo::msg::JointState sample = joint_state_sample(2.0);
  for (int i = 0; i < 20; ++i) ASSERT_TRUE(writer.publish(sample));
  ASSERT_TRUE(exo::test::wait_until([&] {
    std::lock_guard<std::mutex> lock(mutex);
    return sequence_numbers.size() >= 20;
  }, kDiscoveryTimeout));
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_EQ(sequence_numbers.size(), 20U);
  for (std::uint64_t i = 0; i < 20; ++i) EXPECT_EQ(sequence_numbers[i], i);
  EXPECT_EQ(reader.counters().lost, 0U);
  exo::msg::JointState unused;
  EXPECT_THROW(reader.take(unused), std::logic_error);
}

// A sample names its writer; a deleted writer is gone, its sibling stays present.
TEST(DdsWriterPresence, SamplesNameTheirWriterWhichIsGoneWhenDeleted) {
  DdsContext producer(config_for("producer"));
  DdsContext consumer(config_for("consumer"));
  auto writer_a = std::make_unique<JointStateWriter>(producer, "identity", "stream_1khz");
  JointStateWriter writer_b(producer, "identity", "stream_1khz");
  JointStateReader reader(consumer, "identity", "stream_1khz");
  ASSERT_TRUE(exo::test::wait_for_matched(reader, 2, kDiscoveryTimeout));

  exo::msg::JointState sample = joint_state_sample(0.0);
  exo::msg::JointState taken;
  exo::dds::SampleMeta meta;
  exo::dds::WriterId a{}, b{};
  ASSERT_TRUE(exo::test::wait_until([&] {
    writer_a->publish(sample);
    while (reader.take_next(taken, &meta)) a = meta.writer;
    return a != exo::dds::WriterId{};
  }, kDiscoveryTimeout));
  ASSERT_TRUE(exo::test::wait_until([&] {
    writer_b.publish(sample);
    while (reader.take_next(taken, &meta)) {
      if (meta.writer != a) b = meta.writer;
    }
    return b != exo::dds::WriterId{};
  }, kDiscoveryTimeout));
  EXPECT_NE(a, b);
  EXPECT_EQ(reader.writer_presence(a), exo::dds::WriterPresence::kPresent);
  EXPECT_EQ(reader.writer_presence(b), exo::dds::WriterPresence::kPresent);
  EXPECT_EQ(reader.writer_presence(exo::dds::WriterId{}), exo::dds::WriterPresence::kGone)
      << "never matched";

  writer_a.reset();
  EXPECT_TRUE(exo::test::wait_until([&] { return reader.writer_presence(a) == exo::dds::WriterPresence::kGone; },
                         5000ms));
  EXPECT_EQ(reader.writer_presence(b), exo::dds::WriterPresence::kPresent);
}

// ---------------------------------------------------------------------------------------------
// Separate processes: each creates its participant with participant id 0 in its own process,
// so this exercises the port selection and the initial-peer range across processes, which the
// in-process cases above cannot (Fast DDS also shortcuts in-process data delivery).

constexpr const char* kChildEnv = "EXO_DDS_TEST_CHILD";  // "<domain>:<prefix>:<tag>"
// Optional: the child uses this transport kind ("udp": UDP only on 127.0.0.1, no SHM).
constexpr const char* kChildTransportEnv = "EXO_DDS_TEST_CHILD_TRANSPORT";

// The child processes' side, not a test of its own: DISABLED_ keeps it out of normal runs (a
// GTEST_SKIP would report the whole binary as skipped); spawn_child() runs it explicitly.
TEST(DdsCrossProcess, DISABLED_ChildWriter) {
  const char* spec = std::getenv(kChildEnv);
  ASSERT_NE(spec, nullptr) << "helper for DdsCrossProcess.TwoChildProcessesReachTheParent";
  const std::string text(spec);
  const auto first = text.find(':');
  const auto last = text.rfind(':');
  DdsContextConfig config = test::test_context_config("DdsCrossProcess", "child");
  config.domain_id = static_cast<std::uint32_t>(std::stoul(text.substr(0, first)));
  config.topic_prefix = text.substr(first + 1, last - first - 1);
  const double tag = std::stod(text.substr(last + 1));
  if (const char* transport = std::getenv(kChildTransportEnv)) {
    config.transport.kind = parse_transport_kind(transport);
    config.transport.interface_whitelist = {"127.0.0.1"};
    config.transport.initial_peers = {"127.0.0.1"};
  }
  DdsContext context(config);
  JointStateWriter writer(context, "cross", "stream_1khz");
  ASSERT_TRUE(exo::test::wait_for_matched(writer, 1, 10000ms));
  exo::msg::JointState sample = joint_state_sample(0.0);
  sample.walking_speed(tag);
  for (int i = 0; i < 2000; ++i) {  // ~2 s at 1 kHz
    writer.publish(sample);
    std::this_thread::sleep_for(1ms);
  }
}

pid_t spawn_child(const std::string& spec, const std::string& transport = "") {
  std::vector<std::string> variables;
  for (char** entry = environ; *entry != nullptr; ++entry) variables.emplace_back(*entry);
  variables.push_back(std::string(kChildEnv) + "=" + spec);
  if (!transport.empty()) variables.push_back(std::string(kChildTransportEnv) + "=" + transport);
  std::vector<char*> envp;
  for (auto& variable : variables) envp.push_back(variable.data());
  envp.push_back(nullptr);
  std::string program = "/proc/self/exe";
  std::string filter = "--gtest_filter=DdsCrossProcess.DISABLED_ChildWriter";
  std::string also_disabled = "--gtest_also_run_disabled_tests";
  char* argv[] = {program.data(), filter.data(), also_disabled.data(), nullptr};
  pid_t pid = -1;
  if (posix_spawn(&pid, program.c_str(), nullptr, nullptr, argv, envp.data()) != 0) return -1;
  return pid;
}

TEST(DdsCrossProcess, TwoChildProcessesReachTheParent) {
  DdsContext context(config_for("parent"));
  std::mutex mutex;
  std::set<double> tags;
  JointStateReader reader(context, "cross", "stream_1khz",
                          [&](const exo::msg::JointState& state, const SampleMeta&) {
                            std::lock_guard<std::mutex> lock(mutex);
                            tags.insert(state.walking_speed());
                          });
  const std::string prefix = context.config().topic_prefix;
  const std::string domain = std::to_string(context.config().domain_id);
  const pid_t child_a = spawn_child(domain + ":" + prefix + ":1");
  const pid_t child_b = spawn_child(domain + ":" + prefix + ":2");
  ASSERT_GT(child_a, 0);
  ASSERT_GT(child_b, 0);

  const bool both = exo::test::wait_until([&] {
    std::lock_guard<std::mutex> lock(mutex);
    return tags.count(1.0) == 1 && tags.count(2.0) == 1;
  }, 10000ms);
  int status_a = -1;
  int status_b = -1;
  waitpid(child_a, &status_a, 0);
  waitpid(child_b, &status_b, 0);
  EXPECT_TRUE(both) << "samples from both child processes expected";
  EXPECT_TRUE(WIFEXITED(status_a) && WEXITSTATUS(status_a) == 0);
  EXPECT_TRUE(WIFEXITED(status_b) && WEXITSTATUS(status_b) == 0);

  EXPECT_GE(context.discovery().participants_discovered(), 2U);
  EXPECT_FALSE(context.discovery().locators().empty());
  for (const auto& locator : context.discovery().unexpected_locators()) {
    ADD_FAILURE() << "non-loopback locator: " << locator.describe();
  }
}

// The "udp" transport (the learner's, in its own namespace) has no SHM: it must still reach a
// participant on the exo_localhost profile, i.e. that one must announce a UDP data locator on
// 127.0.0.1 and not only its SHM one. Here the namespace is simulated by loopback.
TEST(DdsCrossProcess, UdpOnlyPeerReachesALocalhostPeer) {
  DdsContext context(config_for("parent"));
  std::atomic<int> received{0};
  JointStateReader reader(context, "cross", "stream_1khz",
                          [&](const exo::msg::JointState& state, const SampleMeta&) {
                            if (state.walking_speed() == 3.0) ++received;
                          });
  const pid_t child = spawn_child(std::to_string(context.config().domain_id) + ":" +
                                      context.config().topic_prefix + ":3",
                                  "udp");
  ASSERT_GT(child, 0);
  const bool arrived = exo::test::wait_until([&] { return received.load() > 0; }, 10000ms);
  int status = -1;
  waitpid(child, &status, 0);
  EXPECT_TRUE(arrived) << "no sample from the UDP-only child";
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  for (const auto& locator : context.discovery().unexpected_locators()) {
    ADD_FAILURE() << "non-loopback locator: " << locator.describe();
  }
}

}  // namespace
}  // namespace exo::dds
