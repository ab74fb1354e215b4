// The DBC file documents the codec exactly, and the protocol fits the bus.

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <sstream>
#include <string>

#include "can/bus_load.hpp"
#include "dbc.hpp"
#include "can/protocol.hpp"

namespace exo::can {
namespace {

const std::string kDbcPath = std::string(EXO_SOURCE_DIR) + "/deploy/can/hualex.dbc";

const DbcFile& hualex_dbc() {
  static const DbcFile dbc = load_dbc_file(kDbcPath);
  return dbc;
}

TEST(BusLoad, WorstCaseFrameLengthFollowsTheStuffingFormula) {
  EXPECT_EQ(worst_case_frame_bits(0), 55U);   // 47 + floor(33 / 4)
  EXPECT_EQ(worst_case_frame_bits(4), 95U);   // 47 + 32 + 16
  EXPECT_EQ(worst_case_frame_bits(8), 135U);  // DESIGN.md: 111 unstuffed .. 135 bits
  EXPECT_EQ(worst_case_frame_bits(8, true), 67U + 64U + 29U);
  EXPECT_THROW(worst_case_frame_bits(9), std::invalid_argument);
  const BusLoad load = compute_bus_load({{0x10, false, 8, 1000.0}, {0x20, false, 0, 500.0}}, 1e6);
  EXPECT_DOUBLE_EQ(load.bits_per_second, 135000.0 + 27500.0);
  EXPECT_DOUBLE_EQ(load.load_percent, 16.25);
}

TEST(HualexDbc, WorstCaseBusLoadIsBelow70PercentAt1Mbit) {
  const BusLoad load = compute_bus_load(periodic_frames(hualex_dbc()), kBitrate_bps);
  EXPECT_LT(load.load_percent, 70.0);
  // The codec's own table must give the same number (they describe the same schedule).
  const BusLoad codec_load = compute_bus_load(protocol_periodic_frames(), kBitrate_bps);
  EXPECT_DOUBLE_EQ(load.bits_per_second, codec_load.bits_per_second);
  // 68.9 %: 2 x 115 (command, DLC 6) + 4 x 105 (feedback, DLC 5: the 19-bit encoder) bits per ms,
  // plus the 100 Hz plantar, 50 Hz IMU and 10 Hz heartbeat frames (README, CAN).
  EXPECT_NEAR(load.load_percent, 68.87, 0.005);
  // The naive design (a command frame per joint, DLC 5 with the same fields) would not fit, nor
  // would the per-leg frames at DLC 8 (a 16-bit counter): keep the reasons visible.
  std::vector<PeriodicFrame> per_joint_commands = periodic_frames(hualex_dbc());
  std::vector<PeriodicFrame> dlc8_commands = periodic_frames(hualex_dbc());
  for (PeriodicFrame& frame : per_joint_commands) {
    if (is_joint_torque_command_id(frame.id)) frame.dlc = 5;
  }
  for (PeriodicFrame& frame : dlc8_commands) {
    if (is_joint_torque_command_id(frame.id)) frame.dlc = 8;
  }
  per_joint_commands.push_back({0x012, false, 5, 1000.0});
  per_joint_commands.push_back({0x013, false, 5, 1000.0});
  EXPECT_GT(compute_bus_load(per_joint_commands, kBitrate_bps).load_percent, 70.0);
  EXPECT_GT(compute_bus_load(dlc8_commands, kBitrate_bps).load_percent, 70.0);
}

// The 19-bit encoder (README "Assistance, measured": 17 bits leave SAC short of the HUALEX goal)
// makes the feedback frame DLC 5, 10 more bit times per frame. It is paid for by the command
// frames' enable and reserved bits (DLC 7 -> 6, a disabled joint sent as the raw -32768) and by
// the backpack IMU at 50 Hz instead of 100. Either alone would not do: kept visible.
TEST(HualexDbc, TheNineteenBitFeedbackFitsOnlyWithShorterCommandsAndASlowerImu) {
  std::vector<PeriodicFrame> dlc7_commands = periodic_frames(hualex_dbc());
  for (PeriodicFrame& frame : dlc7_commands) {
    if (is_joint_torque_command_id(frame.id)) {
      ASSERT_EQ(frame.dlc, 6);
      frame.dlc = 7;
    }
  }
  EXPECT_NEAR(compute_bus_load(dlc7_commands, kBitrate_bps).load_percent, 70.87, 0.005);
  std::vector<PeriodicFrame> imu_100hz = periodic_frames(hualex_dbc());
  for (PeriodicFrame& frame : imu_100hz) {
    if (frame.id == kImuAccelerationId || frame.id == kImuAngularRateId) {
      ASSERT_EQ(frame.rate_hz, 50.0);
      frame.rate_hz = 100.0;
    }
  }
  EXPECT_NEAR(compute_bus_load(imu_100hz, kBitrate_bps).load_percent, 70.22, 0.005);
  // The 17-bit feedback frame of before (DLC 4) with the DLC-7 commands and the 100 Hz IMU: 68.2 %.
  for (PeriodicFrame& frame : imu_100hz) {
    if (is_joint_torque_command_id(frame.id)) frame.dlc = 7;
    if (frame.id >= kJointFeedbackBaseId && frame.id < kJointFeedbackBaseId + kJointCount) {
      ASSERT_EQ(frame.dlc, 5);
      frame.dlc = 4;
    }
  }
  EXPECT_NEAR(compute_bus_load(imu_100hz, kBitrate_bps).load_percent, 68.22, 0.005);
}

TEST(HualexDbc, MessagesMatchTheCodecFrameTable) {
  const DbcFile& dbc = hualex_dbc();
  ASSERT_EQ(dbc.messages.size(), kFrameTable.size());
  for (const FrameSpec& spec : kFrameTable) {
    const DbcMessage* message = dbc.find_message(spec.id);
    ASSERT_NE(message, nullptr) << spec.name;
    EXPECT_EQ(message->name, spec.name);
    EXPECT_FALSE(message->extended) << spec.name;
    EXPECT_EQ(message->dlc, spec.dlc) << spec.name;
    ASSERT_TRUE(message->cycle_time_ms.has_value()) << spec.name;
    EXPECT_EQ(*message->cycle_time_ms, spec.cycle_time_ms) << spec.name;
    // Every frame carries the CRC in byte 0 and the rolling counter from bit 8: 4 bits, 8 in the
    // command frames.
    const DbcSignal* crc = message->find_signal("Crc");
    const DbcSignal* counter = message->find_signal("Counter");
    ASSERT_NE(crc, nullptr) << spec.name;
    ASSERT_NE(counter, nullptr) << spec.name;
    EXPECT_EQ(crc->start_bit, 0U);
    EXPECT_EQ(crc->length, 8U);
    EXPECT_EQ(counter->start_bit, 8U);
    EXPECT_EQ(counter->length, spec.counter_bits) << spec.name;
    EXPECT_EQ(spec.counter_bits, spec.type == FrameType::kJointTorqueCommand ? 8U : 4U);
  }
  const std::vector<std::string> nodes = {"Gateway",      "LeftHipNode",   "LeftKneeNode",
                                          "RightHipNode", "RightKneeNode", "BackpackImu"};
  EXPECT_EQ(dbc.nodes, nodes);
  EXPECT_EQ(dbc.find_message(joint_torque_command_id(0))->sender, "Gateway");
  EXPECT_EQ(dbc.find_message(joint_torque_command_id(1))->sender, "Gateway");
  EXPECT_EQ(dbc.find_message(joint_torque_command_id(0))->signals[0].receivers,
            (std::vector<std::string>{"LeftHipNode", "LeftKneeNode"}));
  EXPECT_EQ(dbc.find_message(plantar_pressure_id(0))->sender, "LeftKneeNode");
  EXPECT_EQ(dbc.find_message(plantar_pressure_id(1))->sender, "RightKneeNode");
  EXPECT_EQ(dbc.find_message(joint_feedback_id(2))->sender, "RightHipNode");
}

// Decodes every DBC signal of `frame` with the DBC's own start bit, length, sign and factor and
// compares it with what the codec put there: the DBC is a true description of the codec.
// A signal whose raw value is one of the DBC's named special values (VAL_, e.g. a torque's
// "Disabled" -32768) lies outside the physical range on purpose: list it in `special`.
void expect_signals(const can_frame& frame, const std::map<std::string, double>& expected,
                    const std::set<std::string>& special = {}) {
  const DbcMessage* message = hualex_dbc().find_message(frame.can_id);
  ASSERT_NE(message, nullptr);
  ASSERT_EQ(message->signals.size(), expected.size()) << message->name;
  for (const DbcSignal& signal : message->signals) {
    const auto value = expected.find(signal.name);
    ASSERT_NE(value, expected.end()) << message->name << "." << signal.name;
    EXPECT_NEAR(signal.decode(frame), value->second, 1e-9) << message->name << "." << signal.name;
    if (special.count(signal.name) != 0) {
      EXPECT_TRUE(value->second < signal.minimum || value->second > signal.maximum)
          << message->name << "." << signal.name;
      continue;
    }
    EXPECT_GE(value->second, signal.minimum) << message->name << "." << signal.name;
    EXPECT_LE(value->second, signal.maximum) << message->name << "." << signal.name;
  }
}

TEST(HualexDbc, SignalLayoutsDecodeWhatTheCodecEncodes) {
  can_frame frame{};
  JointTorqueCommand command;
  command.torque_Nm = {-300.0, 37.51, 243.0, -0.01};
  command.enable = {true, false, false, true};
  command.counter = 211;
  std::array<can_frame, kLegCount> frames{};
  ASSERT_EQ(encode(command, frames), EncodeStatus::kOk);
  // A disabled joint's torque field is the raw -32768 (-327.68 N m): the DBC's "Disabled".
  expect_signals(frames[0],
                 {{"Crc", frames[0].data[0]},
                  {"Counter", 211},
                  {"TorqueHip", -300.0},
                  {"TorqueKnee", kTorqueDisabledRaw * kTorqueScale_Nm}},
                 {"TorqueKnee"});
  expect_signals(frames[1],
                 {{"Crc", frames[1].data[0]},
                  {"Counter", 211},
                  {"TorqueHip", kTorqueDisabledRaw * kTorqueScale_Nm},
                  {"TorqueKnee", -0.01}},
                 {"TorqueHip"});
  for (const can_frame& leg : frames) EXPECT_EQ(leg.len, 6) << std::hex << leg.can_id;

  for (std::uint8_t node = 0; node < kJointCount; ++node) {
    JointFeedback feedback{node, kMaxEncoderTicks - node, NodeStatus::kBooting, node};
    ASSERT_EQ(encode(feedback, frame), EncodeStatus::kOk);
    expect_signals(frame, {{"Crc", frame.data[0]},
                           {"Counter", node},
                           {"Status", 6},
                           {"EncoderTicks", kMaxEncoderTicks - node}});
    // The bits no DBC signal covers (34..39) are the reserved ones: zero.
    EXPECT_EQ(frame.data[4] & 0xFC, 0) << std::hex << frame.can_id;
  }

  for (std::uint8_t leg = 0; leg < kLegCount; ++leg) {
    ASSERT_EQ(encode(PlantarPressure{leg, 4095, 1234, 5}, frame), EncodeStatus::kOk);
    expect_signals(
        frame,
        {{"Crc", frame.data[0]}, {"Counter", 5}, {"HeelPressure", 4095}, {"ToePressure", 1234}});
  }

  ASSERT_EQ(encode(ImuAcceleration{{-160.0, 9.81, 0.005}, 2}, frame), EncodeStatus::kOk);
  expect_signals(frame, {{"Crc", frame.data[0]},
                         {"Counter", 2},
                         {"AccelerationX", -160.0},
                         {"AccelerationY", 9.81},
                         {"AccelerationZ", 0.005}});
  ASSERT_EQ(encode(ImuAngularRate{{32.0, -1.5, -32.0}, 2}, frame), EncodeStatus::kOk);
  expect_signals(frame, {{"Crc", frame.data[0]},
                         {"Counter", 2},
                         {"AngularRateX", 32.0},
                         {"AngularRateY", -1.5},
                         {"AngularRateZ", -32.0}});

  for (std::uint8_t node = 0; node < kJointCount; ++node) {
    NodeHeartbeat heartbeat{node, NodeStatus::kCommandTimeout, 0xA5, -40, 50.8, 15};
    ASSERT_EQ(encode(heartbeat, frame), EncodeStatus::kOk);
    expect_signals(frame, {{"Crc", frame.data[0]},
                           {"Counter", 15},
                           {"Status", 2},
                           {"FaultFlags", 0xA5},
                           {"Temperature", -40},
                           {"SupplyVoltage", 50.8}});
  }
}

TEST(DbcReader, ParsesSignalsAttributesAndSkipsMultiLineComments) {
  std::istringstream text(
      "VERSION \"t\"\n"
      "BU_: A B\n"
      "BO_ 2147483905 Extended: 2 A\n"
      " SG_ Value : 0|16@1- (0.5,-1) [-10|10] \"V\" B,A\n"
      "CM_ BO_ 2147483905 \"a comment\n"
      "BO_ 1 NotAMessage: 8 A\n"
      "spanning lines\";\n"
      "BA_ \"GenMsgCycleTime\" BO_ 2147483905 20;\n");
  const DbcFile dbc = parse_dbc(text);
  EXPECT_EQ(dbc.version, "t");
  ASSERT_EQ(dbc.messages.size(), 1U);
  const DbcMessage& message = dbc.messages[0];
  EXPECT_TRUE(message.extended);
  EXPECT_EQ(message.id, 0x101U);
  EXPECT_EQ(message.cycle_time_ms, 20U);
  ASSERT_EQ(message.signals.size(), 1U);
  const DbcSignal& signal = message.signals[0];
  EXPECT_TRUE(signal.is_signed);
  EXPECT_EQ(signal.unit, "V");
  EXPECT_EQ(signal.receivers, (std::vector<std::string>{"B", "A"}));
  can_frame frame{};
  frame.len = 2;
  frame.data[0] = 0xFE;  // raw -2 -> -2 * 0.5 - 1 = -2
  frame.data[1] = 0xFF;
  EXPECT_DOUBLE_EQ(signal.decode(frame), -2.0);
}

TEST(DbcReader, ReportsMalformedLinesWithTheirLineNumber) {
  const auto error_of = [](const std::string& content) {
    std::istringstream text(content);
    try {
      parse_dbc(text, "x.dbc");
    } catch (const DbcParseError& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error_of("BU_: A\nBO_ 16 M: 9 A\n").rfind("x.dbc:2: ", 0), 0U);
  EXPECT_NE(error_of("BO_ 16 M: 2 A\n SG_ S : 8|16@1+ (1,0) [0|1] \"\" A\n").find("does not fit"),
            std::string::npos);
  EXPECT_NE(error_of(" SG_ S : 0|1@1+ (1,0) [0|1] \"\" A\n").find("x.dbc:1: signal outside"),
            std::string::npos);
  EXPECT_NE(error_of("BO_ 16 M: 2 A\n SG_ S : 0|x@1+ (1,0) [0|1] \"\" A\n").find("x.dbc:2"),
            std::string::npos);
  EXPECT_NE(error_of("BA_ \"GenMsgCycleTime\" BO_ 5 10;\n").find("unknown message id 5"),
            std::string::npos);
  EXPECT_NE(error_of("CM_ \"open\n").find("unterminated"), std::string::npos);

  std::istringstream no_cycle("BO_ 16 M: 2 A\n");
  EXPECT_THROW(periodic_frames(parse_dbc(no_cycle)), std::invalid_argument);
  EXPECT_THROW(load_dbc_file("/nonexistent/file.dbc"), DbcParseError);
}

}  // namespace
}  // namespace exo::can
