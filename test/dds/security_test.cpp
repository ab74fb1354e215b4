// DDS-Security between real participants on a private domain (README, "Security"): the
// gateway's identity reads joint_command; who can put a command in front of it?
//   - the controller's identity (our CA, a grant to publish joint_command): yes;
//   - a participant without credentials: no, and the gateway's participant counts it;
//   - an identity of another CA (a complete rogue set made by deploy/exo-security): no, its
//     authentication fails and is counted;
//   - the sim-nodes identity (our CA, but no grant for joint_command): its own participant
//     refuses to create the writer or a reader of the command stream.
// The credentials are the build tree's (<build>/security, made by the build).

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>

#include "dds/context.hpp"
#include "dds/reader.hpp"
#include "dds/topics.hpp"
#include "dds/wait.hpp"
#include "support/scaled_waits.hpp"
#include "dds/writer.hpp"
#include "dds_test_support.hpp"

namespace fs = std::filesystem;
using exo::dds::DdsContext;
using exo::dds::DdsContextConfig;
using exo::dds::DdsError;
using namespace std::chrono_literals;

namespace {

const std::string kCredentials = std::string(EXO_BINARY_DIR) + "/security";

DdsContextConfig config_for(const std::string& name, const std::string& role,
                            const std::string& dir = kCredentials) {
  DdsContextConfig config = exo::dds::test::test_context_config("security", name);
  config.security.enabled = !role.empty();
  config.security.dir = dir;
  config.security.role = role;
  return config;
}

// Publishes `torque` on joint_command for `duration` and returns how many commands of that
// torque the gateway's reader took meanwhile.
std::size_t commands_seen(exo::dds::Writer<exo::msg::JointCommand, exo::msg::JointCommandPubSubType>& writer,
                          exo::dds::Reader<exo::msg::JointCommand, exo::msg::JointCommandPubSubType>& reader,
                          double torque, std::chrono::milliseconds duration) {
  exo::msg::JointCommand command;
  command.joint_count(1);
  command.enable(true);
  command.torque()[0] = torque;
  std::size_t seen = 0;
  const auto stop = std::chrono::steady_clock::now() + duration;
  while (std::chrono::steady_clock::now() < stop) {
    writer.publish(command);
    std::this_thread::sleep_for(2ms);
    exo::msg::JointCommand got;
    while (reader.take_next(got)) seen += got.torque()[0] == torque ? 1 : 0;
  }
  return seen;
}

class Security : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fs::exists(kCredentials + "/ca.pem"))
        << kCredentials << " has no credentials: the build makes them (deploy/exo-security)";
  }
};

}  // namespace

TEST_F(Security, TheControllerIdentityReachesTheGateway) {
  DdsContext gateway(config_for("gateway", "gateway"));
  exo::dds::Reader reader(gateway, exo::dds::topics::kJointCommand);
  DdsContext controller(config_for("controller", "controller"));
  exo::dds::Writer writer(controller, exo::dds::topics::kJointCommand);
  ASSERT_TRUE(exo::test::wait_for_matched(writer, 1, 10s)) << "authentication and matching";
  EXPECT_GT(commands_seen(writer, reader, 12.5, 500ms), 50U);
  EXPECT_GE(gateway.discovery().security_counters().authenticated, 1U);
}

// exo-security init --encrypt-commands: the governance asks for joint_command's payload to be
// encrypted (README, "Security": measured, not the default); commands still reach the gateway.
TEST_F(Security, WithJointCommandEncryptedTheControllerStillReachesTheGateway) {
  const fs::path dir = fs::path(EXO_BINARY_DIR) / "test-output/security/encrypted-commands";
  fs::remove_all(dir);
  const std::string make = std::string(EXO_SOURCE_DIR) + "/deploy/exo-security init --dir " +
                           dir.string() + " --encrypt-commands >/dev/null 2>&1";
  ASSERT_EQ(std::system(make.c_str()), 0) << make;
  std::ifstream governance(dir / "governance.xml");
  const std::string text((std::istreambuf_iterator<char>(governance)),
                         std::istreambuf_iterator<char>());
  const auto rule = text.find("<topic_expression>*/joint_command</topic_expression>");
  ASSERT_NE(rule, std::string::npos) << text;
  EXPECT_LT(rule, text.find("<topic_expression>*</topic_expression>")) << "first match wins";
  EXPECT_NE(text.find("<data_protection_kind>ENCRYPT</data_protection_kind>", rule),
            std::string::npos);

  DdsContext gateway(config_for("gateway", "gateway", dir.string()));
  exo::dds::Reader reader(gateway, exo::dds::topics::kJointCommand);
  DdsContext controller(config_for("controller", "controller", dir.string()));
  exo::dds::Writer writer(controller, exo::dds::topics::kJointCommand);
  ASSERT_TRUE(exo::test::wait_for_matched(writer, 1, 10s)) << "authentication and matching";
  EXPECT_GT(commands_seen(writer, reader, 12.5, 500ms), 50U);
  // A participant of the default governance is not one of this domain's: different governance
  // documents do not match (the CA differs too), nothing of its reaches the gateway.
  DdsContext other(config_for("default-controller", "controller"));
  exo::dds::Writer other_writer(other, exo::dds::topics::kJointCommand);
  std::this_thread::sleep_for(1s);
  EXPECT_EQ(commands_seen(other_writer, reader, 37.5, 500ms), 0U);
}

TEST_F(Security, AParticipantWithoutCredentialsIsRefusedAndCounted) {
  DdsContext gateway(config_for("gateway", "gateway"));
  exo::dds::Reader reader(gateway, exo::dds::topics::kJointCommand);
  exo::dds::Writer sensor_writer(gateway, exo::dds::topics::kSensorFrame);
  DdsContext controller(config_for("controller", "controller"));
  exo::dds::Writer controller_writer(controller, exo::dds::topics::kJointCommand);
  // The intruder's spies are in a participant of their own (a writer and a reader of one
  // participant match each other, which says nothing about the secure ones).
  DdsContext intruder(config_for("intruder", ""));
  exo::dds::Writer writer(intruder, exo::dds::topics::kJointCommand);
  DdsContext spy(config_for("intruder-spy", ""));
  exo::dds::Reader spy_commands(spy, exo::dds::topics::kJointCommand);
  exo::dds::Reader spy_sensors(spy, exo::dds::topics::kSensorFrame);
  // Discovery itself works (the gateway sees both announce themselves) ...
  ASSERT_TRUE(exo::test::wait_until(
      [&] { return gateway.discovery().security_counters().unauthenticated >= 2; }, 10s));
  ASSERT_TRUE(exo::test::wait_for_matched(controller_writer, 1, 10s));
  // ... but nothing secure matches them: not a command in, not a sample out.
  std::this_thread::sleep_for(1s);
  EXPECT_EQ(commands_seen(writer, reader, 37.5, 1000ms), 0U);
  EXPECT_GT(commands_seen(controller_writer, reader, 12.5, 500ms), 50U) << "the controller's do";
  exo::msg::SensorFrame frame;
  for (int i = 0; i < 100; ++i) sensor_writer.publish(frame);
  std::this_thread::sleep_for(200ms);
  exo::msg::JointCommand command;
  std::size_t controller_commands_spied = 0;
  while (spy_commands.take_next(command)) controller_commands_spied += command.torque()[0] == 12.5;
  EXPECT_EQ(controller_commands_spied, 0U);
  EXPECT_FALSE(spy_sensors.take_next(frame));
  EXPECT_EQ(spy_sensors.matched_count(), 0);
  EXPECT_EQ(controller_writer.matched_count(), 1) << "the gateway only";
  const auto counters = gateway.discovery().security_counters();
  EXPECT_EQ(counters.unauthenticated, 2U);
  EXPECT_NE(counters.first_unauthenticated.find("intruder"), std::string::npos)
      << counters.first_unauthenticated;
}

TEST_F(Security, AnIdentityOfAnotherCaFailsAuthenticationAndIsCounted) {
  // A complete, self-consistent set of credentials of a CA that is not ours: its "controller"
  // has the right subject name and a grant for joint_command, signed by its own CA.
  const fs::path rogue = fs::path(EXO_BINARY_DIR) / "test-output/security/rogue";
  fs::remove_all(rogue);
  const std::string make = std::string(EXO_SOURCE_DIR) + "/deploy/exo-security init --dir " +
                           rogue.string() + " >/dev/null 2>&1";
  ASSERT_EQ(std::system(make.c_str()), 0) << make;

  DdsContext gateway(config_for("gateway", "gateway"));
  exo::dds::Reader reader(gateway, exo::dds::topics::kJointCommand);
  DdsContext intruder(config_for("rogue-controller", "controller", rogue.string()));
  exo::dds::Writer writer(intruder, exo::dds::topics::kJointCommand);
  const bool rejected = exo::test::wait_until(
      [&] { return gateway.discovery().security_counters().rejected >= 1; }, 10s);
  const auto c = gateway.discovery().security_counters();
  ASSERT_TRUE(rejected) << "the handshake with the rogue identity must fail; authenticated "
                        << c.authenticated << " unauthenticated " << c.unauthenticated
                        << " participants " << gateway.discovery().participants_discovered();
  EXPECT_EQ(commands_seen(writer, reader, 37.5, 1000ms), 0U);
  EXPECT_EQ(writer.matched_count(), 0);
  EXPECT_EQ(gateway.discovery().security_counters().authenticated, 0U);
}

TEST_F(Security, AnotherRolesIdentityCannotPublishOrReadCommands) {
  DdsContext sim_nodes(config_for("sim-nodes", "sim-nodes"));
  // Its grant: publish sim_truth, nothing else.
  EXPECT_NO_THROW(exo::dds::Writer(sim_nodes, exo::dds::topics::kSimTruth));
  EXPECT_THROW(exo::dds::Writer(sim_nodes, exo::dds::topics::kJointCommand), DdsError);
  EXPECT_THROW(exo::dds::Reader(sim_nodes, exo::dds::topics::kJointCommand), DdsError);
  EXPECT_THROW(exo::dds::Writer(sim_nodes, exo::dds::topics::kPolicySnapshot), DdsError);
  // The monitor may read the command stream but not write it.
  DdsContext monitor(config_for("monitor", "monitor"));
  EXPECT_NO_THROW(exo::dds::Reader(monitor, exo::dds::topics::kJointCommand));
  EXPECT_THROW(exo::dds::Writer(monitor, exo::dds::topics::kJointCommand), DdsError);
}

TEST_F(Security, MissingCredentialsAreAClearError) {
  const std::string missing = std::string(EXO_BINARY_DIR) + "/test-output/security/none";
  try {
    DdsContext context(config_for("lost", "controller", missing));
    FAIL() << "a participant without its credentials files must not start";
  } catch (const DdsError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(missing + "/ca.pem"), std::string::npos) << what;
    EXPECT_NE(what.find("deploy/exo-security init"), std::string::npos) << what;
  }
  DdsContextConfig no_role = config_for("lost", "");
  no_role.security.enabled = true;
  EXPECT_THROW(DdsContext{no_role}, DdsError);
}
