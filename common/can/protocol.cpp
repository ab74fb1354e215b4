#include "can/protocol.hpp"

#include <cmath>
#include <cstring>

#include "can/bit_field.hpp"
#include "can/crc8.hpp"

namespace exo::can {
namespace {

// Frame header: CRC in byte 0, counter from bit 8 (4 bits; 8 in the commands, see protocol.hpp).
constexpr unsigned kCounterStartBit = 8;

void start_frame(can_frame& out, canid_t id, std::uint8_t dlc) noexcept {
  std::memset(&out, 0, sizeof(out));
  out.can_id = id;
  out.len = dlc;
}

void finish_frame(can_frame& out, std::uint64_t word, std::uint8_t counter,
                  unsigned counter_bits = 4) noexcept {
  insert_bits(word, kCounterStartBit, counter_bits, counter);
  store_word(out, word);
  seal_frame(out);
}

// Rounds value/scale to the nearest integer when |value| <= max_value (NaN fails the test).
bool scale_to_raw(double value, double scale, double max_value, std::int32_t& raw) noexcept {
  if (!(std::fabs(value) <= max_value)) {
    return false;
  }
  raw = static_cast<std::int32_t>(std::lround(value / scale));
  return true;
}

}  // namespace

bool torque_to_raw(double torque_Nm, std::int16_t& raw) noexcept {
  std::int32_t wide = 0;
  if (!scale_to_raw(torque_Nm, kTorqueScale_Nm, kMaxTorque_Nm, wide)) {
    return false;
  }
  raw = static_cast<std::int16_t>(wide);
  return true;
}

std::uint8_t frame_crc(const can_frame& frame) noexcept {
  const std::uint8_t id_bytes[2] = {static_cast<std::uint8_t>(frame.can_id & 0xFFU),
                                    static_cast<std::uint8_t>((frame.can_id >> 8) & 0x07U)};
  std::uint8_t state = crc8_update(kCrc8Initial, id_bytes, sizeof(id_bytes));
  const std::size_t length = frame.len > CAN_MAX_DLEN ? CAN_MAX_DLEN : frame.len;
  if (length > 1) {
    state = crc8_update(state, frame.data + 1, length - 1);
  }
  return crc8_finish(state);
}

void seal_frame(can_frame& frame) noexcept { frame.data[0] = frame_crc(frame); }

LegTorqueCommand leg_command(const JointTorqueCommand& command, std::size_t leg) noexcept {
  LegTorqueCommand out;
  out.leg = static_cast<std::uint8_t>(leg);
  out.counter = command.counter;
  for (std::size_t slot = 0; slot < kJointsPerLeg; ++slot) {
    out.torque_Nm[slot] = command.torque_Nm[kJointsPerLeg * leg + slot];
    out.enable[slot] = command.enable[kJointsPerLeg * leg + slot];
  }
  return out;
}

EncodeStatus encode(const LegTorqueCommand& command, can_frame& out) noexcept {
  if (command.leg >= kLegCount) {
    return EncodeStatus::kOutOfRange;
  }
  std::uint64_t word = 0;
  for (std::size_t slot = 0; slot < kJointsPerLeg; ++slot) {
    // The torque is checked even for a disabled joint: a NaN or out-of-range torque is a
    // sender's fault whatever the enable flag says.
    std::int16_t raw = 0;
    if (!torque_to_raw(command.torque_Nm[slot], raw)) {
      return EncodeStatus::kOutOfRange;
    }
    insert_signed(word, static_cast<unsigned>(16 + 16 * slot), 16,
                  command.enable[slot] ? raw : kTorqueDisabledRaw);
  }
  start_frame(out, joint_torque_command_id(command.leg), kJointTorqueCommandDlc);
  finish_frame(out, word, command.counter, kCommandCounterBits);
  return EncodeStatus::kOk;
}

EncodeStatus encode(const JointTorqueCommand& command,
                    std::array<can_frame, kLegCount>& out) noexcept {
  for (std::size_t leg = 0; leg < kLegCount; ++leg) {
    if (encode(leg_command(command, leg), out[leg]) != EncodeStatus::kOk) {
      return EncodeStatus::kOutOfRange;
    }
  }
  return EncodeStatus::kOk;
}

EncodeStatus encode(const JointFeedback& feedback, can_frame& out) noexcept {
  const auto status = static_cast<std::uint8_t>(feedback.status);
  if (feedback.node >= kJointCount || feedback.encoder_ticks > kMaxEncoderTicks ||
      status > kMaxNodeStatus) {
    return EncodeStatus::kOutOfRange;
  }
  std::uint64_t word = 0;
  insert_bits(word, 12, 3, status);
  insert_bits(word, 15, kEncoderTickBits, feedback.encoder_ticks);
  start_frame(out, joint_feedback_id(feedback.node), kJointFeedbackDlc);
  finish_frame(out, word, feedback.counter);
  return EncodeStatus::kOk;
}

EncodeStatus encode(const PlantarPressure& pressure, can_frame& out) noexcept {
  if (pressure.leg >= kLegCount || pressure.heel_counts > kMaxPlantarCounts ||
      pressure.toe_counts > kMaxPlantarCounts) {
    return EncodeStatus::kOutOfRange;
  }
  std::uint64_t word = 0;
  insert_bits(word, 16, 12, pressure.heel_counts);
  insert_bits(word, 28, 12, pressure.toe_counts);
  start_frame(out, plantar_pressure_id(pressure.leg), kPlantarPressureDlc);
  finish_frame(out, word, pressure.counter);
  return EncodeStatus::kOk;
}

namespace {

EncodeStatus encode_vector3(const std::array<double, 3>& values, double scale, double max_value,
                            canid_t id, std::uint8_t counter, can_frame& out) noexcept {
  std::uint64_t word = 0;
  for (std::size_t axis = 0; axis < 3; ++axis) {
    std::int32_t raw = 0;
    if (!scale_to_raw(values[axis], scale, max_value, raw)) {
      return EncodeStatus::kOutOfRange;
    }
    insert_signed(word, static_cast<unsigned>(16 + 16 * axis), 16, raw);
  }
  start_frame(out, id, kImuDlc);
  finish_frame(out, word, counter);
  return EncodeStatus::kOk;
}

}  // namespace

EncodeStatus encode(const ImuAcceleration& acceleration, can_frame& out) noexcept {
  return encode_vector3(acceleration.acceleration_mps2, kAccelerationScale_mps2,
                        kMaxAcceleration_mps2, kImuAccelerationId, acceleration.counter, out);
}

EncodeStatus encode(const ImuAngularRate& angular_rate, can_frame& out) noexcept {
  return encode_vector3(angular_rate.angular_rate_radps, kAngularRateScale_radps,
                        kMaxAngularRate_radps, kImuAngularRateId, angular_rate.counter, out);
}

EncodeStatus encode(const NodeHeartbeat& heartbeat, can_frame& out) noexcept {
  const auto status = static_cast<std::uint8_t>(heartbeat.status);
  std::int32_t voltage_raw = 0;
  // The valid voltage range is [0, 51] V; scale_to_raw checks |v| so test the sign separately.
  if (heartbeat.node >= kJointCount || status > kMaxNodeStatus ||
      heartbeat.temperature_degC < kMinTemperature_degC ||
      heartbeat.temperature_degC > kMaxTemperature_degC || !(heartbeat.supply_voltage_V >= 0.0) ||
      !scale_to_raw(heartbeat.supply_voltage_V, kSupplyVoltageScale_V, 255 * kSupplyVoltageScale_V,
                    voltage_raw)) {
    return EncodeStatus::kOutOfRange;
  }
  std::uint64_t word = 0;
  insert_bits(word, 12, 3, status);
  insert_bits(word, 16, 8, heartbeat.fault_flags);
  insert_signed(word, 24, 8, heartbeat.temperature_degC);
  insert_bits(word, 32, 8, static_cast<std::uint32_t>(voltage_raw));
  start_frame(out, node_heartbeat_id(heartbeat.node), kNodeHeartbeatDlc);
  finish_frame(out, word, heartbeat.counter);
  return EncodeStatus::kOk;
}

const std::array<FrameSpec, kFrameCount> kFrameTable = {{
    {"LeftLegTorqueCommand", joint_torque_command_id(0), kJointTorqueCommandDlc, 1,
     FrameType::kJointTorqueCommand, 0, kCommandCounterBits},
    {"RightLegTorqueCommand", joint_torque_command_id(1), kJointTorqueCommandDlc, 1,
     FrameType::kJointTorqueCommand, 1, kCommandCounterBits},
    {"LeftHipFeedback", joint_feedback_id(0), kJointFeedbackDlc, 1, FrameType::kJointFeedback, 0},
    {"LeftKneeFeedback", joint_feedback_id(1), kJointFeedbackDlc, 1, FrameType::kJointFeedback, 1},
    {"RightHipFeedback", joint_feedback_id(2), kJointFeedbackDlc, 1, FrameType::kJointFeedback, 2},
    {"RightKneeFeedback", joint_feedback_id(3), kJointFeedbackDlc, 1, FrameType::kJointFeedback, 3},
    {"LeftPlantarPressure", plantar_pressure_id(0), kPlantarPressureDlc, 10,
     FrameType::kPlantarPressure, 0},
    {"RightPlantarPressure", plantar_pressure_id(1), kPlantarPressureDlc, 10,
     FrameType::kPlantarPressure, 1},
    {"ImuAcceleration", kImuAccelerationId, kImuDlc, 20, FrameType::kImuAcceleration, 0},
    {"ImuAngularRate", kImuAngularRateId, kImuDlc, 20, FrameType::kImuAngularRate, 0},
    {"LeftHipHeartbeat", node_heartbeat_id(0), kNodeHeartbeatDlc, 100, FrameType::kNodeHeartbeat,
     0},
    {"LeftKneeHeartbeat", node_heartbeat_id(1), kNodeHeartbeatDlc, 100, FrameType::kNodeHeartbeat,
     1},
    {"RightHipHeartbeat", node_heartbeat_id(2), kNodeHeartbeatDlc, 100, FrameType::kNodeHeartbeat,
     2},
    {"RightKneeHeartbeat", node_heartbeat_id(3), kNodeHeartbeatDlc, 100, FrameType::kNodeHeartbeat,
     3},
}};

int frame_index(canid_t id) noexcept {
  for (std::size_t i = 0; i < kFrameTable.size(); ++i) {
    if (kFrameTable[i].id == id) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

}  // namespace exo::can
