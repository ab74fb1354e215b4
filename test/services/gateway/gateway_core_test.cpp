// GatewayCore without a bus or DDS: frames in, samples and command frames out.
#include "gateway_core.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <variant>
#include <vector>

#include "can/bus_load.hpp"
#include "can/frame_decoder.hpp"

namespace exo::gateway {
namespace {

using can::NodeStatus;
constexpr std::uint64_t kMs = 1'000'000;

can_frame feedback_frame(std::uint8_t node, std::uint32_t ticks, NodeStatus status,
                         std::uint8_t counter) {
  can::JointFeedback feedback;
  feedback.node = node;
  feedback.encoder_ticks = ticks;
  feedback.status = status;
  feedback.counter = counter & 0x0F;
  can_frame frame{};
  EXPECT_EQ(can::encode(feedback, frame), can::EncodeStatus::kOk);
  return frame;
}

std::vector<SensorSample> drain_samples(GatewayCore& core) {
  std::vector<SensorSample> samples;
  SensorSample sample;
  while (core.take_sample(sample)) samples.push_back(sample);
  return samples;
}

std::vector<GatewayEvent> drain_events(GatewayCore& core) {
  std::vector<GatewayEvent> events;
  GatewayEvent event;
  while (core.take_event(event)) events.push_back(event);
  return events;
}

// One sample period of all four nodes, starting at `time`, 50 us apart.
void send_cycle(GatewayCore& core, std::uint64_t time, std::uint8_t counter, NodeStatus status,
                std::uint32_t mask = 0xF) {
  for (std::uint8_t node = 0; node < 4; ++node) {
    if ((mask & (1U << node)) == 0) continue;
    core.on_frame_received(feedback_frame(node, 1000U + node, status, counter), time + node * 50'000);
  }
}

TEST(GatewayCore, CompleteCycleIsPublishedAtOnce) {
  GatewayCore core(GatewayConfig{});
  send_cycle(core, 0, 0, NodeStatus::kActive);
  const auto samples = drain_samples(core);
  ASSERT_EQ(samples.size(), 1U);
  EXPECT_EQ(samples[0].node_ok_mask, 0xFU);
  EXPECT_EQ(samples[0].joint_count, 4U);
  EXPECT_EQ(samples[0].stamp_ns, 0U);
  for (int node = 0; node < 4; ++node) {
    EXPECT_EQ(samples[0].encoder_ticks[node], 1000 + node);
    EXPECT_EQ(samples[0].node_status[node], static_cast<std::uint8_t>(NodeStatus::kActive));
  }
}

TEST(GatewayCore, CycleWithAMissingNodeIsPublishedAfterTheTimeoutWithItsBitClear) {
  GatewayCore core(GatewayConfig{});
  send_cycle(core, 0, 0, NodeStatus::kActive);
  drain_samples(core);
  // Node 2's frame of the next sample is lost.
  send_cycle(core, 1 * kMs, 1, NodeStatus::kActive, 0b1011);
  core.poll(1 * kMs + 1'000'000);
  EXPECT_TRUE(drain_samples(core).empty()) << "published before the cycle timeout";
  core.poll(1 * kMs + 1'500'000);
  const auto samples = drain_samples(core);
  ASSERT_EQ(samples.size(), 1U);
  EXPECT_EQ(samples[0].node_ok_mask, 0b1011U);
  EXPECT_EQ(samples[0].encoder_ticks[2], 1002) << "the missing node keeps its last value";
  const auto stats = core.statistics();
  EXPECT_EQ(stats.cycles_timed_out, 1U);
  EXPECT_EQ(stats.cycles_incomplete, 1U);
  EXPECT_EQ(stats.node_ok_mask, 0xFU) << "one lost frame does not trip the watchdog";
}

TEST(GatewayCore, ANodesNextFrameClosesTheOpenCycle) {
  GatewayCore core(GatewayConfig{});
  send_cycle(core, 0, 0, NodeStatus::kActive);
  drain_samples(core);
  send_cycle(core, 1 * kMs, 1, NodeStatus::kActive, 0b0111);  // node 3 missing
  send_cycle(core, 2 * kMs, 2, NodeStatus::kActive);          // before the cycle timeout
  const auto samples = drain_samples(core);
  ASSERT_EQ(samples.size(), 2U);
  EXPECT_EQ(samples[0].node_ok_mask, 0b0111U);
  EXPECT_EQ(samples[1].node_ok_mask, 0xFU);
}

TEST(GatewayCore, SampleIndexIsZeroWhileBootingThenFollowsTheCounters) {
  GatewayCore core(GatewayConfig{});
  std::uint8_t counter = 0;
  for (int k = 0; k < 3; ++k) send_cycle(core, k * kMs, counter++, NodeStatus::kBooting);
  for (int k = 3; k < 6; ++k) send_cycle(core, k * kMs, counter++, NodeStatus::kActive);
  // Every node skips one counter value (one sample period lost for all of them).
  ++counter;
  send_cycle(core, 7 * kMs, counter++, NodeStatus::kActive);
  send_cycle(core, 8 * kMs, counter++, NodeStatus::kActive);
  std::vector<std::uint64_t> indices;
  for (const auto& sample : drain_samples(core)) indices.push_back(sample.sample_index);
  EXPECT_EQ(indices, (std::vector<std::uint64_t>{0, 0, 0, 1, 2, 3, 5, 6}));
}

TEST(GatewayCore, SampleIndexSurvivesALostReferenceFrameAndCounterWrap) {
  GatewayCore core(GatewayConfig{});
  std::uint8_t counter = 0;
  std::uint64_t time = 0;
  std::vector<SensorSample> samples;
  auto collect = [&] {
    for (const auto& sample : drain_samples(core)) samples.push_back(sample);
  };
  for (int k = 0; k < 20; ++k, time += kMs) {
    send_cycle(core, time, counter++, NodeStatus::kActive);
    collect();
  }
  // Node 0 (the reference) loses one frame: the cycle completes on timeout without it.
  send_cycle(core, time, counter++, NodeStatus::kActive, 0b1110);
  core.poll(time + 1'600'000);
  collect();
  time += kMs;
  // Its next frame arrives with counter delta 2 (one skipped): the index must not jump by 2.
  for (int k = 0; k < 3; ++k, time += kMs) {
    send_cycle(core, time, counter++, NodeStatus::kActive);
    collect();
  }
  ASSERT_EQ(samples.size(), 24U);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ(samples[i].sample_index, i + 1) << "cycle " << i;
  }
  EXPECT_EQ(samples[20].node_ok_mask, 0b1110U);
}

// The nodes' sample k: every node's frame carries counter k mod 16 and ticks that name (node, k),
// so a published sample shows whether each node's values are of the index it carries.
std::uint32_t ticks_of(std::uint8_t node, std::uint64_t k) {
  return 1000U * (node + 1U) + static_cast<std::uint32_t>(k);
}

void send_sample(GatewayCore& core, std::uint64_t time, std::uint64_t k, std::uint32_t mask = 0xF,
                 NodeStatus status = NodeStatus::kActive, std::uint64_t spacing_ns = 50'000) {
  for (std::uint8_t node = 0; node < 4; ++node) {
    if ((mask & (1U << node)) == 0) continue;
    core.on_frame_received(
        feedback_frame(node, ticks_of(node, k), status, static_cast<std::uint8_t>(k & 0x0F)),
        time + node * spacing_ns);
  }
}

// Every published sample's index grows, and every node it marks ok carries that sample's values.
void expect_samples_name_the_nodes_sample(const std::vector<SensorSample>& samples) {
  std::uint64_t previous = 0;
  for (const SensorSample& sample : samples) {
    EXPECT_GT(sample.sample_index, previous) << "indices must grow";
    previous = sample.sample_index;
    for (std::uint8_t node = 0; node < 4; ++node) {
      if ((sample.node_ok_mask & (1U << node)) == 0) continue;
      EXPECT_EQ(static_cast<std::uint32_t>(sample.encoder_ticks[node]),
                ticks_of(node, sample.sample_index))
          << "node " << int(node) << " in sample " << sample.sample_index;
    }
  }
}

// A gateway stall longer than the node timeout and than a counter turn (25 ms): the watchdog
// declares every node lost, then the shell reads the 25 buffered samples in one burst. The nodes
// come back one by one; the index must still be the nodes' (the bug this replaced: every such
// return split one sample into two cycles, +1 to the index for the rest of the run).
TEST(GatewayCore, AGatewayStallKeepsTheNodesSampleIndex) {
  GatewayCore core(GatewayConfig{});
  std::vector<SensorSample> samples;
  auto collect = [&] {
    for (const auto& sample : drain_samples(core)) samples.push_back(sample);
  };
  std::uint64_t k = 1;
  for (; k <= 20; ++k) {
    send_sample(core, k * kMs, k);
    core.poll(k * kMs + 500'000);
    collect();
  }
  const std::uint64_t stall_end = (k + 25) * kMs;
  core.poll(stall_end);  // the shell wakes up: the watchdog fires first
  EXPECT_EQ(core.statistics().node_timeouts, 4U);
  for (std::uint64_t burst = 0; burst < 25; ++burst, ++k) {
    send_sample(core, stall_end + burst * 1'000, k, 0xF, NodeStatus::kActive, 100);
    core.poll(stall_end + burst * 1'000 + 500);
    collect();
  }
  for (std::uint64_t end = k + 5; k < end; ++k) {
    send_sample(core, k * kMs, k);
    collect();
  }
  ASSERT_FALSE(samples.empty());
  expect_samples_name_the_nodes_sample(samples);
  EXPECT_EQ(samples.back().sample_index, k - 1);
  EXPECT_EQ(samples.back().node_ok_mask, 0xFU);
  EXPECT_GE(samples.size(), 48U) << "at most the sample of the return is split";
}

// The shell reads a backlog in one burst (after a stall) and publishes only then: the sample
// queue (8) keeps the newest samples, which the controller answers, and drops the oldest, counted
// and reported once per burst (before 2026-12-23 it kept the oldest 8 and dropped the newest:
// the nodes' current samples waited behind stale ones, and nothing logged it).
TEST(GatewayCore, AFullSampleQueueKeepsTheNewestSamplesAndReportsTheDropOncePerBurst) {
  GatewayCore core(GatewayConfig{});
  for (std::uint64_t k = 1; k <= 20; ++k) send_sample(core, k * kMs, k);
  auto samples = drain_samples(core);
  ASSERT_EQ(samples.size(), 8U);
  for (std::size_t i = 0; i < samples.size(); ++i) EXPECT_EQ(samples[i].sample_index, 13U + i);
  expect_samples_name_the_nodes_sample(samples);
  EXPECT_EQ(core.statistics().samples_dropped, 12U);
  EXPECT_EQ(core.statistics().cycles_published, 20U);
  EXPECT_EQ(core.statistics().outputs_dropped, 0U) << "no command frame was dropped";
  auto dropped_events = [&] {
    std::vector<GatewayEvent> out;
    for (const auto& e : drain_events(core))
      if (e.kind == GatewayEvent::Kind::kSamplesDropped) out.push_back(e);
    return out;
  };
  auto events = dropped_events();
  ASSERT_EQ(events.size(), 1U) << "one report per burst, not one per sample";
  EXPECT_EQ(events[0].value, 1.0) << "the first sample dropped";
  EXPECT_EQ(events[0].count, 1U) << "dropped so far when it was reported";

  // Drained: a later burst is reported again; one that fits is not.
  for (std::uint64_t k = 21; k <= 28; ++k) send_sample(core, k * kMs, k);
  EXPECT_EQ(drain_samples(core).size(), 8U);
  EXPECT_TRUE(dropped_events().empty());
  for (std::uint64_t k = 29; k <= 38; ++k) send_sample(core, k * kMs, k);
  samples = drain_samples(core);
  ASSERT_EQ(samples.size(), 8U);
  EXPECT_EQ(samples.front().sample_index, 31U);
  EXPECT_EQ(samples.back().sample_index, 38U);
  events = dropped_events();
  ASSERT_EQ(events.size(), 1U);
  EXPECT_EQ(events[0].value, 29.0);
  EXPECT_EQ(events[0].count, 13U);
  EXPECT_EQ(core.statistics().samples_dropped, 14U);
}

// Emulated nodes stall (exo-sim-nodes skips the periods it missed without sampling them): 30 ms
// of silence, then the next sample with the next counter. A stall loses no sample: +1, not +30.
TEST(GatewayCore, ANodeStallLongerThanACounterTurnStepsTheIndexByOne) {
  GatewayCore core(GatewayConfig{});
  std::vector<SensorSample> samples;
  std::uint64_t time = 0;
  for (std::uint64_t k = 1; k <= 40; ++k) {
    time += k == 21 ? 30 * kMs : kMs;
    send_sample(core, time, k);
    core.poll(time + 500'000);
    for (const auto& sample : drain_samples(core)) samples.push_back(sample);
  }
  expect_samples_name_the_nodes_sample(samples);
  EXPECT_EQ(samples.back().sample_index, 40U);
}

// Lost frames: one node loses 3 (counter delta 4), every node loses 5 (the index jumps by 6),
// one node loses 8 (beyond the decoder's counter window: two stale frames, then it resyncs),
// one node is silent 20 samples (declared lost, its counter turned once: 16 are added from the
// others' index) and a late frame of a cycle that timed out without it is dropped.
TEST(GatewayCore, LostFramesKeepEveryNodeOnTheNodesSampleIndex) {
  GatewayCore core(GatewayConfig{});
  std::vector<SensorSample> samples;
  std::uint64_t k = 1;
  auto step = [&](std::uint32_t mask) {
    send_sample(core, k * kMs, k, mask);
    core.poll(k * kMs + 900'000);
    core.poll(k * kMs + 990'000);
    for (const auto& sample : drain_samples(core)) samples.push_back(sample);
    ++k;
  };
  for (int i = 0; i < 10; ++i) step(0xF);
  for (int i = 0; i < 3; ++i) step(0b1101);  // node 1 loses 3
  for (int i = 0; i < 5; ++i) step(0xF);
  k += 5;  // every node loses 5
  for (int i = 0; i < 5; ++i) step(0xF);
  for (int i = 0; i < 8; ++i) step(0b1011);  // node 2 loses 8 (< node_timeout)
  for (int i = 0; i < 5; ++i) step(0xF);
  for (int i = 0; i < 20; ++i) step(0b0111);  // node 3 silent 20: declared lost
  for (int i = 0; i < 5; ++i) step(0xF);
  // Node 0's frame of sample k is late: the cycle times out without it, then it arrives.
  send_sample(core, k * kMs, k, 0b1110);
  core.poll(k * kMs + 1'600'000);
  send_sample(core, k * kMs + 1'700'000, k, 0b0001);
  for (const auto& sample : drain_samples(core)) samples.push_back(sample);
  ++k;
  for (int i = 0; i < 5; ++i) step(0xF);

  expect_samples_name_the_nodes_sample(samples);
  EXPECT_EQ(samples.back().sample_index, k - 1);
  EXPECT_EQ(samples.back().node_ok_mask, 0xFU);
  const auto stats = core.statistics();
  EXPECT_EQ(stats.node_timeouts, 1U);
  EXPECT_EQ(stats.sample_index_realignments, 1U);
  // Late: node 3's first frame back (its sample was complete without the lost node) and node 0's.
  EXPECT_EQ(stats.feedback_frames_late, 2U);
  // Complete: 10, 5 after node 1, 5 after all, 4 after node 2 (its first frame back is stale),
  // 4 after node 3 (its first frame back is late), 5 at the end.
  std::size_t complete = 0;
  for (const auto& sample : samples) complete += sample.node_ok_mask == 0xFU;
  EXPECT_EQ(complete, 10U + 5 + 5 + 4 + 4 + 5);
}

// A gateway that starts while the nodes boot (their counters already running, not at 0): the
// first sample after kBooting is 1 whatever the counter. One that starts after they left
// kBooting cannot know their count from 4 bits and counts from its first frame (the documented
// limit).
TEST(GatewayCore, AGatewayStartedWhileTheNodesBootCountsFromTheirFirstActiveSample) {
  GatewayCore core(GatewayConfig{});
  std::vector<std::uint64_t> indices;
  std::uint8_t counter = 11;
  std::uint64_t time = 0;
  for (int i = 0; i < 27; ++i, time += kMs) {
    send_cycle(core, time, counter++, i < 7 ? NodeStatus::kBooting : NodeStatus::kActive);
    for (const auto& sample : drain_samples(core)) indices.push_back(sample.sample_index);
  }
  ASSERT_EQ(indices.size(), 27U);
  for (std::size_t i = 0; i < indices.size(); ++i) EXPECT_EQ(indices[i], i < 7 ? 0 : i - 6) << i;

  GatewayCore late(GatewayConfig{});
  std::vector<SensorSample> samples;
  for (std::uint64_t k = 500; k < 520; ++k) {
    send_sample(late, k * kMs, k);
    for (const auto& sample : drain_samples(late)) samples.push_back(sample);
  }
  ASSERT_EQ(samples.size(), 20U);
  EXPECT_EQ(samples.front().sample_index, 1U);
  EXPECT_EQ(samples.back().sample_index, 20U);
}

TEST(GatewayCore, WatchdogMarksASilentNodeOnceAndItsReturn) {
  GatewayConfig config;
  config.node_timeout_ns = 10 * kMs;
  GatewayCore core(config);
  send_cycle(core, 0, 0, NodeStatus::kActive);
  auto events = drain_events(core);
  int online = 0;
  for (const auto& e : events) online += e.kind == GatewayEvent::Kind::kNodeOnline;
  EXPECT_EQ(online, 4);
  // Node 1 goes silent; the others keep sending.
  std::uint8_t counter = 1;
  std::uint64_t time = kMs;
  for (; time <= 30 * kMs; time += kMs) {
    send_cycle(core, time, counter++, NodeStatus::kActive, 0b1101);
    core.poll(time + 200'000);
  }
  events = drain_events(core);
  int timeouts = 0;
  for (const auto& e : events) {
    if (e.kind == GatewayEvent::Kind::kNodeTimeout) {
      ++timeouts;
      EXPECT_EQ(e.node, 1);
      EXPECT_GT(e.value, 10.0);  // silent ms
    }
  }
  EXPECT_EQ(timeouts, 1) << "logged once per transition";
  auto stats = core.statistics();
  EXPECT_EQ(stats.node_ok_mask, 0b1101U);
  EXPECT_EQ(stats.node_timeouts, 1U);
  // Once the node is declared lost, cycles of the other three complete without waiting.
  const auto samples = drain_samples(core);
  EXPECT_EQ(samples.back().node_ok_mask, 0b1101U);
  const std::uint64_t timed_out_before = stats.cycles_timed_out;
  send_cycle(core, time, counter++, NodeStatus::kActive, 0b1101);
  EXPECT_EQ(drain_samples(core).size(), 1U);
  EXPECT_EQ(core.statistics().cycles_timed_out, timed_out_before);
  // It comes back.
  time += kMs;
  send_cycle(core, time, counter++, NodeStatus::kActive);
  events = drain_events(core);
  ASSERT_EQ(events.size(), 1U);
  EXPECT_EQ(events[0].kind, GatewayEvent::Kind::kNodeOnline);
  EXPECT_EQ(events[0].node, 1);
  EXPECT_EQ(core.statistics().node_ok_mask, 0xFU);
}

// One command as the gateway sends it: the left leg's frame, then the right leg's.
struct CommandFrames {
  std::array<can_frame, can::kLegCount> legs{};
};

// Takes the next command's two frames off the core's queue (false: none queued).
bool take_command(GatewayCore& core, CommandFrames& out) {
  if (!core.take_frame_to_send(out.legs[0])) return false;
  EXPECT_EQ(out.legs[0].can_id, can::joint_torque_command_id(0)) << "the left leg's frame first";
  EXPECT_TRUE(core.take_frame_to_send(out.legs[1])) << "a command is both legs' frames";
  EXPECT_EQ(out.legs[1].can_id, can::joint_torque_command_id(1));
  return true;
}

// Both frames decoded into the four-joint command; they must carry the same counter.
can::JointTorqueCommand decode_command(const CommandFrames& frames) {
  can::JointTorqueCommand command;
  for (std::size_t leg = 0; leg < can::kLegCount; ++leg) {
    can::DecodedFrame decoded;
    EXPECT_EQ(can::decode(frames.legs[leg], decoded), can::Rejection::kNone);
    const auto half = std::get<can::LegTorqueCommand>(decoded.payload);
    EXPECT_EQ(half.leg, leg);
    for (std::size_t slot = 0; slot < can::kJointsPerLeg; ++slot) {
      command.torque_Nm[can::kJointsPerLeg * leg + slot] = half.torque_Nm[slot];
      command.enable[can::kJointsPerLeg * leg + slot] = half.enable[slot];
    }
    if (leg == 0) command.counter = half.counter;
    EXPECT_EQ(half.counter, command.counter) << "both legs answer the same cycle";
  }
  return command;
}

// Publishes one complete cycle of all nodes and returns its sample index.
std::uint64_t publish_cycle(GatewayCore& core, std::uint64_t time, std::uint8_t counter,
                            NodeStatus status = NodeStatus::kActive) {
  send_cycle(core, time, counter, status);
  const auto samples = drain_samples(core);
  EXPECT_EQ(samples.size(), 1U);
  return samples.empty() ? 0 : samples.back().sample_index;
}

TEST(GatewayCore, ASilentNodeStopsTheCommandsEnableFalseUntilItReportsAgain) {
  GatewayConfig config;
  config.node_timeout_ns = 10 * kMs;
  config.command_timeout_ns = 1000 * kMs;  // the controller is never silent here
  GatewayCore core(config);
  CommandRequest request;
  request.joint_count = 4;
  request.enable = true;
  request.torque_Nm = {5.0, -5.0, 5.0, -5.0};
  CommandFrames frame{};
  std::uint8_t counter = 0;
  std::uint64_t time = 0;
  // All nodes report: the command goes out as it is.
  request.sample_index = publish_cycle(core, time, counter++);
  core.on_command(request, time + 300'000);
  ASSERT_TRUE(take_command(core, frame));
  EXPECT_TRUE(decode_command(frame).enable[1]);
  EXPECT_EQ(decode_command(frame).torque_Nm[0], 5.0);
  // Node 2 goes silent; every command from the moment it is declared lost goes out as enable=false,
  // zero torque on every joint, still answering its cycle (its counter).
  int forwarded_while_silent = 0, withheld = 0;
  for (time = kMs; time <= 40 * kMs; time += kMs) {
    send_cycle(core, time, counter++, NodeStatus::kActive, 0b1011);
    core.poll(time + 200'000);
    core.poll(time + 1'600'000 - kMs);  // the cycle of three closes by its timeout the first times
    const auto samples = drain_samples(core);
    if (samples.empty()) continue;
    request.sample_index = samples.back().sample_index;
    core.on_command(request, time + 300'000);
    while (take_command(core, frame)) {
      const auto sent = decode_command(frame);
      EXPECT_EQ(sent.counter, can::command_counter(request.sample_index));
      const bool lost = (core.statistics().node_ok_mask & 0b0100U) == 0;
      if (!lost) continue;
      bool any_enabled = false;
      for (int joint = 0; joint < 4; ++joint) {
        any_enabled = any_enabled || sent.enable[joint];
        EXPECT_EQ(sent.torque_Nm[joint], 0.0) << joint;
      }
      forwarded_while_silent += any_enabled;
      ++withheld;
    }
  }
  EXPECT_EQ(forwarded_while_silent, 0);
  EXPECT_GE(withheld, 25) << "node 2 lost after 10 ms of 40";
  auto stats = core.statistics();
  EXPECT_EQ(stats.commands_withheld_node_silent, static_cast<std::uint64_t>(withheld));
  auto events = drain_events(core);
  int withheld_events = 0;
  for (const auto& e : events) {
    if (e.kind != GatewayEvent::Kind::kCommandsWithheld) continue;
    ++withheld_events;
    EXPECT_EQ(e.node, 2);
  }
  EXPECT_EQ(withheld_events, 1) << "once per episode";
  // Node 2 reports again: the next command is forwarded.
  request.sample_index = publish_cycle(core, time, counter++);
  core.on_command(request, time + 300'000);
  ASSERT_TRUE(take_command(core, frame));
  EXPECT_TRUE(decode_command(frame).enable[2]);
  EXPECT_EQ(decode_command(frame).torque_Nm[3], -5.0);
  EXPECT_EQ(core.statistics().commands_withheld_node_silent, stats.commands_withheld_node_silent);
  events = drain_events(core);
  bool forwarded = false;
  for (const auto& e : events) forwarded = forwarded || e.kind == GatewayEvent::Kind::kCommandsForwarded;
  EXPECT_TRUE(forwarded);
}

TEST(GatewayCore, ANodeThatNeverReportsStopsTheCommands) {
  GatewayConfig config;
  config.node_timeout_ns = 10 * kMs;
  GatewayCore core(config);
  CommandRequest request;
  request.joint_count = 4;
  request.enable = true;
  request.torque_Nm = {1.0, 1.0, 1.0, 1.0};
  CommandFrames frame{};
  std::uint8_t counter = 0;
  int frames_after_declared = 0, enabled_after_declared = 0;
  for (std::uint64_t time = 0; time <= 30 * kMs; time += kMs) {
    send_cycle(core, time, counter++, NodeStatus::kActive, 0b0111);  // node 3 never reports
    core.poll(time + 200'000);
    const auto samples = drain_samples(core);
    if (samples.empty()) continue;
    request.sample_index = samples.back().sample_index;
    core.on_command(request, time + 300'000);
    const bool declared = core.statistics().node_timeouts == 1;
    while (take_command(core, frame)) {
      if (!declared) continue;
      ++frames_after_declared;
      for (int joint = 0; joint < 4; ++joint) enabled_after_declared += decode_command(frame).enable[joint];
    }
  }
  EXPECT_GE(frames_after_declared, 15);
  EXPECT_EQ(enabled_after_declared, 0);
  EXPECT_EQ(core.statistics().commands_withheld_node_silent, static_cast<std::uint64_t>(frames_after_declared));
}

// Every joint of a command is checked before any goes out: one bad torque (NaN, +-Inf, beyond
// the protocol's +-300 N m, or beyond the joint's limit) and the whole command is rejected and
// answered with every joint disabled, torque 0; counted per joint and per command.
bool all_disabled(const can::JointTorqueCommand& command) {
  for (std::size_t joint = 0; joint < can::kJointCount; ++joint) {
    if (command.enable[joint] || command.torque_Nm[joint] != 0.0) return false;
  }
  return true;
}

TEST(GatewayCore, ACommandWithAnInvalidTorqueGoesOutWithEveryJointDisabledAndIsCounted) {
  GatewayCore core(GatewayConfig{});
  CommandRequest request;
  request.joint_count = 4;
  request.enable = true;
  request.torque_Nm = {1.0, std::numeric_limits<double>::quiet_NaN(), 300.5, -3.024};
  request.sample_index = publish_cycle(core, 0, 0);
  drain_events(core);
  EXPECT_EQ(core.on_command(request, 0), GatewayCore::CommandVerdict::kOnTime);
  CommandFrames frame{};
  ASSERT_TRUE(take_command(core, frame)) << "the cycle is answered (disabled)";
  EXPECT_FALSE(take_command(core, frame)) << "two frames per command";
  const can::JointTorqueCommand command = decode_command(frame);
  EXPECT_TRUE(all_disabled(command));
  EXPECT_EQ(command.counter, can::command_counter(request.sample_index));
  const GatewayStatistics stats = core.statistics();
  EXPECT_EQ(stats.joints_disabled_invalid_torque, 2U);
  EXPECT_EQ(stats.torques_over_limit, 0U);
  EXPECT_EQ(stats.commands_rejected_torque, 1U);
  EXPECT_EQ(stats.commands_sent, 1U);
  const auto events = drain_events(core);
  ASSERT_EQ(events.size(), 1U) << "one event per rejected command (its first bad joint)";
  EXPECT_EQ(events[0].kind, GatewayEvent::Kind::kCommandRejected);
  EXPECT_EQ(events[0].node, 1);
  EXPECT_EQ(events[0].count, 1U);

  // +-Inf alone, and the good command after it goes out as sent (rounded to the 0.01 N m step).
  request.torque_Nm = {1.0, 2.0, -std::numeric_limits<double>::infinity(), -3.024};
  request.sample_index = publish_cycle(core, kMs, 1);
  core.on_command(request, kMs);
  ASSERT_TRUE(take_command(core, frame));
  EXPECT_TRUE(all_disabled(decode_command(frame)));
  request.torque_Nm = {1.0, 2.0, 0.0, -3.024};
  request.sample_index = publish_cycle(core, 2 * kMs, 2);
  core.on_command(request, 2 * kMs);
  ASSERT_TRUE(take_command(core, frame));
  const can::JointTorqueCommand good = decode_command(frame);
  for (std::size_t joint = 0; joint < 4; ++joint) EXPECT_TRUE(good.enable[joint]) << joint;
  EXPECT_DOUBLE_EQ(good.torque_Nm[0], 1.0);
  EXPECT_NEAR(good.torque_Nm[3], -3.02, 1e-12);
  EXPECT_EQ(core.statistics().commands_rejected_torque, 2U);
  EXPECT_EQ(core.statistics().joints_disabled_invalid_torque, 3U);
}

TEST(GatewayCore, ATorqueBeyondItsJointsLimitRejectsTheWholeCommand) {
  GatewayConfig config;
  config.torque_limit_Nm = {100.0, 50.0, 100.0, 50.0};
  GatewayCore core(config);
  CommandRequest request;
  request.joint_count = 4;
  request.enable = true;
  // At the limit: forwarded, both signs.
  request.torque_Nm = {100.0, -50.0, -100.0, 50.0};
  request.sample_index = publish_cycle(core, 0, 0);
  core.on_command(request, 0);
  CommandFrames frame{};
  ASSERT_TRUE(take_command(core, frame));
  const can::JointTorqueCommand at_limit = decode_command(frame);
  for (std::size_t joint = 0; joint < 4; ++joint) {
    EXPECT_TRUE(at_limit.enable[joint]) << joint;
    EXPECT_DOUBLE_EQ(at_limit.torque_Nm[joint], request.torque_Nm[joint]) << joint;
  }
  // 0.01 N m beyond the knee's 50 N m (within the protocol's range): every joint disabled.
  request.torque_Nm = {10.0, 10.0, 10.0, -50.01};
  request.sample_index = publish_cycle(core, kMs, 1);
  drain_events(core);
  EXPECT_EQ(core.on_command(request, kMs), GatewayCore::CommandVerdict::kOnTime);
  ASSERT_TRUE(take_command(core, frame));
  const can::JointTorqueCommand beyond = decode_command(frame);
  EXPECT_TRUE(all_disabled(beyond)) << "never clamped, never the other joints alone";
  EXPECT_EQ(beyond.counter, can::command_counter(request.sample_index));
  GatewayStatistics stats = core.statistics();
  EXPECT_EQ(stats.torques_over_limit, 1U);
  EXPECT_EQ(stats.joints_disabled_invalid_torque, 0U);
  EXPECT_EQ(stats.commands_rejected_torque, 1U);
  auto events = drain_events(core);
  ASSERT_EQ(events.size(), 1U);
  EXPECT_EQ(events[0].kind, GatewayEvent::Kind::kTorqueOverLimit);
  EXPECT_EQ(events[0].node, 3);
  EXPECT_EQ(events[0].value, -50.01);
  EXPECT_EQ(events[0].limit, 50.0);
  // The hip's 100 N m applies to the hip: 60 N m there is fine, 60 N m on a knee is not.
  request.torque_Nm = {60.0, 60.0, 60.0, 0.0};
  request.sample_index = publish_cycle(core, 2 * kMs, 2);
  core.on_command(request, 2 * kMs);
  ASSERT_TRUE(take_command(core, frame));
  EXPECT_TRUE(all_disabled(decode_command(frame)));
  stats = core.statistics();
  EXPECT_EQ(stats.torques_over_limit, 2U);
  EXPECT_EQ(stats.commands_rejected_torque, 2U);
  // enable=false is not checked (nothing of it is forwarded) and goes out disabled as always.
  request.enable = false;
  request.torque_Nm = {500.0, 500.0, 500.0, 500.0};
  request.sample_index = publish_cycle(core, 3 * kMs, 3);
  core.on_command(request, 3 * kMs);
  ASSERT_TRUE(take_command(core, frame));
  EXPECT_TRUE(all_disabled(decode_command(frame)));
  EXPECT_EQ(core.statistics().commands_rejected_torque, 2U);
}

// Logged at most once per interval per kind: a stream of over-limit commands with a NaN one every
// 10th hides neither kind.
TEST(GatewayCore, TorqueRejectionsAreLoggedAtMostOncePerIntervalPerKind) {
  GatewayConfig config;
  config.torque_limit_Nm = {100.0, 100.0, 100.0, 100.0};
  config.torque_log_interval_ns = 1000 * kMs;
  GatewayCore core(config);
  CommandRequest request;
  request.joint_count = 4;
  request.enable = true;
  std::vector<GatewayEvent> over_limit, invalid;
  constexpr int kCommands = 2500;  // 2.5 s of 1 kHz, every one rejected
  for (int k = 0; k < kCommands; ++k) {
    const std::uint64_t time = static_cast<std::uint64_t>(k) * kMs;
    request.torque_Nm = {0.0, 150.0, 0.0, 0.0};
    if (k % 10 == 5) request.torque_Nm[2] = std::numeric_limits<double>::quiet_NaN();
    request.sample_index = publish_cycle(core, time, static_cast<std::uint8_t>(k));
    core.on_command(request, time + 300'000);
    CommandFrames frame{};
    ASSERT_TRUE(take_command(core, frame));
    ASSERT_TRUE(all_disabled(decode_command(frame))) << k;
    for (const GatewayEvent& event : drain_events(core)) {
      if (event.kind == GatewayEvent::Kind::kTorqueOverLimit) over_limit.push_back(event);
      if (event.kind == GatewayEvent::Kind::kCommandRejected) invalid.push_back(event);
    }
  }
  const GatewayStatistics stats = core.statistics();
  EXPECT_EQ(stats.commands_rejected_torque, static_cast<std::uint64_t>(kCommands));
  EXPECT_EQ(stats.torques_over_limit, static_cast<std::uint64_t>(kCommands));
  EXPECT_EQ(stats.joints_disabled_invalid_torque, static_cast<std::uint64_t>(kCommands / 10));
  EXPECT_EQ(stats.events_dropped, 0U);
  // The first bad joint names the kind: joint 1's 150 N m comes before joint 2's NaN, so every
  // command is logged as over the limit; a NaN alone on a joint before it is logged as invalid.
  ASSERT_EQ(over_limit.size(), 3U) << "at 0, 1 and 2 s";
  EXPECT_EQ(over_limit[0].count, 1U);
  EXPECT_EQ(over_limit[1].count, 1001U);
  EXPECT_EQ(over_limit[2].count, 2001U);
  EXPECT_EQ(over_limit[1].time_ns, 1000 * kMs + 300'000);
  EXPECT_TRUE(invalid.empty());

  request.torque_Nm = {std::numeric_limits<double>::infinity(), 0.0, 0.0, 0.0};
  const std::uint64_t time = static_cast<std::uint64_t>(kCommands) * kMs;
  request.sample_index = publish_cycle(core, time, static_cast<std::uint8_t>(kCommands));
  core.on_command(request, time + 300'000);
  for (const GatewayEvent& event : drain_events(core)) {
    if (event.kind == GatewayEvent::Kind::kCommandRejected) invalid.push_back(event);
  }
  ASSERT_EQ(invalid.size(), 1U) << "its own interval: logged although over-limit ones just were";
  EXPECT_EQ(invalid[0].node, 0);
  EXPECT_EQ(invalid[0].count, static_cast<std::uint64_t>(kCommands) + 1);
}

TEST(GatewayCore, CommandCounterIsTheAnsweredSampleAndDisabledOrAbsentJointsHoldZero) {
  GatewayConfig config;
  config.joint_count = 1;
  GatewayCore core(config);
  CommandRequest request;
  request.joint_count = 1;
  request.enable = true;
  request.torque_Nm = {2.0, 5.0, 5.0, 5.0};
  request.sample_index = publish_cycle(core, 0, 6);
  core.on_command(request, 0);
  request.enable = false;
  request.sample_index = publish_cycle(core, kMs, 7);
  core.on_command(request, kMs);
  CommandFrames first{}, second{};
  ASSERT_TRUE(take_command(core, first));
  ASSERT_TRUE(take_command(core, second));
  const auto a = decode_command(first), b = decode_command(second);
  EXPECT_EQ(a.counter, can::command_counter(request.sample_index - 1));
  EXPECT_EQ(b.counter, can::command_counter(request.sample_index));
  EXPECT_TRUE(a.enable[0]);
  for (int joint = 1; joint < 4; ++joint) {
    EXPECT_FALSE(a.enable[joint]) << "the rig has node 0 only";
    EXPECT_EQ(a.torque_Nm[joint], 0.0);
  }
  for (int joint = 0; joint < 4; ++joint) EXPECT_FALSE(b.enable[joint]);
}

TEST(GatewayCore, ACommandWhoseJointCountIsNotTheRigsIsRejectedCountedAndNotForwarded) {
  for (const std::size_t rig : {std::size_t{1}, std::size_t{4}}) {
    GatewayConfig config;
    config.joint_count = rig;
    GatewayCore core(config);
    std::uint8_t cycle = 0;
    for (const std::uint32_t count : {0U, 2U, 5U, 0xFFFFFFFFU, rig == 1 ? 4U : 1U}) {
      const std::uint64_t now = cycle * kMs;
      SCOPED_TRACE("rig " + std::to_string(rig) + ", joint_count " + std::to_string(count));
      const std::uint64_t before = core.statistics().commands_rejected_joint_count;
      CommandRequest request;
      request.joint_count = count;
      request.enable = true;
      request.torque_Nm = {5.0, 5.0, 5.0, 5.0};
      request.sample_index = publish_cycle(core, now, cycle++);
      drain_events(core);
      EXPECT_EQ(core.on_command(request, now), GatewayCore::CommandVerdict::kRejected);
      can_frame frame{};
      EXPECT_FALSE(core.take_frame_to_send(frame)) << "a rejected command is not forwarded";
      EXPECT_EQ(core.statistics().commands_rejected_joint_count, before + 1);
      const auto events = drain_events(core);
      ASSERT_EQ(events.size(), 1U);
      EXPECT_EQ(events[0].kind, GatewayEvent::Kind::kCommandJointCountRejected);
      EXPECT_EQ(events[0].value, static_cast<double>(count));
      // The cycle stays unanswered: the rig's command for it still goes out.
      request.joint_count = static_cast<std::uint32_t>(rig);
      EXPECT_EQ(core.on_command(request, now), GatewayCore::CommandVerdict::kOnTime);
      CommandFrames answer;
      ASSERT_TRUE(take_command(core, answer));
      EXPECT_TRUE(decode_command(answer).enable[0]);
    }
    EXPECT_EQ(core.statistics().commands_sent, 5U);
  }
}

TEST(GatewayCore, ControllerSilenceSendsEnableFalseOnlyAfterItsFirstCommand) {
  GatewayConfig config;
  config.node_timeout_ns = 100 * kMs;  // the nodes report sparsely here; only the controller is silent
  GatewayCore core(config);
  CommandFrames frame{};
  core.poll(100 * kMs);
  EXPECT_FALSE(take_command(core, frame)) << "no command ever: nothing to time out";
  CommandRequest request;
  request.joint_count = 4;
  request.enable = true;
  request.torque_Nm = {1.0, 1.0, 1.0, 1.0};
  request.sample_index = publish_cycle(core, 100 * kMs, 0);
  core.on_command(request, 100 * kMs);
  ASSERT_TRUE(take_command(core, frame));
  // The next cycle is not answered; its disable frame goes out when the watchdog fires.
  const std::uint64_t unanswered = publish_cycle(core, 110 * kMs, 1);
  core.poll(119 * kMs);
  EXPECT_FALSE(take_command(core, frame));
  core.poll(121 * kMs);
  ASSERT_TRUE(take_command(core, frame));
  const auto disable = decode_command(frame);
  EXPECT_EQ(disable.counter, can::command_counter(unanswered));
  for (int joint = 0; joint < 4; ++joint) {
    EXPECT_FALSE(disable.enable[joint]);
    EXPECT_EQ(disable.torque_Nm[joint], 0.0);
  }
  // While the controller stays silent, every node cycle carries another enable=false frame, each
  // answering its own cycle (a repeated counter would be rejected by the nodes).
  const std::uint64_t next = publish_cycle(core, 122 * kMs, 2);
  ASSERT_TRUE(take_command(core, frame));
  EXPECT_FALSE(decode_command(frame).enable[0]);
  EXPECT_EQ(decode_command(frame).counter, can::command_counter(next));
  auto stats = core.statistics();
  EXPECT_EQ(stats.command_timeouts, 1U);
  EXPECT_EQ(stats.disable_frames_sent, 2U);
  // The controller's answer to a cycle a disable frame already answered is not sent (the nodes
  // would reject the repeated counter) but ends the timeout: the next cycle is the controller's.
  request.sample_index = next;
  EXPECT_EQ(core.on_command(request, 123 * kMs), GatewayCore::CommandVerdict::kDuplicated);
  EXPECT_FALSE(take_command(core, frame));
  request.sample_index = publish_cycle(core, 124 * kMs, 3);
  EXPECT_FALSE(take_command(core, frame)) << "no disable frame once the controller is back";
  EXPECT_EQ(core.on_command(request, 124 * kMs), GatewayCore::CommandVerdict::kOnTime);
  ASSERT_TRUE(take_command(core, frame));
  EXPECT_TRUE(decode_command(frame).enable[0]);
  EXPECT_EQ(core.statistics().disable_frames_sent, 2U);
  auto events = drain_events(core);
  EXPECT_EQ(events.back().kind, GatewayEvent::Kind::kCommandResumed);
}

TEST(GatewayCore, CommandsArePairedWithTheCycleTheyAnswer) {
  GatewayCore core(GatewayConfig{});
  CommandRequest request;
  request.joint_count = 4;
  request.enable = true;
  request.torque_Nm = {1.0, 1.0, 1.0, 1.0};
  CommandFrames frame{};
  using Verdict = GatewayCore::CommandVerdict;

  request.sample_index = 5;
  EXPECT_EQ(core.on_command(request, 0), Verdict::kStale) << "no cycle yet";
  EXPECT_FALSE(take_command(core, frame));

  const std::uint64_t s1 = publish_cycle(core, 0, 0);
  request.sample_index = s1 + 1;
  EXPECT_EQ(core.on_command(request, 100'000), Verdict::kStale) << "from the future";
  request.sample_index = s1;
  EXPECT_EQ(core.on_command(request, 200'000), Verdict::kOnTime);
  EXPECT_EQ(core.on_command(request, 300'000), Verdict::kDuplicated);
  EXPECT_TRUE(take_command(core, frame));
  EXPECT_FALSE(take_command(core, frame)) << "one command per cycle";

  // s2 gets no command before s3 closes; its answer then is late and still forwarded.
  const std::uint64_t s2 = publish_cycle(core, kMs, 1);
  const std::uint64_t s3 = publish_cycle(core, 2 * kMs, 2);
  request.sample_index = s2;
  EXPECT_EQ(core.on_command(request, 2 * kMs + 100'000), Verdict::kLate);
  ASSERT_TRUE(take_command(core, frame));
  EXPECT_EQ(decode_command(frame).counter, can::command_counter(s2));
  request.sample_index = s3;
  EXPECT_EQ(core.on_command(request, 2 * kMs + 200'000), Verdict::kOnTime);
  request.sample_index = s2;
  EXPECT_EQ(core.on_command(request, 2 * kMs + 300'000), Verdict::kStale)
      << "older than a command already sent";

  // s4, s5 and s6 unanswered: an answer to s4 once s6 closed is neither current nor previous.
  const std::uint64_t s4 = publish_cycle(core, 3 * kMs, 3);
  publish_cycle(core, 4 * kMs, 4);
  publish_cycle(core, 5 * kMs, 5);
  request.sample_index = s4;
  EXPECT_EQ(core.on_command(request, 5 * kMs + 100'000), Verdict::kStale);

  const auto stats = core.statistics();
  EXPECT_EQ(stats.commands_on_time, 2U);
  EXPECT_EQ(stats.commands_late, 1U);
  EXPECT_EQ(stats.commands_duplicated, 1U);
  EXPECT_EQ(stats.commands_stale, 4U);
  EXPECT_EQ(stats.commands_sent, 3U);
  // From the first forwarded command on: s1 answered, s2 not in time, s3 answered, s4 and s5 not.
  EXPECT_EQ(stats.cycles_since_first_command, 5U);
  EXPECT_EQ(stats.cycles_without_command, 3U);
}

TEST(GatewayCore, LatencyRunsFromTheCyclesLastFrameToTheCommandOnTheBus) {
  GatewayCore core(GatewayConfig{});
  CommandRequest request;
  request.joint_count = 4;
  request.enable = true;
  CommandFrames frame{};
  // send_cycle puts the last of four frames 150 us after the first. A cycle is answered when both
  // legs' frames are on the bus: the latency ends at the second (right leg's) frame.
  const std::array<std::uint64_t, 3> sent_after_last_frame_ns = {420'000, 455'000, 1'260'000};
  for (std::size_t k = 0; k < sent_after_last_frame_ns.size(); ++k) {
    const std::uint64_t start = k * 2 * kMs;
    request.sample_index = publish_cycle(core, start, static_cast<std::uint8_t>(k));
    core.on_command(request, start + 200'000);
    // As the shell does: take a frame, send it, take the next.
    can_frame leg{};
    ASSERT_TRUE(core.take_frame_to_send(leg));
    EXPECT_EQ(leg.can_id, can::joint_torque_command_id(0));
    core.on_frame_sent(leg, start + 150'000 + sent_after_last_frame_ns[k] - 100'000);
    ASSERT_TRUE(core.take_frame_to_send(leg));
    EXPECT_EQ(leg.can_id, can::joint_torque_command_id(1));
    core.on_frame_sent(leg, start + 150'000 + sent_after_last_frame_ns[k]);
  }
  // A failed send (no on_frame_sent) measures nothing: of both frames, or of the left one only
  // (that cycle's left leg never got its command).
  request.sample_index = publish_cycle(core, 10 * kMs, 5);
  core.on_command(request, 10 * kMs);
  ASSERT_TRUE(take_command(core, frame));
  request.sample_index = publish_cycle(core, 12 * kMs, 6);
  core.on_command(request, 12 * kMs);
  can_frame left{}, right{};
  ASSERT_TRUE(core.take_frame_to_send(left));
  ASSERT_TRUE(core.take_frame_to_send(right));
  core.on_frame_sent(right, 12 * kMs + 500'000);
  const auto stats = core.statistics();
  EXPECT_EQ(stats.latency_samples, 3U);
  EXPECT_EQ(stats.frames_sent, 7U);
  EXPECT_EQ(stats.latency_histogram[42], 1U);
  EXPECT_EQ(stats.latency_histogram[45], 1U);
  EXPECT_EQ(stats.latency_histogram[126], 1U);
  EXPECT_EQ(stats.latency_max_ns, 1'260'000U);
  EXPECT_DOUBLE_EQ(metrics::latency_quantile_ns(stats.latency_histogram, 0.5, stats.latency_max_ns),
                   455'000.0);
  EXPECT_DOUBLE_EQ(metrics::latency_quantile_ns(stats.latency_histogram, 0.99, stats.latency_max_ns),
                   1'265'000.0);
}

TEST(GatewayCore, LatencyQuantilesOfAnEmptyOrOverflowingHistogram) {
  metrics::LatencyHistogram histogram{};
  EXPECT_EQ(metrics::latency_quantile_ns(histogram, 0.5, 0), 0.0);
  histogram[0] = 98;
  histogram[metrics::kLatencyBins - 1] = 2;  // beyond the histogram's range: reported as the maximum
  EXPECT_DOUBLE_EQ(metrics::latency_quantile_ns(histogram, 0.5, 9'000'000), 5'000.0);
  EXPECT_DOUBLE_EQ(metrics::latency_quantile_ns(histogram, 0.98, 9'000'000), 5'000.0);
  EXPECT_DOUBLE_EQ(metrics::latency_quantile_ns(histogram, 0.99, 9'000'000), 9'000'000.0);
}

TEST(GatewayCore, RejectedFramesAreCountedByReason) {
  GatewayCore core(GatewayConfig{});
  can_frame good = feedback_frame(0, 10, NodeStatus::kActive, 3);
  core.on_frame_received(good, 0);
  core.on_frame_received(good, 1);  // same counter again
  can_frame corrupt = feedback_frame(0, 10, NodeStatus::kActive, 4);
  corrupt.data[2] ^= 0x10;
  core.on_frame_received(corrupt, 2);
  can_frame short_frame = feedback_frame(0, 10, NodeStatus::kActive, 4);
  short_frame.len = 3;
  core.on_frame_received(short_frame, 3);
  can_frame unknown{};
  unknown.can_id = 0x123;
  unknown.len = 2;
  core.on_frame_received(unknown, 4);
  const auto stats = core.statistics();
  EXPECT_EQ(stats.frames_received, 5U);
  EXPECT_EQ(stats.frames_accepted, 1U);
  EXPECT_EQ(stats.frames_rejected, 4U);
  using can::Rejection;
  EXPECT_EQ(stats.rejected_by_reason[static_cast<int>(Rejection::kRepeatedCounter)], 1U);
  EXPECT_EQ(stats.rejected_by_reason[static_cast<int>(Rejection::kBadCrc)], 1U);
  EXPECT_EQ(stats.rejected_by_reason[static_cast<int>(Rejection::kWrongDlc)], 1U);
  EXPECT_EQ(stats.rejected_by_reason[static_cast<int>(Rejection::kUnknownId)], 1U);
}

TEST(GatewayCore, BusLoadIsTheWorstCaseBitsOfTheObservedFramesOverTheWindow) {
  GatewayCore core(GatewayConfig{});
  // One second of 4 feedback frames (DLC 5) received and 1 command (2 frames, DLC 6) sent per ms.
  std::uint8_t counter = 0;
  std::array<can_frame, can::kLegCount> command{};
  ASSERT_EQ(can::encode(can::JointTorqueCommand{}, command), can::EncodeStatus::kOk);
  for (int k = 0; k < 1000; ++k) {
    send_cycle(core, static_cast<std::uint64_t>(k) * kMs, counter++, NodeStatus::kActive);
    for (const can_frame& leg : command) {
      core.on_frame_sent(leg, static_cast<std::uint64_t>(k) * kMs + 300'000);
    }
    drain_samples(core);
  }
  EXPECT_EQ(core.statistics().bus_load_percent, 0.0) << "no complete window yet";
  core.poll(1000 * kMs);
  const double bits =
      1000.0 * (4 * can::worst_case_frame_bits(5) + 2 * can::worst_case_frame_bits(6));
  EXPECT_NEAR(core.statistics().bus_load_percent, 100.0 * bits / 1e6, 1e-9);
  EXPECT_EQ(core.statistics().frames_sent, 2000U);
}

TEST(GatewayCore, ImuHalvesArePairedByCounterAndPlantarGoesOutOnce) {
  GatewayCore core(GatewayConfig{});
  can_frame frame{};
  ASSERT_EQ(can::encode(can::ImuAcceleration{{1.0, 2.0, 9.8}, 5}, frame), can::EncodeStatus::kOk);
  core.on_frame_received(frame, 0);
  ASSERT_EQ(can::encode(can::ImuAngularRate{{0.1, 0.2, 0.3}, 5}, frame), can::EncodeStatus::kOk);
  core.on_frame_received(frame, 1);
  // An acceleration without its partner must not show up.
  ASSERT_EQ(can::encode(can::ImuAcceleration{{-1.0, -1.0, -1.0}, 6}, frame), can::EncodeStatus::kOk);
  core.on_frame_received(frame, 2);
  can::PlantarPressure right;
  right.leg = 1;
  right.heel_counts = 700;
  right.toe_counts = 80;
  ASSERT_EQ(can::encode(right, frame), can::EncodeStatus::kOk);
  core.on_frame_received(frame, 3);
  send_cycle(core, kMs, 0, NodeStatus::kActive);
  const auto samples = drain_samples(core);
  ASSERT_EQ(samples.size(), 1U);
  EXPECT_NEAR(samples[0].imu_acceleration_mps2[2], 9.8, 1e-5);
  EXPECT_NEAR(samples[0].imu_angular_rate_radps[1], 0.2, 1e-6);
  EXPECT_EQ(samples[0].plantar_pressure[2], 700.0F);
  EXPECT_EQ(samples[0].plantar_pressure[3], 80.0F);
  // No left plantar frame yet: not measured (NaN), not 0 (a stand-in the classifier would seed
  // its floor with).
  EXPECT_TRUE(std::isnan(samples[0].plantar_pressure[0]));
  EXPECT_TRUE(std::isnan(samples[0].plantar_pressure[1]));
  // The next cycle brought no plantar frame: NaN (not measured in it), not the last value again;
  // the IMU pair is held.
  send_cycle(core, 2 * kMs, 1, NodeStatus::kActive);
  const auto next = drain_samples(core);
  ASSERT_EQ(next.size(), 1U);
  for (const float p : next[0].plantar_pressure) EXPECT_TRUE(std::isnan(p));
  EXPECT_NEAR(next[0].imu_acceleration_mps2[2], 9.8, 1e-5);
}

TEST(GatewayCore, ANodeThatNeverReportsIsWaitedForThenDeclaredMissing) {
  GatewayCore core(GatewayConfig{});
  std::uint8_t counter = 0;
  std::uint64_t time = 0;
  std::size_t published = 0;
  for (; time <= 20 * kMs; time += kMs) {
    send_cycle(core, time, counter++, NodeStatus::kActive, 0b0111);  // node 3 is never there
    core.poll(time + 100'000);
    published += drain_samples(core).size();
  }
  EXPECT_GT(published, 15U);
  const auto stats = core.statistics();
  EXPECT_EQ(stats.node_timeouts, 1U) << "declared missing once, node_timeout after the first frame";
  EXPECT_EQ(stats.node_ok_mask, 0b0111U);
  // From then on the three-node cycles complete on their own.
  send_cycle(core, time, counter++, NodeStatus::kActive, 0b0111);
  const auto samples = drain_samples(core);
  ASSERT_EQ(samples.size(), 1U);
  EXPECT_EQ(samples[0].node_ok_mask, 0b0111U);
}

TEST(GatewayCore, RejectsBadConfiguration) {
  GatewayConfig config;
  config.joint_count = 2;
  EXPECT_THROW(GatewayCore{config}, std::invalid_argument);
  config.joint_count = 4;
  config.node_timeout_ns = 1'000'000;  // shorter than the cycle timeout
  EXPECT_THROW(GatewayCore{config}, std::invalid_argument);
  // Torque limits: > 0 and within the command frame's +-300 N m for every configured joint.
  for (const double limit : {0.0, -1.0, can::kMaxTorque_Nm + 0.01,
                             std::numeric_limits<double>::quiet_NaN(),
                             std::numeric_limits<double>::infinity()}) {
    GatewayConfig limits;
    limits.torque_limit_Nm[2] = limit;
    EXPECT_THROW(GatewayCore{limits}, std::invalid_argument) << limit;
    limits.joint_count = 1;  // joint 2 is not on the rig's bus: ignored
    EXPECT_NO_THROW(GatewayCore{limits}) << limit;
  }
}

}  // namespace
}  // namespace exo::gateway
