// The gateway core and the emulated nodes talking through frames in memory: the gateway's
// sample_index (from rolling counters) equals the nodes' sample index, booting and stepping.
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
    EXPECT_EQ(sample.encoder_ticks[0], plant.sense().encoder_ticks[0]);
    gateway.poll(now);
  }
  const auto stats = gateway.statistics();
  EXPECT_EQ(stats.frames_rejected, 0U);
  EXPECT_EQ(nodes.statistics().commands_rejected_total, 0U);
  EXPECT_EQ(nodes.statistics().commands_applied, 50U);
}

}  // namespace
}  // namespace exo
