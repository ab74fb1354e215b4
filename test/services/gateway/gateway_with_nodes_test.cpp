// The gateway core and the emulated nodes talking through frames in memory: the gateway's
// sample_index (from rolling counters) equals the nodes' sample index, booting and stepping; a
// node whose feedback stops makes the gateway disable the other nodes too.
#include <gtest/gtest.h>

#include "gateway_core.hpp"
#include "nodes/node_emulator.hpp"
#include "nodes/one_dof_node_plant.hpp"

namespace exo {
namespace {

TEST(GatewayWithNodes, SampleIndexMatchesTheNodesAndCommandsReachThePlant) {
  sim::OneDofNodePlant plant{sim::OneDofNodePlantConfig{}};
  sim::NodeEmulatorConfig node_config;
  node_config.timing = sim::NodeTiming::kLockstep;
  sim::NodeEmulator nodes(plant, node_config);
  gateway::GatewayConfig gateway_config;
  gateway_config.joint_count = 1;
  gateway::GatewayCore gateway(gateway_config);

  std::uint64_t now = 0;
  auto deliver_to_gateway = [&] {
    can_frame frame{};
    while (nodes.take_frame(frame)) gateway.on_frame_received(frame, now);
  };
  auto deliver_to_nodes = [&] {
    can_frame frame{};
    while (gateway.take_frame_to_send(frame)) {
      gateway.on_frame_sent(frame, now);
      nodes.on_frame(frame);
    }
  };

  nodes.start();
  deliver_to_gateway();
  for (int resend = 0; resend < 3; ++resend) {
    now += 10'000'000;
    nodes.lockstep_poll(true);
    deliver_to_gateway();
  }
  gateway::SensorSample sample;
  int booting_samples = 0;
  while (gateway.take_sample(sample)) {
    EXPECT_EQ(sample.sample_index, 0U);
    EXPECT_EQ(sample.node_status[0], static_cast<std::uint8_t>(can::NodeStatus::kBooting));
    ++booting_samples;
  }
  EXPECT_EQ(booting_samples, 4);

  for (int k = 0; k < 50; ++k) {
    now += 1'000'000;
    gateway::CommandRequest command;
    command.joint_count = 1;
    command.enable = true;
    command.torque_Nm[0] = 0.5 + 0.01 * k;
    command.sample_index = sample.sample_index;  // the cycle it answers (0: the boot sample)
    gateway.on_command(command, now);
    deliver_to_nodes();
    ASSERT_EQ(nodes.lockstep_poll(false), sim::NodeEmulator::Outcome::kStepped);
    EXPECT_NEAR(nodes.applied_torque()[0], command.torque_Nm[0], 0.025);
    deliver_to_gateway();
    ASSERT_TRUE(gateway.take_sample(sample));
    EXPECT_EQ(sample.sample_index, nodes.sample_index());
    EXPECT_EQ(sample.node_ok_mask, 1U);
    // The rig's 17-bit reading, in the feedback frame's 19-bit scale (x 4).
    const sim::NodeSensorReadings sensed = plant.sense();
    ASSERT_EQ(sensed.encoder_bits, 17);
    EXPECT_EQ(sample.encoder_ticks[0], 4 * sensed.encoder_ticks[0]);
    gateway.poll(now);
  }
  const auto stats = gateway.statistics();
  EXPECT_EQ(stats.frames_rejected, 0U);
  EXPECT_EQ(nodes.statistics().commands_rejected_total, 0U);
  EXPECT_EQ(nodes.statistics().commands_applied, 50U);
}

// Four joints that never move: only the frames matter here.
class StillFourJointPlant final : public sim::NodePlant {
 public:
  int joint_count() const override { return 4; }
  double time_s() const override { return time_s_; }
  void step(const std::array<double, sim::kMaxNodeJoints>&, double dt_s) override { time_s_ += dt_s; }
  sim::NodeSensorReadings sense() const override {
    sim::NodeSensorReadings r;
    r.encoder_ticks = {1000, 2000, 3000, 4000};
    return r;
  }
  sim::NodeTruth truth() const override { return {}; }
  bool diverged() const override { return false; }

 private:
  double time_s_ = 0.0;
};

TEST(GatewayWithNodes, ASilentNodeDisablesEveryNodeUntilItReportsAgain) {
  StillFourJointPlant plant;
  sim::NodeEmulatorConfig node_config;  // real time, 20 ms node watchdog
  sim::NodeEmulator nodes(plant, node_config);
  gateway::GatewayConfig gateway_config;  // 4 joints, node_timeout 10 ms
  gateway::GatewayCore gateway(gateway_config);
  const canid_t silent_id = can::joint_feedback_id(2);
  bool node_2_silent = false;

  std::uint64_t now = 0;
  nodes.start();
  // One millisecond: the nodes tick, their frames reach the gateway (node 2's feedback dropped
  // while it is "silent"), every published cycle is answered with 3 N m on every joint.
  auto millisecond = [&] {
    now += 1'000'000;
    nodes.realtime_tick();
    can_frame frame{};
    while (nodes.take_frame(frame)) {
      if (node_2_silent && (frame.can_id & CAN_SFF_MASK) == silent_id) continue;
      gateway.on_frame_received(frame, now);
    }
    gateway.poll(now + 600'000);
    gateway::SensorSample sample;
    while (gateway.take_sample(sample)) {
      gateway::CommandRequest command;
      command.joint_count = 4;
      command.enable = true;
      command.torque_Nm = {3.0, 3.0, 3.0, 3.0};
      command.sample_index = sample.sample_index;
      gateway.on_command(command, now + 700'000);
    }
    while (gateway.take_frame_to_send(frame)) {
      gateway.on_frame_sent(frame, now + 700'000);
      nodes.on_frame(frame);
    }
  };
  for (int k = 0; k < 50; ++k) millisecond();
  for (std::size_t j = 0; j < 4; ++j) EXPECT_DOUBLE_EQ(nodes.applied_torque()[j], 3.0) << j;

  node_2_silent = true;
  int ms_until_disabled = 0;
  while (nodes.applied_torque()[0] != 0.0 && ms_until_disabled < 100) {
    millisecond();
    ++ms_until_disabled;
  }
  // node_timeout (10 ms) after its last frame, then the next cycle's command goes out disabled.
  EXPECT_GE(ms_until_disabled, 10);
  EXPECT_LE(ms_until_disabled, 13);
  for (int k = 0; k < 50; ++k) {
    millisecond();
    for (std::size_t j = 0; j < 4; ++j) {
      ASSERT_EQ(nodes.applied_torque()[j], 0.0) << "joint " << j << " while node 2 is silent";
    }
  }
  EXPECT_EQ(nodes.joint_status(0), can::NodeStatus::kDisabled) << "disabled by the gateway, not timed out";
  EXPECT_GT(gateway.statistics().commands_withheld_node_silent, 50U);

  node_2_silent = false;
  for (int k = 0; k < 5; ++k) millisecond();
  for (std::size_t j = 0; j < 4; ++j) EXPECT_DOUBLE_EQ(nodes.applied_torque()[j], 3.0) << j;
  EXPECT_EQ(nodes.statistics().commands_rejected_total, 0U);
}

}  // namespace
}  // namespace exo
