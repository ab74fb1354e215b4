#pragma once
// The cluster's topics: name, QoS profile and message type in one place, so no service spells a
// topic or a profile as a string literal and a reader cannot pair a name with the wrong type.
//
//   dds::Writer writer(context, topics::kJointState);                 // Writer<JointState, ...>
//   dds::Reader reader(context, topics::kSimTruth.with_profile(qos::kStream1kHzLog), on_truth);
//
// Profiles are those of deploy/qos/exo_qos.xml (deploy/qos/README.md says why each is what it is).
#include "dds/reader.hpp"
#include "dds/topic_spec.hpp"
#include "dds/writer.hpp"
#include "exo_msgs/jointPubSubTypes.h"
#include "exo_msgs/learningPubSubTypes.h"
#include "exo_msgs/sensorsPubSubTypes.h"
#include "exo_msgs/statusPubSubTypes.h"

namespace exo::dds {

namespace qos {
// Endpoint profiles (data_writer and data_reader of the same name, QoS-compatible).
inline constexpr const char* kStream1kHz = "stream_1khz";
inline constexpr const char* kStream1kHzLog = "stream_1khz_log";  // reader only: KEEP_LAST 64
inline constexpr const char* kPolicy = "policy";
inline constexpr const char* kStatus = "status";
inline constexpr const char* kBatch = "batch";
}  // namespace qos

namespace topics {
// gateway -> estimator, gait, monitor
inline constexpr TopicSpec<msg::SensorFrame, msg::SensorFramePubSubType> kSensorFrame{
    "sensor_frame", qos::kStream1kHz};
// estimator -> controller, monitor
inline constexpr TopicSpec<msg::JointState, msg::JointStatePubSubType> kJointState{
    "joint_state", qos::kStream1kHz};
// gait -> controller, monitor
inline constexpr TopicSpec<msg::GaitPhase, msg::GaitPhasePubSubType> kGaitPhase{"gait_phase",
                                                                                qos::kStream1kHz};
// controller -> gateway, monitor
inline constexpr TopicSpec<msg::JointCommand, msg::JointCommandPubSubType> kJointCommand{
    "joint_command", qos::kStream1kHz};
// sim nodes -> controller (reward), monitor (scoring)
inline constexpr TopicSpec<msg::SimTruth, msg::SimTruthPubSubType> kSimTruth{"sim_truth",
                                                                             qos::kStream1kHz};
// controller -> learner, monitor
inline constexpr TopicSpec<msg::TransitionBatch, msg::TransitionBatchPubSubType> kTransitionBatch{
    "transition_batch", qos::kBatch};
// learner -> controller, monitor
inline constexpr TopicSpec<msg::PolicySnapshot, msg::PolicySnapshotPubSubType> kPolicySnapshot{
    "policy_snapshot", qos::kPolicy};
// status of the controller, learner, gateway, estimator, gait classifier -> monitor
inline constexpr TopicSpec<msg::ControllerStatus, msg::ControllerStatusPubSubType>
    kControllerStatus{"controller_status", qos::kStatus};
inline constexpr TopicSpec<msg::LearnerStatus, msg::LearnerStatusPubSubType> kLearnerStatus{
    "learner_status", qos::kStatus};
inline constexpr TopicSpec<msg::GatewayStatus, msg::GatewayStatusPubSubType> kGatewayStatus{
    "gateway_status", qos::kStatus};
inline constexpr TopicSpec<msg::EstimatorStatus, msg::EstimatorStatusPubSubType> kEstimatorStatus{
    "estimator_status", qos::kStatus};
inline constexpr TopicSpec<msg::GaitStatus, msg::GaitStatusPubSubType> kGaitStatus{
    "gait_status", qos::kStatus};
}  // namespace topics

}  // namespace exo::dds
