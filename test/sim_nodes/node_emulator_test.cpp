// The node emulation without a bus: which frames go out when, and the lock-step handshake.
#include "nodes/node_emulator.hpp"

#include <gtest/gtest.h>

#include <variant>
#include <vector>

#include "can/frame_decoder.hpp"
#include "nodes/one_dof_node_plant.hpp"

namespace exo::sim {
namespace {

using can::NodeStatus;
using Outcome = NodeEmulator::Outcome;

std::vector<can::DecodedFrame> drain(NodeEmulator& emulator) {
  std::vector<can::DecodedFrame> frames;
  can_frame frame{};
  while (emulator.take_frame(frame)) {
    can::DecodedFrame decoded;
    EXPECT_EQ(can::decode(frame, decoded), can::Rejection::kNone);
    frames.push_back(decoded);
  }
  return frames;
}

std::vector<can::JointFeedback> feedback_of(const std::vector<can::DecodedFrame>& frames) {
  std::vector<can::JointFeedback> feedback;
  for (const auto& f : frames) {
    if (f.type == can::FrameType::kJointFeedback) {
      feedback.push_back(std::get<can::JointFeedback>(f.payload));
    }
  }
  return feedback;
}

std::size_t count_type(const std::vector<can::DecodedFrame>& frames, can::FrameType type) {
  std::size_t n = 0;
  for (const auto& f : frames) n += f.type == type;
  return n;
}

// The left leg's frame (joint 0: the rig's only joint; hip slot).
can_frame command_frame(double torque, bool enable, std::uint8_t counter) {
  can::LegTorqueCommand command;
  command.leg = 0;
  command.torque_Nm[0] = torque;
  command.enable[0] = enable;
  command.counter = counter;
  can_frame frame{};
  EXPECT_EQ(can::encode(command, frame), can::EncodeStatus::kOk);
  return frame;
}

// Both legs' frames of a four-joint command (joint j: torque base + j, all enabled).
std::array<can_frame, can::kLegCount> command_frames(double base, std::uint8_t counter) {
  can::JointTorqueCommand command;
  for (std::size_t j = 0; j < can::kJointCount; ++j) {
    command.torque_Nm[j] = base + static_cast<double>(j);
    command.enable[j] = true;
  }
  command.counter = counter;
  std::array<can_frame, can::kLegCount> frames{};
  EXPECT_EQ(can::encode(command, frames), can::EncodeStatus::kOk);
  return frames;
}

// A four-joint plant that records the torques it is stepped with (HUALEX's joint layout).
class FourJointPlant : public NodePlant {
 public:
  int joint_count() const override { return 4; }
  double time_s() const override { return time_s_; }
  void step(const std::array<double, kMaxNodeJoints>& torque_nm, double dt_s) override {
    last_torque = torque_nm;
    time_s_ += dt_s;
    ++steps;
  }
  NodeSensorReadings sense() const override { return {}; }
  NodeTruth truth() const override { return {}; }
  bool diverged() const override { return false; }
  std::array<double, kMaxNodeJoints> last_torque{};
  std::uint64_t steps = 0;

 private:
  double time_s_ = 0.0;
};

struct Fixture : ::testing::Test {
  OneDofNodePlant plant{OneDofNodePlantConfig{}};
  NodeEmulatorConfig config;
};

TEST_F(Fixture, LockstepBootsThenStepsExactlyOncePerCommand) {
  config.timing = NodeTiming::kLockstep;
  NodeEmulator emulator(plant, config);
  ASSERT_EQ(emulator.start(), Outcome::kBootFrames);
  auto frames = drain(emulator);
  auto feedback = feedback_of(frames);
  ASSERT_EQ(feedback.size(), 1U) << "the rig has node 0 only";
  EXPECT_EQ(feedback[0].status, NodeStatus::kBooting);
  EXPECT_EQ(count_type(frames, can::FrameType::kPlantarPressure), 2U);
  EXPECT_EQ(count_type(frames, can::FrameType::kImuAcceleration), 1U);
  EXPECT_EQ(count_type(frames, can::FrameType::kImuAngularRate), 1U);
  EXPECT_EQ(count_type(frames, can::FrameType::kNodeHeartbeat), 1U);
  const std::uint8_t first_counter = feedback[0].counter;

  // No command: nothing until the re-send is due, then sample 0 again with the next counter.
  EXPECT_EQ(emulator.lockstep_poll(false), Outcome::kNothing);
  EXPECT_TRUE(drain(emulator).empty());
  EXPECT_EQ(emulator.lockstep_poll(true), Outcome::kBootFrames);
  feedback = feedback_of(drain(emulator));
  ASSERT_EQ(feedback.size(), 1U);
  EXPECT_EQ(feedback[0].status, NodeStatus::kBooting);
  EXPECT_EQ(feedback[0].counter, (first_counter + 1) & 0x0F);
  EXPECT_EQ(plant.steps(), 0U) << "the plant waits for the first command";

  // The first command is applied to sample 0.
  emulator.on_frame(command_frame(2.5, true, 0));
  EXPECT_EQ(emulator.lockstep_poll(false), Outcome::kStepped);
  EXPECT_EQ(emulator.sample_index(), 1U);
  EXPECT_EQ(plant.steps(), 1U);
  EXPECT_DOUBLE_EQ(emulator.applied_torque()[0], 2.5);
  feedback = feedback_of(drain(emulator));
  ASSERT_EQ(feedback.size(), 1U);
  EXPECT_EQ(feedback[0].status, NodeStatus::kActive);

  // Then it waits: no re-sends after the start, however long.
  EXPECT_EQ(emulator.lockstep_poll(true), Outcome::kNothing);
  EXPECT_EQ(plant.steps(), 1U);

  // An invalid command is ignored and counted; a repeated counter too.
  can_frame corrupt = command_frame(1.0, true, 1);
  corrupt.data[3] ^= 0x01;
  emulator.on_frame(corrupt);
  EXPECT_EQ(emulator.lockstep_poll(false), Outcome::kNothing);
  EXPECT_EQ(emulator.statistics().commands_rejected_total, 1U);
  EXPECT_EQ(emulator.statistics().commands_rejected[static_cast<int>(can::Rejection::kBadCrc)], 1U);
  // Valid commands that do not answer sample 1 — the old answer again, one from the future — are
  // counted and ignored, and do not stop the answer to sample 1 from being used after them.
  emulator.on_frame(command_frame(1.0, true, 0));
  emulator.on_frame(command_frame(1.0, true, 2));
  EXPECT_EQ(emulator.lockstep_poll(false), Outcome::kNothing);
  EXPECT_EQ(emulator.statistics().commands_not_current, 2U);
  EXPECT_EQ(plant.steps(), 1U);

  // A disabled joint holds zero torque whatever the torque field says.
  emulator.on_frame(command_frame(7.0, false, 1));
  EXPECT_EQ(emulator.lockstep_poll(false), Outcome::kStepped);
  EXPECT_EQ(emulator.applied_torque()[0], 0.0);
  EXPECT_EQ(feedback_of(drain(emulator))[0].status, NodeStatus::kDisabled);
  EXPECT_EQ(emulator.statistics().commands_applied, 2U);
  EXPECT_EQ(emulator.statistics().steps, 2U);
}

TEST_F(Fixture, LockstepIsDeterministicWhateverTheBootResends) {
  auto run = [this](int resends) {
    OneDofNodePlant own_plant{OneDofNodePlantConfig{}};
    NodeEmulatorConfig lockstep = config;
    lockstep.timing = NodeTiming::kLockstep;
    NodeEmulator emulator(own_plant, lockstep);
    emulator.start();
    for (int i = 0; i < resends; ++i) emulator.lockstep_poll(true);
    drain(emulator);
    std::vector<std::uint32_t> ticks;
    std::vector<std::size_t> slow;
    for (int k = 0; k < 40; ++k) {
      emulator.on_frame(command_frame(0.05 * k, true, static_cast<std::uint8_t>(k)));
      EXPECT_EQ(emulator.lockstep_poll(false), Outcome::kStepped);
      const auto frames = drain(emulator);
      ticks.push_back(feedback_of(frames).at(0).encoder_ticks);
      slow.push_back(count_type(frames, can::FrameType::kPlantarPressure));
    }
    return std::make_pair(ticks, slow);
  };
  const auto a = run(0), b = run(7);
  EXPECT_EQ(a.first, b.first);
  EXPECT_EQ(a.second, b.second) << "plantar every 10th sample, by sample not by emission";
  EXPECT_EQ(a.second[9], 2U);   // sample 10
  EXPECT_EQ(a.second[10], 0U);  // sample 11
}

// A four-joint plant whose encoders read fixed ticks at a given resolution.
class FixedTicksPlant final : public NodePlant {
 public:
  FixedTicksPlant(int bits, std::array<int32_t, kMaxNodeJoints> ticks)
      : bits_(bits), ticks_(ticks) {}
  int joint_count() const override { return 4; }
  double time_s() const override { return 0.0; }
  void step(const std::array<double, kMaxNodeJoints>&, double) override {}
  NodeSensorReadings sense() const override {
    NodeSensorReadings r;
    r.encoder_bits = bits_;
    r.encoder_ticks = ticks_;
    return r;
  }
  NodeTruth truth() const override { return {}; }
  bool diverged() const override { return false; }

 private:
  int bits_;
  std::array<int32_t, kMaxNodeJoints> ticks_;
};

// The feedback frame carries 19-bit ticks whatever the encoder resolves: a 19-bit reading as it
// is, a 17-bit one x 4, and a reading no encoder of that resolution gives is not sent (counted).
TEST(NodeEmulatorFourJoints, FeedbackCarriesNineteenBitTicksWhateverTheEncoder) {
  auto first_feedback = [](NodePlant& plant) {
    NodeEmulator emulator(plant, NodeEmulatorConfig{});
    emulator.start();
    std::vector<std::uint32_t> ticks;
    for (const auto& f : feedback_of(drain(emulator))) ticks.push_back(f.encoder_ticks);
    return std::make_pair(ticks, emulator.statistics().encode_failures);
  };
  FixedTicksPlant fine(19, {0, 1, 262144, 524287});
  EXPECT_EQ(first_feedback(fine).first, (std::vector<std::uint32_t>{0, 1, 262144, 524287}));
  FixedTicksPlant rig_like(17, {0, 1, 65536, 131071});
  EXPECT_EQ(first_feedback(rig_like).first, (std::vector<std::uint32_t>{0, 4, 262144, 524284}));
  FixedTicksPlant beyond(17, {5, 131072, -1, 7});
  const auto sent = first_feedback(beyond);
  EXPECT_EQ(sent.first, (std::vector<std::uint32_t>{20, 28}));
  EXPECT_EQ(sent.second, 2U);
  FixedTicksPlant too_fine(20, {0, 0, 0, 0});
  EXPECT_EQ(first_feedback(too_fine).second, 4U);
}

// Plantar frames at 100 Hz, the IMU's two at 50 Hz (the CAN budget, test/can/dbc_test.cpp).
TEST_F(Fixture, PlantarEveryTenthSampleImuEveryTwentieth) {
  config.timing = NodeTiming::kLockstep;
  NodeEmulator emulator(plant, config);
  emulator.start();
  drain(emulator);
  std::size_t plantar = 0, acceleration = 0, rate = 0;
  for (int k = 0; k < 100; ++k) {
    emulator.on_frame(command_frame(0.0, true, static_cast<std::uint8_t>(k)));
    ASSERT_EQ(emulator.lockstep_poll(false), Outcome::kStepped);
    const auto frames = drain(emulator);
    const std::uint64_t sample = emulator.sample_index();
    const std::size_t imu = count_type(frames, can::FrameType::kImuAcceleration);
    EXPECT_EQ(imu, sample % 20 == 0 ? 1U : 0U) << sample;
    EXPECT_EQ(count_type(frames, can::FrameType::kPlantarPressure), sample % 10 == 0 ? 2U : 0U)
        << sample;
    plantar += count_type(frames, can::FrameType::kPlantarPressure);
    acceleration += imu;
    rate += count_type(frames, can::FrameType::kImuAngularRate);
  }
  EXPECT_EQ(plantar, 20U);
  EXPECT_EQ(acceleration, 5U);
  EXPECT_EQ(rate, 5U);
}

TEST_F(Fixture, RealtimeHoldsTheNewestCommandThenTimesOutToZeroTorque) {
  config.timing = NodeTiming::kRealtime;
  config.command_timeout_ticks = 20;
  NodeEmulator emulator(plant, config);
  emulator.start();
  EXPECT_EQ(emulator.realtime_tick(), Outcome::kBootFrames) << "booting until a command";
  emulator.on_frame(command_frame(1.0, true, 0));
  emulator.on_frame(command_frame(3.0, true, 1));  // the newest wins
  EXPECT_EQ(emulator.realtime_tick(), Outcome::kStepped);
  EXPECT_DOUBLE_EQ(emulator.applied_torque()[0], 3.0);
  EXPECT_EQ(emulator.statistics().commands_superseded, 1U);
  int held = 0;
  while (emulator.joint_status(0) == NodeStatus::kActive && held < 100) {
    emulator.realtime_tick();
    if (emulator.joint_status(0) == NodeStatus::kActive) {
      EXPECT_DOUBLE_EQ(emulator.applied_torque()[0], 3.0);
      ++held;
    }
  }
  EXPECT_EQ(held, 19) << "held for the 20 ms watchdog (the fresh tick plus 19)";
  EXPECT_EQ(emulator.joint_status(0), NodeStatus::kCommandTimeout);
  EXPECT_EQ(emulator.applied_torque()[0], 0.0);
  emulator.realtime_tick();
  EXPECT_EQ(emulator.statistics().command_timeouts, 1U) << "one episode";
  EXPECT_EQ(emulator.statistics().timeout_ticks, 2U);
  drain(emulator);
  emulator.on_frame(command_frame(-2.0, true, 2));
  emulator.realtime_tick();
  EXPECT_EQ(emulator.joint_status(0), NodeStatus::kActive);
  EXPECT_DOUBLE_EQ(emulator.applied_torque()[0], -2.0);
}

// HUALEX: one frame per leg; lock-step steps only when both legs' answers to the current sample
// are in, and a replay of an older command (8-bit counter) is never taken for the current one.
TEST(NodeEmulatorFourJoints, LockstepWaitsForBothLegsAndIgnoresReplays) {
  FourJointPlant plant;
  NodeEmulatorConfig config;
  config.timing = NodeTiming::kLockstep;
  NodeEmulator emulator(plant, config);
  emulator.start();
  std::vector<std::array<can_frame, can::kLegCount>> sent;
  for (std::uint64_t k = 0; k < 300; ++k) {
    const auto frames = command_frames(10.0 * static_cast<double>(k % 7), can::command_counter(k));
    sent.push_back(frames);
    // Replays of what was sent 8 and 16 samples back (the 4-bit counter's blind spots) and
    // 40 back arrive before the answer: counted, never applied.
    for (const std::uint64_t back : {8U, 16U, 40U}) {
      if (k >= back) {
        for (const can_frame& old : sent[k - back]) emulator.on_frame(old);
        EXPECT_EQ(emulator.lockstep_poll(false), Outcome::kNothing) << k;
      }
    }
    emulator.on_frame(frames[0]);
    EXPECT_EQ(emulator.lockstep_poll(false), Outcome::kNothing)
        << "the right leg's frame is missing";
    emulator.on_frame(frames[1]);
    ASSERT_EQ(emulator.lockstep_poll(false), Outcome::kStepped) << k;
    for (std::size_t j = 0; j < can::kJointCount; ++j) {
      EXPECT_DOUBLE_EQ(plant.last_torque[j],
                       10.0 * static_cast<double>(k % 7) + static_cast<double>(j));
    }
    drain(emulator);
  }
  EXPECT_EQ(emulator.statistics().steps, 300U);
  EXPECT_EQ(emulator.statistics().commands_applied, 600U) << "two frames per step";
  const std::uint64_t replays = 2 * ((300 - 8) + (300 - 16) + (300 - 40));
  EXPECT_EQ(emulator.statistics().commands_not_current, replays);
}

// Real time: each leg's stream has its own 8-bit rolling counter; a replay of a command sent
// before the newest accepted one is stale however many cycles went without a command in between
// (the case a 4-bit counter got wrong), and each leg's watchdog zeroes only its own joints.
TEST(NodeEmulatorFourJoints, RealtimeRejectsReplaysAndWatchesEachLeg) {
  FourJointPlant plant;
  NodeEmulatorConfig config;
  config.timing = NodeTiming::kRealtime;
  config.command_timeout_ticks = 20;
  NodeEmulator emulator(plant, config);
  emulator.start();
  std::vector<std::array<can_frame, can::kLegCount>> sent;
  std::uint64_t sample = 0, replays = 0;
  for (int i = 0; i < 200; ++i) {
    sample += 1 + static_cast<std::uint64_t>(i % 3);  // cycles without a command: counter skips
    const auto frames = command_frames(static_cast<double>(i % 5), can::command_counter(sample));
    sent.push_back(frames);
    for (const can_frame& f : frames) emulator.on_frame(f);
    if (sent.size() > 8) {
      for (const can_frame& old : sent[sent.size() - 9]) {
        emulator.on_frame(old);  // 8 commands back: 8 .. 24 samples
        ++replays;
      }
    }
    ASSERT_EQ(emulator.realtime_tick(), Outcome::kStepped);
    for (std::size_t j = 0; j < can::kJointCount; ++j) {
      EXPECT_DOUBLE_EQ(plant.last_torque[j], static_cast<double>(i % 5) + static_cast<double>(j))
          << i;
    }
  }
  const auto& stats = emulator.statistics();
  EXPECT_EQ(stats.commands_rejected[static_cast<std::size_t>(can::Rejection::kStaleCounter)],
            replays);
  EXPECT_EQ(stats.commands_rejected_total, replays);
  EXPECT_EQ(stats.commands_applied, 400U);

  // Only the left leg's frames keep coming: the right leg times out alone.
  for (int i = 0; i < 25; ++i) {
    sample += 1;
    emulator.on_frame(command_frames(1.0, can::command_counter(sample))[0]);
    emulator.realtime_tick();
  }
  EXPECT_EQ(emulator.joint_status(0), NodeStatus::kActive);
  EXPECT_EQ(emulator.joint_status(1), NodeStatus::kActive);
  EXPECT_EQ(emulator.joint_status(2), NodeStatus::kCommandTimeout);
  EXPECT_EQ(emulator.joint_status(3), NodeStatus::kCommandTimeout);
  EXPECT_DOUBLE_EQ(plant.last_torque[1], 2.0);
  EXPECT_EQ(plant.last_torque[2], 0.0);
  EXPECT_EQ(plant.last_torque[3], 0.0);
  EXPECT_EQ(emulator.statistics().command_timeouts, 1U);
}

TEST(NodeTiming, ParsesModes) {
  EXPECT_EQ(parse_node_timing("lockstep"), NodeTiming::kLockstep);
  EXPECT_EQ(parse_node_timing("realtime"), NodeTiming::kRealtime);
  EXPECT_THROW(parse_node_timing("fast"), std::invalid_argument);
}

}  // namespace
}  // namespace exo::sim
