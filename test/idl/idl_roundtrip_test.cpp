// Every IDL type survives CDR serialization through its generated TopicDataType.
#include <gtest/gtest.h>

#include <fastdds/rtps/common/SerializedPayload.h>

#include <utility>

#include "can/sensor_frame_status.hpp"
#include "exo_msgs/jointPubSubTypes.h"
#include "exo_msgs/learningPubSubTypes.h"
#include "exo_msgs/sensorsPubSubTypes.h"
#include "exo_msgs/statusPubSubTypes.h"

namespace {

template <typename Type, typename PubSubType>
Type round_trip(Type& original) {
  PubSubType type_support;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(
      type_support.getSerializedSizeProvider(&original)());
  EXPECT_TRUE(type_support.serialize(&original, &payload));
  EXPECT_GT(payload.length, 0u);
  Type decoded;
  EXPECT_TRUE(type_support.deserialize(&payload, &decoded));
  return decoded;
}

exo::msg::MessageHeader header(uint64_t stamp, uint64_t seq) {
  exo::msg::MessageHeader h;
  h.stamp_ns(stamp);
  h.sequence_number(seq);
  return h;
}

}  // namespace

TEST(IdlRoundTrip, JointState) {
  exo::msg::JointState s;
  s.header(header(123456789012345ULL, 42));
  s.joint_count(4);
  s.position({0.1, -0.2, 0.3, -0.4});
  s.velocity({1.5, 2.5, -3.5, 4.5});
  s.acceleration({-10.0, 20.0, 30.0, 1e-9});
  s.walking_speed(1.25);
  auto d = round_trip<exo::msg::JointState, exo::msg::JointStatePubSubType>(s);
  EXPECT_EQ(d, s);
  EXPECT_EQ(d.header().stamp_ns(), 123456789012345ULL);
  EXPECT_EQ(d.header().sequence_number(), 42u);
  EXPECT_DOUBLE_EQ(d.acceleration()[3], 1e-9);
}

TEST(IdlRoundTrip, JointCommandWithGains) {
  exo::msg::JointCommand c;
  c.header(header(1, 2));
  c.joint_count(1);
  c.torque({12.5, 0, 0, 0});
  c.sac_torque({10.0, 0, 0, 0});
  c.pd_torque({2.5, 0, 0, 0});
  exo::msg::ControllerGains g;
  g.alpha(4.0);
  g.p(30.0);
  g.d(1.5);
  c.gains({g, g, g, g});
  c.enable(true);
  auto d = round_trip<exo::msg::JointCommand, exo::msg::JointCommandPubSubType>(c);
  EXPECT_EQ(d, c);
  EXPECT_DOUBLE_EQ(d.gains()[2].p(), 30.0);
}

TEST(IdlRoundTrip, ControllerGains) {
  exo::msg::ControllerGains g;
  g.alpha(2.5);
  g.p(-1.0);
  g.d(0.25);
  auto d = round_trip<exo::msg::ControllerGains, exo::msg::ControllerGainsPubSubType>(g);
  EXPECT_EQ(d, g);
}

TEST(IdlRoundTrip, SensorFrameAndGaitPhase) {
  exo::msg::SensorFrame f;
  f.header(header(99, 7));
  f.joint_count(4);
  f.encoder_ticks({0, 524287, 65536, 12});
  f.plantar_pressure({1.f, 2.f, 3.f, 4.f});
  f.imu_acceleration({0.f, 0.f, 9.81f});
  f.imu_angular_rate({0.1f, -0.1f, 0.f});
  f.node_ok_mask(0xF);
  EXPECT_EQ((round_trip<exo::msg::SensorFrame, exo::msg::SensorFramePubSubType>(f)), f);

  exo::msg::GaitPhase p;
  p.header(header(5, 6));
  p.left(exo::msg::PHASE_STANCE);
  p.right(exo::msg::PHASE_SWING);
  p.left_progress(0.25);
  p.right_progress(0.75);
  EXPECT_EQ((round_trip<exo::msg::GaitPhase, exo::msg::GaitPhasePubSubType>(p)), p);
}

TEST(IdlRoundTrip, LearningMessages) {
  exo::msg::TransitionBatch b;
  b.header(header(10, 11));
  for (int i = 0; i < 100; ++i) {
    exo::msg::Transition t;
    t.joint(static_cast<uint32_t>(i % 4));
    t.state({0.1f * i, 0.2f, 0.3f});
    t.action({4.f, 30.f, 1.f});
    t.reward(-0.01f * i);
    t.next_state({0.4f, 0.5f, 0.6f});
    b.transitions().push_back(t);
  }
  auto db = round_trip<exo::msg::TransitionBatch, exo::msg::TransitionBatchPubSubType>(b);
  ASSERT_EQ(db.transitions().size(), 100u);
  EXPECT_EQ(db, b);

  exo::msg::PolicySnapshot s;
  s.header(header(12, 13));
  s.version(77);
  for (int i = 0; i < 5000; ++i) s.blob().push_back(static_cast<uint8_t>(i * 31));
  EXPECT_EQ((round_trip<exo::msg::PolicySnapshot, exo::msg::PolicySnapshotPubSubType>(s)), s);
}

TEST(IdlRoundTrip, StatusMessages) {
  exo::msg::ControllerStatus c;
  c.header(header(1, 1));
  c.policy_source(exo::msg::POLICY_DEFAULT_GAINS);
  c.reason("no policy snapshot received yet");
  c.deadline_misses(3);
  c.policy_snapshots_rejected(2);  // the last field before the safety supervisor's, appended
  c.safety_mode(exo::msg::SAFETY_FAULT);
  c.safety_reason("non-finite joint state");
  c.safety_transitions(7);
  c.stability_margin(-0.25);
  c.rate_clips(11);
  EXPECT_EQ((round_trip<exo::msg::ControllerStatus, exo::msg::ControllerStatusPubSubType>(c)), c);

  exo::msg::SimTruth t;
  t.header(header(2, 2));
  t.joint_count(4);
  t.pilot_position({1, 2, 3, 4});
  t.interaction_torque({-1, -2, -3, -4});
  EXPECT_EQ((round_trip<exo::msg::SimTruth, exo::msg::SimTruthPubSubType>(t)), t);

  exo::msg::GatewayStatus g;
  g.header(header(3, 3));
  g.frames_rejected(9);
  g.bus_load_percent(55.5);
  EXPECT_EQ((round_trip<exo::msg::GatewayStatus, exo::msg::GatewayStatusPubSubType>(g)), g);

  exo::msg::LearnerStatus l;
  l.header(header(4, 4));
  l.actor_loss(0.5);
  l.critic_loss(0.25);
  EXPECT_EQ((round_trip<exo::msg::LearnerStatus, exo::msg::LearnerStatusPubSubType>(l)), l);
}

TEST(IdlRoundTrip, SensorFrameReaderStatus) {
  exo::msg::EstimatorStatus e;
  e.header(header(5, 5));
  e.frames_received(1000);
  e.frames_accepted(990);
  e.encoder_readings_rejected(3);
  e.last_rejection(exo::msg::SENSOR_FRAME_REJECTION_ENCODER_READING);
  e.last_rejection_sample_index(998);
  EXPECT_EQ((round_trip<exo::msg::EstimatorStatus, exo::msg::EstimatorStatusPubSubType>(e)), e);

  exo::msg::GaitStatus g;
  g.header(header(6, 6));
  g.plantar_pressure_invalid(4);
  g.left_strides(12);
  g.last_rejection(exo::msg::SENSOR_FRAME_REJECTION_PLANTAR_PRESSURE);
  g.last_rejection_sample_index(77);
  EXPECT_EQ((round_trip<exo::msg::GaitStatus, exo::msg::GaitStatusPubSubType>(g)), g);
}

// The cores' reasons (can::SensorFrameRejection) reach the message as the value of the same name.
TEST(IdlRoundTrip, SensorFrameRejectionReasonsMapByName) {
  using exo::can::SensorFrameRejection;
  const std::pair<SensorFrameRejection, exo::msg::SensorFrameRejection> pairs[] = {
      {SensorFrameRejection::none, exo::msg::SENSOR_FRAME_REJECTION_NONE},
      {SensorFrameRejection::joint_count, exo::msg::SENSOR_FRAME_REJECTION_JOINT_COUNT},
      {SensorFrameRejection::node_status, exo::msg::SENSOR_FRAME_REJECTION_NODE_STATUS},
      {SensorFrameRejection::future_stamp, exo::msg::SENSOR_FRAME_REJECTION_FUTURE_STAMP},
      {SensorFrameRejection::plantar_pressure, exo::msg::SENSOR_FRAME_REJECTION_PLANTAR_PRESSURE},
      {SensorFrameRejection::imu, exo::msg::SENSOR_FRAME_REJECTION_IMU},
      {SensorFrameRejection::encoder_reading, exo::msg::SENSOR_FRAME_REJECTION_ENCODER_READING},
  };
  for (const auto& [reason, expected] : pairs) {
    exo::can::SensorFrameRejections rejections;
    rejections.joint_count_mismatches = 1;
    rejections.node_status_invalid = 2;
    rejections.future_stamps = 3;
    rejections.note_rejection(reason, 42);
    exo::msg::GaitStatus g;
    exo::can::fill_sensor_frame_rejections(rejections, g);
    EXPECT_EQ(g.last_rejection(), expected) << static_cast<int>(reason);
    EXPECT_EQ(g.last_rejection_sample_index(), 42U);
    EXPECT_EQ(g.joint_count_mismatches(), 1U);
    EXPECT_EQ(g.node_status_invalid(), 2U);
    EXPECT_EQ(g.future_stamps(), 3U);
  }
}
