#pragma once

// The HUALEX CAN protocol between the main controller (gateway) and the node controllers, as
// documented in deploy/can/hualex.dbc (the DBC and this codec are checked against each other in
// test/can/). Classic CAN, 1 Mbit/s, 11-bit ids.
//
// Every frame has the same header, so validation is uniform:
//   byte 0       CRC-8/SAE-J1850 (see crc8.hpp) over the 11-bit id (2 bytes: id & 0xFF, id >> 8)
//                followed by data bytes 1 .. DLC-1. Including the id means a well-formed payload
//                sent under the wrong id is rejected (AUTOSAR E2E "data id" idea).
//   bits 8..11   4-bit rolling counter, +1 (mod 16) per frame and per id; the torque command
//                frames have an 8-bit counter in bits 8..15 instead (see JointTorqueCommand).
// Signals are Intel (little-endian) bit fields: a signal with start bit s and length l occupies
// bits s .. s+l-1 of the 64-bit little-endian word made of data[0..7].
//
// Ids are ordered by priority (lower id wins arbitration): the two per-leg torque command frames
// first (a late command is a safety problem), then the 1 kHz feedback, then the 100 Hz (plantar),
// 50 Hz (IMU) and 10 Hz (heartbeat) frames.
//
// Units: encoder ticks and plantar-pressure counts stay raw (calibration is the estimator's and
// gait classifier's job); torque, acceleration, angular rate, voltage are converted to SI here.

#include <linux/can.h>

#include <array>
#include <cstddef>
#include <cstdint>

namespace exo::can {

constexpr std::size_t kJointCount = 4;    // 0 left hip, 1 left knee, 2 right hip, 3 right knee
constexpr std::size_t kLegCount = 2;      // 0 left, 1 right
constexpr std::size_t kJointsPerLeg = 2;  // joint 2 l hip, 2 l + 1 knee of leg l
constexpr std::uint32_t kBitrate_bps = 1'000'000;

// Frame ids (11 bit). Per-node frames use base + node index.
constexpr canid_t kJointTorqueCommandBaseId =
    0x010;                                         // gateway -> nodes of leg l, 1 kHz (0x010/0x011)
constexpr canid_t kJointFeedbackBaseId = 0x020;    // node i -> gateway, 1 kHz (0x020..0x023)
constexpr canid_t kPlantarPressureBaseId = 0x030;  // knee node of leg l -> gateway, 100 Hz
constexpr canid_t kImuAccelerationId = 0x040;      // backpack IMU -> gateway, 50 Hz
constexpr canid_t kImuAngularRateId = 0x041;       // backpack IMU -> gateway, 50 Hz
constexpr canid_t kNodeHeartbeatBaseId = 0x060;    // node i -> gateway, 10 Hz (0x060..0x063)

constexpr canid_t joint_torque_command_id(std::size_t leg) {
  return kJointTorqueCommandBaseId + static_cast<canid_t>(leg);
}
constexpr bool is_joint_torque_command_id(canid_t id) {
  return id >= kJointTorqueCommandBaseId && id < kJointTorqueCommandBaseId + kLegCount;
}
// The leg whose command frame carries joint `joint`, and the joint's slot in it.
constexpr std::size_t command_leg(std::size_t joint) { return joint / kJointsPerLeg; }
constexpr std::size_t command_slot(std::size_t joint) { return joint % kJointsPerLeg; }
constexpr canid_t joint_feedback_id(std::size_t node) {
  return kJointFeedbackBaseId + static_cast<canid_t>(node);
}
constexpr canid_t plantar_pressure_id(std::size_t leg) {
  return kPlantarPressureBaseId + static_cast<canid_t>(leg);
}
constexpr canid_t node_heartbeat_id(std::size_t node) {
  return kNodeHeartbeatBaseId + static_cast<canid_t>(node);
}
// The plantar sensors of a leg are wired to its knee node (node 1 left, node 3 right).
constexpr std::size_t plantar_pressure_node(std::size_t leg) { return 2 * leg + 1; }

// Data length codes.
constexpr std::uint8_t kJointTorqueCommandDlc = 6;
constexpr std::uint8_t kJointFeedbackDlc = 5;
constexpr std::uint8_t kPlantarPressureDlc = 5;
constexpr std::uint8_t kImuDlc = 8;
constexpr std::uint8_t kNodeHeartbeatDlc = 5;

// Scaling (physical = raw * scale) and valid ranges. Raw values outside the valid range are
// rejected by the decoder as out of range (they can only come from a faulty sender).
// Torque: 16-bit signed at 0.01 N m (raw +-32767 would be +-327.67 N m). Valid: |raw| <= 30000, and
// kTorqueDisabledRaw (-32768), which means "joint disabled" (the command frame has no enable bit),
// +-300 N m: HUALEX's hydraulic actuator model peaks at 243 N m per joint (hip and knee, at the
// best moment arm; common/hualex/hydraulic_actuator.*), so 300 leaves 23 % margin, and the raw
// values beyond it stay invalid (a sender gone wrong, not a big torque). 0.01 N m is far below
// what a servo valve resolves, so the step never shows in the law's output.
constexpr double kTorqueScale_Nm = 0.01;
constexpr double kMaxTorque_Nm = 300.0;  // |raw| <= 30000
constexpr std::int32_t kMaxTorqueRaw = 30000;
constexpr std::int16_t kTorqueDisabledRaw = -32768;
// Encoder angles travel as 19-bit ticks (2^19 per revolution, 12.0 urad per tick) whatever the
// node's encoder resolves: a node with a coarser encoder (the 1-DOF rig's 17 bits) sends its ticks
// shifted left to this scale (estimation/absolute_encoder.hpp, to_feedback_ticks), so a receiver
// always reads the same angle from the same value and only needs the encoder's resolution for its
// noise model. 19 bits is HUALEX's encoders (README, "Assistance, measured").
constexpr unsigned kEncoderTickBits = 19;
constexpr std::uint32_t kMaxEncoderTicks = (1U << kEncoderTickBits) - 1;  // 524287
constexpr std::uint16_t kMaxPlantarCounts = 4095;   // 12-bit ADC
constexpr double kAccelerationScale_mps2 = 0.005;   // 16-bit signed
constexpr double kMaxAcceleration_mps2 = 160.0;     // > 16 g; |raw| <= 32000
constexpr std::int32_t kMaxAccelerationRaw = 32000;
constexpr double kAngularRateScale_radps = 0.001;  // 16-bit signed
constexpr double kMaxAngularRate_radps = 32.0;     // > 1800 deg/s; |raw| <= 32000
constexpr std::int32_t kMaxAngularRateRaw = 32000;
constexpr double kSupplyVoltageScale_V = 0.2;  // 8-bit unsigned, 0 .. 51 V
constexpr std::int8_t kMinTemperature_degC = -40;
constexpr std::int8_t kMaxTemperature_degC = 125;

// State a node reports in its feedback and heartbeat (3 bits; 7 is invalid).
enum class NodeStatus : std::uint8_t {
  kActive = 0,          // enabled, applying the commanded torque
  kDisabled = 1,        // healthy, commanded disabled (raw -32768): holding zero torque
  kCommandTimeout = 2,  // node watchdog: no valid command within its timeout, zero torque
  kEncoderFault = 3,
  kActuatorFault = 4,  // hydraulic pressure or valve driver
  kOverTemperature = 5,
  kBooting = 6,
};
constexpr std::uint8_t kMaxNodeStatus = 6;

// Heartbeat fault flag bits.
enum NodeFaultFlag : std::uint8_t {
  kFaultEncoder = 1U << 0,
  kFaultHydraulicPressure = 1U << 1,
  kFaultValveDriver = 1U << 2,
  kFaultOverTemperature = 1U << 3,
  kFaultSupplyUndervoltage = 1U << 4,
  kFaultCommandTimeout = 1U << 5,
};

// --- Frame contents -------------------------------------------------------------------------

// The torque command of one sample cycle goes out as two frames, one per leg (0x010 left: joints
// 0, 1; 0x011 right: joints 2, 3), DLC 6:
//   byte 0       CRC-8 over id and data (the common header)
//   bits 8..15   8-bit counter: the low 8 bits of the node sample index the command answers
//   bits 16..31  torque of the leg's hip (joint 2 l), 16-bit signed, kTorqueScale_Nm
//   bits 32..47  torque of the leg's knee (joint 2 l + 1)
// A torque field of kTorqueDisabledRaw (-32768) disables its joint: the node holds zero torque.
// There is no enable bit and no reserved bit: with the 19-bit encoders' DLC-5 feedback the bus
// has no byte to spare at 1 kHz (test/can/dbc_test.cpp, the budget), and -32768 lies outside the
// valid +-30000, so no torque can be mistaken for "disabled" or the other way round. Any other
// raw value beyond +-30000 is out of range and rejects the frame.
//
// The counter is not a free-running frame counter: it is the low 8 bits of the node sample index
// the command answers (the gateway's SensorSample.sample_index, which the nodes count the same
// way), the same in both legs' frames of a cycle. One command per sample cycle, so it still
// advances by 1 per frame, and a cycle that got no command shows as a skip; a receiver can tell
// which of its samples a command answers (the lock-step nodes step only on the answer to their
// current sample, both legs' frames of it) and a log can pair every command with its cycle
// (end-to-end latency from can.log alone). 8 bits, not the 4 of the other frames: a copy of a
// command up to 128 counter steps old (a replayed or held-back frame, with the cycles that got no
// command in between) cannot pass for a new one; with 4 bits one 8 frames back could, whenever 8
// or more cycles had been skipped meanwhile. The per-stream tracker (FrameDecoder, real-time
// nodes) accepts a forward step of 1..kCommandCounterMaxDelta.
constexpr unsigned kCommandCounterBits = 8;
constexpr std::uint8_t kCommandCounterMaxDelta = 127;  // half the 8-bit ring, as 7 of 16

// One leg's frame, as decoded.
struct LegTorqueCommand {
  std::uint8_t leg = 0;                           // 0 left, 1 right (the frame id)
  std::array<double, kJointsPerLeg> torque_Nm{};  // hip, knee; |torque| <= kMaxTorque_Nm
  std::array<bool, kJointsPerLeg> enable{};
  std::uint8_t counter = 0;  // command_counter(sample index answered)
};

// The whole command of one cycle (what the gateway sends: both legs' frames, same counter).
struct JointTorqueCommand {
  std::array<double, kJointCount> torque_Nm{};  // |torque| <= kMaxTorque_Nm
  std::array<bool, kJointCount> enable{};
  std::uint8_t counter = 0;  // command_counter(sample index answered)
};

// Leg `leg`'s part of `command`.
LegTorqueCommand leg_command(const JointTorqueCommand& command, std::size_t leg) noexcept;

// The counter of the command that answers sample `sample_index`.
constexpr std::uint8_t command_counter(std::uint64_t sample_index) noexcept {
  return static_cast<std::uint8_t>(sample_index & 0xFFU);
}
// Whether a command with `counter` answers sample `sample_index` (modulo 256: the receiver must
// know the sample is recent, e.g. its current or previous one).
constexpr bool command_answers(std::uint8_t counter, std::uint64_t sample_index) noexcept {
  return counter == command_counter(sample_index);
}

// Node i's 1 kHz feedback frame (0x020 + i), DLC 5:
//   byte 0       CRC-8 over id and data (the common header)
//   bits 8..11   4-bit rolling counter
//   bits 12..14  NodeStatus
//   bits 15..33  the joint angle, 19-bit absolute encoder ticks (kEncoderTickBits)
//   bits 34..39  reserved: sent as 0, a frame with any set is rejected
struct JointFeedback {
  std::uint8_t node = 0;            // 0..3
  std::uint32_t encoder_ticks = 0;  // 0..kMaxEncoderTicks, absolute, 19-bit ticks
  NodeStatus status = NodeStatus::kBooting;
  std::uint8_t counter = 0;
};

struct PlantarPressure {
  std::uint8_t leg = 0;  // 0 left, 1 right
  std::uint16_t heel_counts = 0;
  std::uint16_t toe_counts = 0;
  std::uint8_t counter = 0;
};

// The acceleration and angular-rate frames of one IMU sample carry the same counter value, so the
// receiver can pair them.
struct ImuAcceleration {
  std::array<double, 3> acceleration_mps2{};  // backpack frame, x forward, z up
  std::uint8_t counter = 0;
};

struct ImuAngularRate {
  std::array<double, 3> angular_rate_radps{};
  std::uint8_t counter = 0;
};

struct NodeHeartbeat {
  std::uint8_t node = 0;
  NodeStatus status = NodeStatus::kBooting;
  std::uint8_t fault_flags = 0;  // NodeFaultFlag bits
  std::int8_t temperature_degC = 0;
  double supply_voltage_V = 0.0;  // 0 .. 51 V in 0.2 V steps
  std::uint8_t counter = 0;
};

// --- Encoding -------------------------------------------------------------------------------

enum class EncodeStatus : std::uint8_t {
  kOk,
  kOutOfRange,  // a value is outside its valid range (or NaN): no frame was produced
};

// Each encoder writes a complete frame (id, DLC, CRC) or, on kOutOfRange, leaves `out`
// unspecified. Physical values are rounded to the nearest raw step. No allocation, no throw.
[[nodiscard]] EncodeStatus encode(const LegTorqueCommand& command, can_frame& out) noexcept;
// Both legs' frames of a cycle (out[leg]); kOutOfRange when either leg's would be.
[[nodiscard]] EncodeStatus encode(const JointTorqueCommand& command,
                                  std::array<can_frame, kLegCount>& out) noexcept;
[[nodiscard]] EncodeStatus encode(const JointFeedback& feedback, can_frame& out) noexcept;
[[nodiscard]] EncodeStatus encode(const PlantarPressure& pressure, can_frame& out) noexcept;
[[nodiscard]] EncodeStatus encode(const ImuAcceleration& acceleration, can_frame& out) noexcept;
[[nodiscard]] EncodeStatus encode(const ImuAngularRate& angular_rate, can_frame& out) noexcept;
[[nodiscard]] EncodeStatus encode(const NodeHeartbeat& heartbeat, can_frame& out) noexcept;

// Torque <-> 16-bit raw (round to nearest). torque_to_raw returns false when |torque| exceeds
// kMaxTorque_Nm or is NaN.
[[nodiscard]] bool torque_to_raw(double torque_Nm, std::int16_t& raw) noexcept;
constexpr double raw_to_torque(std::int16_t raw) noexcept { return raw * kTorqueScale_Nm; }

// CRC of a frame as this protocol defines it (over the id and data[1..len-1]). len must be >= 1.
std::uint8_t frame_crc(const can_frame& frame) noexcept;

// Sets data[0] to frame_crc(frame): for senders that build frames by hand (tests, fault injection).
void seal_frame(can_frame& frame) noexcept;

// --- The frame table (what the DBC documents) ------------------------------------------------

enum class FrameType : std::uint8_t {
  kJointTorqueCommand,
  kJointFeedback,
  kPlantarPressure,
  kImuAcceleration,
  kImuAngularRate,
  kNodeHeartbeat,
};

struct FrameSpec {
  const char* name;  // message name in the DBC
  canid_t id;
  std::uint8_t dlc;
  std::uint32_t cycle_time_ms;  // nominal period; the DBC's GenMsgCycleTime
  FrameType type;
  std::uint8_t source;            // node index, leg index, or 0 for single frames
  std::uint8_t counter_bits = 4;  // the rolling counter's width (8 for the command frames)
};

// Every frame of the protocol, in id order. stream index = position in this table.
constexpr std::size_t kFrameCount = kLegCount + kJointCount + kLegCount + 2 + kJointCount;
extern const std::array<FrameSpec, kFrameCount> kFrameTable;

// Index of `id` in kFrameTable, or -1 when the id is not part of the protocol.
int frame_index(canid_t id) noexcept;

}  // namespace exo::can
