// Codec, CRC, rolling counter and rejection tests of the HUALEX CAN protocol.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <variant>
#include <vector>

#include "can/bit_field.hpp"
#include "can/crc8.hpp"
#include "can/frame_decoder.hpp"
#include "can/protocol.hpp"
#include "can/rolling_counter.hpp"
#include "support/allocation_counter.hpp"

namespace exo::can {
namespace {

template <typename Message>
can_frame encoded(const Message& message) {
  can_frame frame{};
  EXPECT_EQ(encode(message, frame), EncodeStatus::kOk);
  return frame;
}

template <typename Message>
Message decoded(const can_frame& frame) {
  DecodedFrame out;
  const Rejection rejection = decode(frame, out);
  EXPECT_EQ(rejection, Rejection::kNone) << to_string(rejection);
  return std::get<Message>(out.payload);
}

// Rewrites bits of an encoded frame and recomputes its CRC: a well-formed frame with bad content.
can_frame with_bits(can_frame frame, unsigned start, unsigned length, std::uint64_t value) {
  std::uint64_t word = load_word(frame);
  insert_bits(word, start, length, value);
  store_word(frame, word);
  seal_frame(frame);
  return frame;
}

TEST(Crc8, MatchesTheSaeJ1850CheckValue) {
  const char* check = "123456789";
  EXPECT_EQ(crc8(reinterpret_cast<const std::uint8_t*>(check), 9), 0x4B);
  // Incremental use gives the same result as one call.
  std::uint8_t state = crc8_update(kCrc8Initial, reinterpret_cast<const std::uint8_t*>(check), 4);
  state = crc8_update(state, reinterpret_cast<const std::uint8_t*>(check) + 4, 5);
  EXPECT_EQ(crc8_finish(state), 0x4B);
}

TEST(Protocol, FrameTableIsSortedByIdAndUnique) {
  for (std::size_t i = 1; i < kFrameTable.size(); ++i) {
    EXPECT_LT(kFrameTable[i - 1].id, kFrameTable[i].id);
  }
  // The two command frames have the highest priority ids.
  EXPECT_EQ(kFrameTable[0].id, joint_torque_command_id(0));
  EXPECT_EQ(kFrameTable[1].id, joint_torque_command_id(1));
  EXPECT_EQ(kFrameTable[2].type, FrameType::kJointFeedback);
  EXPECT_EQ(frame_index(0x7FF), -1);
}

// Both legs' frames of one command, decoded back into a four-joint command.
JointTorqueCommand round_trip(const JointTorqueCommand& command) {
  std::array<can_frame, kLegCount> frames{};
  EXPECT_EQ(encode(command, frames), EncodeStatus::kOk);
  JointTorqueCommand back;
  for (std::size_t leg = 0; leg < kLegCount; ++leg) {
    EXPECT_EQ(frames[leg].can_id, joint_torque_command_id(leg));
    EXPECT_EQ(frames[leg].len, kJointTorqueCommandDlc);
    const auto half = decoded<LegTorqueCommand>(frames[leg]);
    EXPECT_EQ(half.leg, leg);
    for (std::size_t slot = 0; slot < kJointsPerLeg; ++slot) {
      back.torque_Nm[kJointsPerLeg * leg + slot] = half.torque_Nm[slot];
      back.enable[kJointsPerLeg * leg + slot] = half.enable[slot];
    }
    if (leg == 0) back.counter = half.counter;
    EXPECT_EQ(half.counter, back.counter) << "both legs' frames carry the same counter";
  }
  return back;
}

TEST(Protocol, TorqueCommandRoundTripsAtTheLimits) {
  JointTorqueCommand command;
  command.torque_Nm = {-kMaxTorque_Nm, kMaxTorque_Nm, 0.0, -kTorqueScale_Nm};
  command.enable = {true, false, true, false};
  command.counter = 255;
  const auto back = round_trip(command);
  // A disabled joint's field carries "disabled" (raw -32768), not its torque: it decodes as 0.
  for (std::size_t joint = 0; joint < kJointCount; ++joint) {
    EXPECT_NEAR(back.torque_Nm[joint], command.enable[joint] ? command.torque_Nm[joint] : 0.0, 1e-9)
        << joint;
    EXPECT_EQ(back.enable[joint], command.enable[joint]) << joint;
  }
  EXPECT_EQ(back.counter, 255);

  command.torque_Nm = {kMaxTorque_Nm, -kMaxTorque_Nm, kTorqueScale_Nm, 0.0};
  command.enable = {false, true, false, true};
  command.counter = 0;
  const auto swapped = round_trip(command);
  EXPECT_EQ(swapped.torque_Nm[0], 0.0);
  EXPECT_NEAR(swapped.torque_Nm[1], -kMaxTorque_Nm, 1e-9);
  EXPECT_EQ(swapped.torque_Nm[2], 0.0);
  EXPECT_EQ(swapped.torque_Nm[3], 0.0);
  EXPECT_EQ(swapped.enable, command.enable);
  EXPECT_EQ(swapped.counter, 0);
}

// The range covers HUALEX's hydraulic actuators (243 N m peak, common/hualex) with margin.
TEST(Protocol, TorqueRangeCoversTheHydraulicActuatorsPeak) {
  EXPECT_GE(kMaxTorque_Nm, 1.2 * 243.0);
  EXPECT_LE(kMaxTorqueRaw, 32767);
  EXPECT_DOUBLE_EQ(kMaxTorqueRaw * kTorqueScale_Nm, kMaxTorque_Nm);
}

TEST(Protocol, CommandCounterIsTheLow8BitsOfTheSampleIndex) {
  EXPECT_EQ(command_counter(0), 0);
  EXPECT_EQ(command_counter(255), 255);
  EXPECT_EQ(command_counter(256), 0);
  EXPECT_EQ(command_counter(0x1234), 0x34);
  EXPECT_TRUE(command_answers(0x34, 0x1234));
  // A 4-bit counter could not tell these apart; the 8-bit one can.
  EXPECT_FALSE(command_answers(command_counter(0x1234 - 16), 0x1234));
  EXPECT_FALSE(command_answers(command_counter(0x1234 - 8), 0x1234));
  JointTorqueCommand command;
  command.counter = 0xA7;
  EXPECT_EQ(round_trip(command).counter, 0xA7);
}

TEST(Protocol, TorqueIsRoundedToTheNearestStep) {
  std::int16_t raw = 0;
  ASSERT_TRUE(torque_to_raw(12.344, raw));
  EXPECT_EQ(raw, 1234);  // 12.344 / 0.01 = 1234.4
  ASSERT_TRUE(torque_to_raw(-12.346, raw));
  EXPECT_EQ(raw, -1235);
  ASSERT_TRUE(torque_to_raw(243.0, raw));
  EXPECT_EQ(raw, 24300);
  for (double torque = -299.99; torque < 300.0; torque += 17.3) {
    JointTorqueCommand command;
    command.torque_Nm = {torque, -torque, torque / 2, 0.0};
    command.enable = {true, true, true, true};
    const auto back = round_trip(command);
    for (std::size_t joint = 0; joint < kJointCount; ++joint) {
      EXPECT_LE(std::fabs(back.torque_Nm[joint] - command.torque_Nm[joint]),
                kTorqueScale_Nm / 2 + 1e-12);
    }
  }
}

TEST(Protocol, OutOfRangeValuesAreNotEncoded) {
  can_frame frame{};
  std::array<can_frame, kLegCount> frames{};
  JointTorqueCommand command;
  command.torque_Nm[2] = 300.01;
  EXPECT_EQ(encode(command, frames), EncodeStatus::kOutOfRange);
  command.torque_Nm[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(encode(command, frames), EncodeStatus::kOutOfRange);
  LegTorqueCommand leg;
  leg.leg = 2;  // there are two legs
  EXPECT_EQ(encode(leg, frame), EncodeStatus::kOutOfRange);
  leg.leg = 1;
  leg.torque_Nm[1] = -300.01;
  EXPECT_EQ(encode(leg, frame), EncodeStatus::kOutOfRange);

  JointFeedback feedback;
  feedback.encoder_ticks = kMaxEncoderTicks + 1;
  EXPECT_EQ(encode(feedback, frame), EncodeStatus::kOutOfRange);
  feedback.encoder_ticks = 0;
  feedback.node = 4;
  EXPECT_EQ(encode(feedback, frame), EncodeStatus::kOutOfRange);

  PlantarPressure pressure;
  pressure.toe_counts = kMaxPlantarCounts + 1;
  EXPECT_EQ(encode(pressure, frame), EncodeStatus::kOutOfRange);

  ImuAcceleration acceleration;
  acceleration.acceleration_mps2[1] = -160.01;
  EXPECT_EQ(encode(acceleration, frame), EncodeStatus::kOutOfRange);
  ImuAngularRate angular_rate;
  angular_rate.angular_rate_radps[0] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(encode(angular_rate, frame), EncodeStatus::kOutOfRange);

  NodeHeartbeat heartbeat;
  heartbeat.supply_voltage_V = 51.2;
  EXPECT_EQ(encode(heartbeat, frame), EncodeStatus::kOutOfRange);
  heartbeat.supply_voltage_V = -0.1;
  EXPECT_EQ(encode(heartbeat, frame), EncodeStatus::kOutOfRange);
  heartbeat.supply_voltage_V = 24.0;
  heartbeat.temperature_degC = -41;
  EXPECT_EQ(encode(heartbeat, frame), EncodeStatus::kOutOfRange);
}

TEST(Protocol, FeedbackRoundTripsForEveryNodeStatusAndTickExtreme) {
  for (std::uint8_t node = 0; node < kJointCount; ++node) {
    for (std::uint8_t status = 0; status <= kMaxNodeStatus; ++status) {
      for (const std::uint32_t ticks : {0U, 1U, 65536U, kMaxEncoderTicks}) {
        JointFeedback feedback;
        feedback.node = node;
        feedback.status = static_cast<NodeStatus>(status);
        feedback.encoder_ticks = ticks;
        feedback.counter = static_cast<std::uint8_t>((ticks + status) & 0x0F);
        const can_frame frame = encoded(feedback);
        EXPECT_EQ(frame.can_id, joint_feedback_id(node));
        EXPECT_EQ(frame.len, kJointFeedbackDlc);
        const auto back = decoded<JointFeedback>(frame);
        EXPECT_EQ(back.node, node);
        EXPECT_EQ(back.status, feedback.status);
        EXPECT_EQ(back.encoder_ticks, ticks);
        EXPECT_EQ(back.counter, feedback.counter);
      }
    }
  }
}

TEST(Protocol, PlantarPressureRoundTripsAtTheLimits) {
  for (std::uint8_t leg = 0; leg < kLegCount; ++leg) {
    PlantarPressure pressure{leg, 0, kMaxPlantarCounts, 9};
    can_frame frame = encoded(pressure);
    EXPECT_EQ(frame.can_id, plantar_pressure_id(leg));
    EXPECT_EQ(frame.len, kPlantarPressureDlc);
    auto back = decoded<PlantarPressure>(frame);
    EXPECT_EQ(back.leg, leg);
    EXPECT_EQ(back.heel_counts, 0);
    EXPECT_EQ(back.toe_counts, kMaxPlantarCounts);
    EXPECT_EQ(back.counter, 9);
    pressure = {leg, kMaxPlantarCounts, 1, 0};
    back = decoded<PlantarPressure>(encoded(pressure));
    EXPECT_EQ(back.heel_counts, kMaxPlantarCounts);
    EXPECT_EQ(back.toe_counts, 1);
  }
  EXPECT_EQ(plantar_pressure_node(0), 1U);  // left knee
  EXPECT_EQ(plantar_pressure_node(1), 3U);  // right knee
}

TEST(Protocol, ImuFramesRoundTripAtTheLimits) {
  ImuAcceleration acceleration{{-kMaxAcceleration_mps2, kMaxAcceleration_mps2, 9.81}, 3};
  const can_frame acceleration_frame = encoded(acceleration);
  EXPECT_EQ(acceleration_frame.can_id, kImuAccelerationId);
  const auto acceleration_back = decoded<ImuAcceleration>(acceleration_frame);
  for (std::size_t axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(acceleration_back.acceleration_mps2[axis], acceleration.acceleration_mps2[axis],
                kAccelerationScale_mps2 / 2);
  }
  EXPECT_EQ(acceleration_back.counter, 3);

  ImuAngularRate angular_rate{{kMaxAngularRate_radps, -kMaxAngularRate_radps, -0.001}, 3};
  const can_frame rate_frame = encoded(angular_rate);
  EXPECT_EQ(rate_frame.can_id, kImuAngularRateId);
  const auto rate_back = decoded<ImuAngularRate>(rate_frame);
  for (std::size_t axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(rate_back.angular_rate_radps[axis], angular_rate.angular_rate_radps[axis],
                kAngularRateScale_radps / 2);
  }
}

TEST(Protocol, HeartbeatRoundTripsAtTheLimits) {
  NodeHeartbeat heartbeat;
  heartbeat.node = 3;
  heartbeat.status = NodeStatus::kOverTemperature;
  heartbeat.fault_flags = 0xFF;
  heartbeat.temperature_degC = kMinTemperature_degC;
  heartbeat.supply_voltage_V = 51.0;
  heartbeat.counter = 15;
  const can_frame frame = encoded(heartbeat);
  EXPECT_EQ(frame.can_id, node_heartbeat_id(3));
  EXPECT_EQ(frame.len, kNodeHeartbeatDlc);
  auto back = decoded<NodeHeartbeat>(frame);
  EXPECT_EQ(back.node, 3);
  EXPECT_EQ(back.status, NodeStatus::kOverTemperature);
  EXPECT_EQ(back.fault_flags, 0xFF);
  EXPECT_EQ(back.temperature_degC, kMinTemperature_degC);
  EXPECT_NEAR(back.supply_voltage_V, 51.0, 1e-9);

  heartbeat.temperature_degC = kMaxTemperature_degC;
  heartbeat.supply_voltage_V = 0.0;
  heartbeat.fault_flags = 0;
  back = decoded<NodeHeartbeat>(encoded(heartbeat));
  EXPECT_EQ(back.temperature_degC, kMaxTemperature_degC);
  EXPECT_EQ(back.supply_voltage_V, 0.0);
}

TEST(Protocol, EverySingleBitErrorIsACrcRejection) {
  LegTorqueCommand command;
  command.leg = 1;
  command.torque_Nm = {10.0, -240.0};
  command.enable = {true, true};
  command.counter = 0x5A;
  const can_frame good = encoded(command);
  for (unsigned bit = 0; bit < 8U * kJointTorqueCommandDlc; ++bit) {
    can_frame corrupted = good;
    corrupted.data[bit / 8] ^= static_cast<std::uint8_t>(1U << (bit % 8));
    DecodedFrame out;
    EXPECT_EQ(decode(corrupted, out), Rejection::kBadCrc) << "bit " << bit;
  }
}

TEST(Protocol, AValidPayloadUnderAnotherNodesIdIsRejected) {
  JointFeedback feedback;
  feedback.node = 0;
  feedback.encoder_ticks = 1234;
  can_frame frame = encoded(feedback);
  frame.can_id = joint_feedback_id(1);  // same layout and DLC, wrong sender
  DecodedFrame out;
  EXPECT_EQ(decode(frame, out), Rejection::kBadCrc);
}

TEST(Protocol, MalformedFramesAreRejectedWithTheirReason) {
  JointFeedback feedback;
  feedback.encoder_ticks = 42;
  const can_frame good = encoded(feedback);
  DecodedFrame out;

  can_frame frame = good;
  frame.can_id = 0x7FF;
  EXPECT_EQ(decode(frame, out), Rejection::kUnknownId);
  // Bits above the 11-bit id without CAN_EFF_FLAG (found by fuzz_can_frame: 0x1822 decoded as
  // node 2's feedback 0x022).
  frame = good;
  frame.can_id |= 0x1800;
  EXPECT_EQ(decode(frame, out), Rejection::kUnknownId);
  frame = good;
  frame.can_id |= CAN_EFF_FLAG;
  EXPECT_EQ(decode(frame, out), Rejection::kUnsupportedFormat);
  frame = good;
  frame.can_id |= CAN_RTR_FLAG;
  EXPECT_EQ(decode(frame, out), Rejection::kUnsupportedFormat);
  // The 17-bit feedback frame of before 2026-12-24 (DLC 4) is no longer valid.
  frame = good;
  frame.len = 4;
  seal_frame(frame);
  EXPECT_EQ(decode(frame, out), Rejection::kWrongDlc);
  frame = good;
  frame.len = 9;
  EXPECT_EQ(decode(frame, out), Rejection::kWrongDlc);

  // Status 7 is not a NodeStatus.
  EXPECT_EQ(decode(with_bits(good, 12, 3, 7), out), Rejection::kOutOfRange);
  // Bits 34..39 are reserved; 15..33 are the 19-bit angle (all ones is a valid reading).
  for (unsigned bit = 34; bit < 40; ++bit) {
    EXPECT_EQ(decode(with_bits(good, bit, 1, 1), out), Rejection::kReservedBitsSet) << bit;
  }
  EXPECT_EQ(decode(with_bits(good, 15, 19, kMaxEncoderTicks), out), Rejection::kNone);
  EXPECT_EQ(std::get<JointFeedback>(out.payload).encoder_ticks, kMaxEncoderTicks);

  const can_frame command_frame = encoded(LegTorqueCommand{});
  EXPECT_EQ(decode(with_bits(command_frame, 16, 16, 30001), out), Rejection::kOutOfRange);
  EXPECT_EQ(decode(with_bits(command_frame, 32, 16, 0x8001), out),
            Rejection::kOutOfRange);                                                   // -32767
  EXPECT_EQ(decode(with_bits(command_frame, 32, 16, 0x8AD0), out), Rejection::kNone);  // -30000
  EXPECT_EQ(decode(with_bits(command_frame, 16, 16, 30000), out), Rejection::kNone);
  // -32768 is "disabled": that joint decodes disabled at 0 N m, the other one as sent.
  ASSERT_EQ(decode(with_bits(with_bits(command_frame, 32, 16, 0x8000), 16, 16, 1234), out),
            Rejection::kNone);
  const auto& half = std::get<LegTorqueCommand>(out.payload);
  EXPECT_EQ(half.enable, (std::array<bool, kJointsPerLeg>{true, false}));
  EXPECT_EQ(half.torque_Nm[1], 0.0);
  EXPECT_NEAR(half.torque_Nm[0], 12.34, 1e-9);
  // Neither the old single 8-byte command frame nor the per-leg DLC-7 frames of before 2026-12-24
  // (enable bits) are valid under 0x010 any more.
  for (const std::uint8_t len : {7, 8}) {
    can_frame long_command = command_frame;
    long_command.len = len;
    seal_frame(long_command);
    EXPECT_EQ(decode(long_command, out), Rejection::kWrongDlc) << int{len};
  }

  const can_frame imu_frame = encoded(ImuAcceleration{});
  EXPECT_EQ(decode(with_bits(imu_frame, 48, 16, 32001), out), Rejection::kOutOfRange);
  EXPECT_EQ(decode(with_bits(imu_frame, 12, 1, 1), out), Rejection::kReservedBitsSet);

  const can_frame plantar_frame = encoded(PlantarPressure{});
  EXPECT_EQ(decode(with_bits(plantar_frame, 15, 1, 1), out), Rejection::kReservedBitsSet);

  NodeHeartbeat heartbeat;
  heartbeat.supply_voltage_V = 24.0;
  const can_frame heartbeat_frame = encoded(heartbeat);
  EXPECT_EQ(decode(with_bits(heartbeat_frame, 24, 8, 0xD7), out), Rejection::kOutOfRange);  // -41
  EXPECT_EQ(decode(with_bits(heartbeat_frame, 15, 1, 1), out), Rejection::kReservedBitsSet);
}

TEST(RollingCounter, AcceptsCountsSkipsAndRejectsRepeatsAndStaleFrames) {
  RollingCounterTracker tracker;
  EXPECT_EQ(tracker.check(14).verdict, CounterVerdict::kAccepted);  // first frame: reference
  EXPECT_EQ(tracker.check(15).verdict, CounterVerdict::kAccepted);
  EXPECT_EQ(tracker.check(0).verdict, CounterVerdict::kAccepted);  // wraps
  EXPECT_EQ(tracker.check(0).verdict, CounterVerdict::kRepeated);
  const auto jump = tracker.check(3);
  EXPECT_EQ(jump.verdict, CounterVerdict::kAccepted);
  EXPECT_EQ(jump.skipped, 2);
  EXPECT_EQ(tracker.check(2).verdict, CounterVerdict::kStale);     // late, reordered
  EXPECT_EQ(tracker.check(11).verdict, CounterVerdict::kStale);    // delta 8 > max_delta 7
  EXPECT_EQ(tracker.check(4).verdict, CounterVerdict::kAccepted);  // the live sequence goes on

  const CounterStatistics& statistics = tracker.statistics();
  EXPECT_EQ(statistics.accepted, 5U);
  EXPECT_EQ(statistics.repeated, 1U);
  EXPECT_EQ(statistics.stale, 2U);
  EXPECT_EQ(statistics.skipped, 2U);
  EXPECT_EQ(statistics.resynchronizations, 0U);
}

TEST(RollingCounter, ResynchronizesOnTwoConsecutiveFramesOfANewSequence) {
  RollingCounterTracker tracker;
  tracker.check(3);
  EXPECT_EQ(tracker.check(12).verdict, CounterVerdict::kStale);  // sender restarted
  EXPECT_EQ(tracker.check(13).verdict, CounterVerdict::kAccepted);
  EXPECT_EQ(tracker.last_counter(), 13);
  EXPECT_EQ(tracker.statistics().resynchronizations, 1U);
  EXPECT_EQ(tracker.check(14).verdict, CounterVerdict::kAccepted);

  tracker.reset();
  EXPECT_FALSE(tracker.has_reference());
  EXPECT_EQ(tracker.check(7).verdict, CounterVerdict::kAccepted);  // any counter after reset
  EXPECT_THROW(RollingCounterTracker(0), std::invalid_argument);
  EXPECT_THROW(RollingCounterTracker(16), std::invalid_argument);
}

TEST(RollingCounter, An8BitCounterWrapsAt256) {
  RollingCounterTracker tracker(127, 256);
  EXPECT_EQ(tracker.modulus(), 256);
  EXPECT_EQ(tracker.check(254).verdict, CounterVerdict::kAccepted);
  EXPECT_EQ(tracker.check(255).verdict, CounterVerdict::kAccepted);
  EXPECT_EQ(tracker.check(0).verdict, CounterVerdict::kAccepted);  // wraps
  const auto jump = tracker.check(100);                            // delta 100: 99 skipped
  EXPECT_EQ(jump.verdict, CounterVerdict::kAccepted);
  EXPECT_EQ(jump.skipped, 99);
  EXPECT_EQ(tracker.check(100).verdict, CounterVerdict::kRepeated);
  EXPECT_EQ(tracker.check(84).verdict, CounterVerdict::kStale);      // 16 back: 4 bits saw 0
  EXPECT_EQ(tracker.check(92).verdict, CounterVerdict::kStale);      // 8 back
  EXPECT_EQ(tracker.check(228).verdict, CounterVerdict::kStale);     // delta 128 > 127
  EXPECT_EQ(tracker.check(227).verdict, CounterVerdict::kAccepted);  // delta 127
  EXPECT_THROW(RollingCounterTracker(0, 256), std::invalid_argument);
  EXPECT_NO_THROW(RollingCounterTracker(255, 256));
  EXPECT_THROW(RollingCounterTracker(7, 32), std::invalid_argument);
}

// The command streams (one per leg) use the 8-bit counter: a copy of a command up to 128 counter
// steps old is stale, whatever cycles went without a command in between. With 4 bits a copy 8
// frames back, after 8 skipped cycles (16 counter steps), looked new.
TEST(FrameDecoder, CommandStreamsHaveAn8BitCounterPerLeg) {
  FrameDecoder decoder;
  DecodedFrame out;
  JointTorqueCommand command;
  std::array<can_frame, kLegCount> frames{};
  std::vector<std::array<can_frame, kLegCount>> sent;
  std::uint64_t sample = 0;
  std::size_t replays = 0;
  for (int i = 0; i < 300; ++i) {
    sample += 1 + static_cast<std::uint64_t>(i % 3 == 0 ? 1 : 0);  // every third cycle: a skip
    command.counter = command_counter(sample);
    ASSERT_EQ(encode(command, frames), EncodeStatus::kOk);
    sent.push_back(frames);
    for (std::size_t leg = 0; leg < kLegCount; ++leg) {
      ASSERT_EQ(decoder.decode(frames[leg], out), Rejection::kNone) << i;
      EXPECT_EQ(out.source, leg);
      EXPECT_EQ(out.counter, command_counter(sample));
    }
    if (sent.size() > 8) {
      for (const can_frame& old : sent[sent.size() - 9]) {
        EXPECT_EQ(decoder.decode(old, out), Rejection::kStaleCounter) << i;
        ++replays;
      }
    }
  }
  EXPECT_EQ(decoder.rejected(Rejection::kStaleCounter), replays);
  const auto left = static_cast<std::size_t>(frame_index(joint_torque_command_id(0)));
  EXPECT_EQ(decoder.counter_tracker(left).modulus(), 256);
  EXPECT_EQ(decoder.counter_tracker(left).statistics().resynchronizations, 0U);
  const auto feedback = static_cast<std::size_t>(frame_index(joint_feedback_id(0)));
  EXPECT_EQ(decoder.counter_tracker(feedback).modulus(), 16);
}

TEST(FrameDecoder, TracksCountersPerStreamAndCountsRejectionsByReason) {
  FrameDecoder decoder;
  DecodedFrame out;
  JointFeedback feedback;
  for (std::uint8_t counter = 0; counter < 3; ++counter) {
    for (std::uint8_t node = 0; node < kJointCount; ++node) {
      feedback.node = node;
      feedback.counter = counter;
      ASSERT_EQ(decoder.decode(encoded(feedback), out), Rejection::kNone);
      EXPECT_EQ(out.type, FrameType::kJointFeedback);
      EXPECT_EQ(out.source, node);
    }
  }
  feedback.node = 2;
  feedback.counter = 2;  // node 2 repeats its last frame
  EXPECT_EQ(decoder.decode(encoded(feedback), out), Rejection::kRepeatedCounter);
  feedback.counter = 1;
  EXPECT_EQ(decoder.decode(encoded(feedback), out), Rejection::kStaleCounter);
  feedback.node = 1;
  feedback.counter = 6;  // node 1 lost 3 frames
  ASSERT_EQ(decoder.decode(encoded(feedback), out), Rejection::kNone);
  EXPECT_EQ(out.skipped, 3);

  can_frame corrupt = encoded(feedback);
  corrupt.data[2] ^= 0x10;
  EXPECT_EQ(decoder.decode(corrupt, out), Rejection::kBadCrc);
  corrupt.can_id = 0x555;
  EXPECT_EQ(decoder.decode(corrupt, out), Rejection::kUnknownId);

  EXPECT_EQ(decoder.accepted(), 13U);
  EXPECT_EQ(decoder.rejected(Rejection::kRepeatedCounter), 1U);
  EXPECT_EQ(decoder.rejected(Rejection::kStaleCounter), 1U);
  EXPECT_EQ(decoder.rejected(Rejection::kBadCrc), 1U);
  EXPECT_EQ(decoder.rejected(Rejection::kUnknownId), 1U);
  EXPECT_EQ(decoder.rejected_total(), 4U);
  const std::size_t node1_stream = static_cast<std::size_t>(frame_index(joint_feedback_id(1)));
  EXPECT_EQ(decoder.counter_tracker(node1_stream).statistics().skipped, 3U);

  decoder.reset_stream(joint_feedback_id(2));
  feedback.node = 2;
  feedback.counter = 1;  // stale before the reset, a first frame after it
  EXPECT_EQ(decoder.decode(encoded(feedback), out), Rejection::kNone);
}

TEST(FrameDecoder, EncodeAndDecodeAllocateNothing) {
  FrameDecoder decoder;
  DecodedFrame out;
  can_frame frame{};
  JointTorqueCommand command;
  std::array<can_frame, kLegCount> command_frames{};
  JointFeedback feedback;
  NodeHeartbeat heartbeat;
  const exo::test::AllocationCounter allocations;  // operator new and malloc, this thread
  for (std::uint8_t step = 0; step < 100; ++step) {
    feedback.counter = heartbeat.counter = step & 0x0F;
    command.counter = step;
    command.torque_Nm[0] = step * 0.5;
    ASSERT_EQ(encode(command, command_frames), EncodeStatus::kOk);
    for (const can_frame& leg : command_frames) {
      ASSERT_EQ(decoder.decode(leg, out), Rejection::kNone);
    }
    feedback.encoder_ticks = step * 1000U;
    ASSERT_EQ(encode(feedback, frame), EncodeStatus::kOk);
    ASSERT_EQ(decoder.decode(frame, out), Rejection::kNone);
    ASSERT_EQ(encode(heartbeat, frame), EncodeStatus::kOk);
    ASSERT_EQ(decoder.decode(frame, out), Rejection::kNone);
  }
  EXPECT_EQ(allocations.count(), 0);
}

}  // namespace
}  // namespace exo::can
