#include "nodes/node_emulator.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <variant>

#include "estimation/absolute_encoder.hpp"

namespace exo::sim {

NodeTiming parse_node_timing(const char* name) {
  const std::string text = name == nullptr ? "" : name;
  if (text == "realtime") return NodeTiming::kRealtime;
  if (text == "lockstep") return NodeTiming::kLockstep;
  throw std::invalid_argument("unknown mode '" + text + "' (expected realtime or lockstep)");
}

const char* to_string(NodeTiming timing) {
  return timing == NodeTiming::kRealtime ? "realtime" : "lockstep";
}

NodeEmulator::NodeEmulator(NodePlant& plant, const NodeEmulatorConfig& config)
    : plant_(plant), config_(config), joints_(static_cast<std::size_t>(plant.joint_count())) {
  if (joints_ != 1 && joints_ != can::kJointCount) {
    throw std::invalid_argument("a node plant must have 1 or 4 joints, got " +
                                std::to_string(joints_));
  }
  if (!(config_.control_period_s > 0.0) || config_.command_timeout_ticks == 0 ||
      config_.boot_resend_ticks == 0 || config_.slow_frame_period_samples == 0 ||
      config_.imu_period_samples == 0 || config_.heartbeat_period == 0) {
    throw std::invalid_argument(
        "node emulator: control period, command timeout, boot re-send, plantar, IMU and heartbeat "
        "periods must all be > 0");
  }
  status_.fill(can::NodeStatus::kBooting);
}

void NodeEmulator::on_frame(const can_frame& frame) noexcept {
  const canid_t id = frame.can_id & CAN_SFF_MASK;
  if (!can::is_joint_torque_command_id(id)) return;  // other nodes' traffic
  // The rig has no right leg: no node of this plant listens to 0x011.
  if (id - can::kJointTorqueCommandBaseId >= legs()) return;
  // Real time: the rolling-counter check (a repeated, replayed or stale command is rejected).
  // Lock-step: the frame checks without counter tracking, then only the answer to the sample the
  // nodes sent last is used (its counter is that sample index's low 8 bits): a stronger check
  // than the rolling counter, and one that an early, late or foreign frame cannot desynchronise.
  const bool lockstep = config_.timing == NodeTiming::kLockstep;
  can::DecodedFrame decoded;
  const can::Rejection rejection =
      lockstep ? can::decode(frame, decoded) : decoder_.decode(frame, decoded);
  if (rejection != can::Rejection::kNone) {
    ++stats_.commands_rejected[static_cast<std::size_t>(rejection)];
    ++stats_.commands_rejected_total;
    return;
  }
  ++stats_.commands_received;
  const auto& command = std::get<can::LegTorqueCommand>(decoded.payload);
  if (lockstep && !can::command_answers(command.counter, sample_index_)) {
    ++stats_.commands_not_current;
    return;
  }
  const std::size_t leg = command.leg;
  if (has_new_command_[leg]) ++stats_.commands_superseded;
  newest_[leg] = command;
  has_new_command_[leg] = true;
  ticks_since_command_[leg] = 0;
}

void NodeEmulator::step_with(
    const std::array<const can::LegTorqueCommand*, can::kLegCount>& commands,
    const std::array<bool, can::kLegCount>& fresh) {
  applied_.fill(0.0);
  for (std::size_t joint = 0; joint < joints_; ++joint) {
    const can::LegTorqueCommand* command = commands[can::command_leg(joint)];
    const std::size_t slot = can::command_slot(joint);
    if (command == nullptr) {
      status_[joint] = can::NodeStatus::kCommandTimeout;
    } else if (command->enable[slot]) {
      applied_[joint] = command->torque_Nm[slot];
      status_[joint] = can::NodeStatus::kActive;
    } else {
      status_[joint] = can::NodeStatus::kDisabled;  // enable clear: hold zero torque
    }
  }
  for (std::size_t leg = 0; leg < legs(); ++leg) {
    if (commands[leg] != nullptr && fresh[leg]) ++stats_.commands_applied;
  }
  plant_.step(applied_, config_.control_period_s);
  ++sample_index_;
  ++stats_.steps;
}

NodeEmulator::Outcome NodeEmulator::start() {
  emit_sample(0);  // 0: every periodic frame is due
  return Outcome::kBootFrames;
}

NodeEmulator::Outcome NodeEmulator::realtime_tick() {
  bool any_new = false;
  for (std::size_t leg = 0; leg < legs(); ++leg) any_new = any_new || has_new_command_[leg];
  if (!started_) {
    if (!any_new) {
      ++stats_.boot_resends;
      emit_sample(emissions_);
      return Outcome::kBootFrames;
    }
    started_ = true;
  }
  std::array<const can::LegTorqueCommand*, can::kLegCount> commands{};
  std::array<bool, can::kLegCount> fresh{};
  bool any_timed_out_before = false, any_timed_out = false;
  for (std::size_t leg = 0; leg < legs(); ++leg) {
    any_timed_out_before = any_timed_out_before || timed_out_[leg];
    if (has_new_command_[leg]) {
      has_new_command_[leg] = false;
      timed_out_[leg] = false;
      commands[leg] = &newest_[leg];
      fresh[leg] = true;
    } else if (++ticks_since_command_[leg] < config_.command_timeout_ticks && !timed_out_[leg]) {
      commands[leg] = &newest_[leg];  // hold the newest valid command between arrivals
    } else {
      timed_out_[leg] = true;
      any_timed_out = true;
    }
  }
  if (any_timed_out) {
    if (!any_timed_out_before) ++stats_.command_timeouts;
    ++stats_.timeout_ticks;
  }
  step_with(commands, fresh);
  emit_sample(sample_index_);
  return Outcome::kStepped;
}

NodeEmulator::Outcome NodeEmulator::lockstep_poll(bool resend_due) {
  bool all_new = true;
  for (std::size_t leg = 0; leg < legs(); ++leg) all_new = all_new && has_new_command_[leg];
  if (all_new) {
    started_ = true;
    std::array<const can::LegTorqueCommand*, can::kLegCount> commands{};
    std::array<bool, can::kLegCount> fresh{};
    for (std::size_t leg = 0; leg < legs(); ++leg) {
      commands[leg] = &newest_[leg];
      fresh[leg] = true;
    }
    has_new_command_.fill(false);  // the other leg's frame (the rig's right leg) answered it too
    step_with(commands, fresh);
    emit_sample(sample_index_);
    return Outcome::kStepped;
  }
  if (!started_ && resend_due) {
    ++stats_.boot_resends;
    emit_sample(0);  // 0: every periodic frame is due
    return Outcome::kBootFrames;
  }
  return Outcome::kNothing;
}

void NodeEmulator::emit_sample(std::uint64_t count) {
  const bool plantar_due = count % config_.slow_frame_period_samples == 0;
  const bool imu_due = count % config_.imu_period_samples == 0;
  const NodeSensorReadings readings = plant_.sense();
  can_frame frame{};
  for (std::size_t joint = 0; joint < joints_; ++joint) {
    can::JointFeedback feedback;
    feedback.node = static_cast<std::uint8_t>(joint);
    // The frame's 19-bit scale, whatever the encoder resolves (can/protocol.hpp); -1: a reading
    // no such encoder gives, not sent.
    const std::int32_t sent =
        estimation::to_feedback_ticks(readings.encoder_ticks[joint], readings.encoder_bits);
    feedback.encoder_ticks = sent < 0 ? 0U : static_cast<std::uint32_t>(sent);
    feedback.status = status_[joint];
    feedback.counter = feedback_counter_[joint];
    feedback_counter_[joint] = static_cast<std::uint8_t>((feedback_counter_[joint] + 1) & 0x0FU);
    if (sent < 0 || can::encode(feedback, frame) != can::EncodeStatus::kOk) {
      ++stats_.encode_failures;
    } else {
      queue(frame);
    }
  }
  if (plantar_due) {
    for (std::size_t leg = 0; leg < can::kLegCount; ++leg) {
      can::PlantarPressure pressure;
      pressure.leg = static_cast<std::uint8_t>(leg);
      pressure.heel_counts = readings.plantar_counts[2 * leg];
      pressure.toe_counts = readings.plantar_counts[2 * leg + 1];
      pressure.counter = plantar_counter_[leg];
      plantar_counter_[leg] = static_cast<std::uint8_t>((plantar_counter_[leg] + 1) & 0x0FU);
      if (can::encode(pressure, frame) == can::EncodeStatus::kOk) {
        queue(frame);
      } else {
        ++stats_.encode_failures;
      }
    }
  }
  if (imu_due) {
    // Both IMU frames of one sample share a counter so the gateway can pair them.
    const can::ImuAcceleration acceleration{readings.imu_acceleration_m_s2, imu_counter_};
    const can::ImuAngularRate rate{readings.imu_angular_rate_rad_s, imu_counter_};
    imu_counter_ = static_cast<std::uint8_t>((imu_counter_ + 1) & 0x0FU);
    can_frame rate_frame{};
    if (can::encode(acceleration, frame) == can::EncodeStatus::kOk &&
        can::encode(rate, rate_frame) == can::EncodeStatus::kOk) {
      queue(frame);
      queue(rate_frame);
    } else {
      ++stats_.encode_failures;
    }
  }
  if (emissions_ % config_.heartbeat_period == 0) {
    for (std::size_t joint = 0; joint < joints_; ++joint) {
      can::NodeHeartbeat heartbeat;
      heartbeat.node = static_cast<std::uint8_t>(joint);
      heartbeat.status = status_[joint];
      heartbeat.fault_flags = status_[joint] == can::NodeStatus::kCommandTimeout
                                  ? static_cast<std::uint8_t>(can::kFaultCommandTimeout)
                                  : 0;
      heartbeat.temperature_degC = 35;  // a hydraulic valve driver at working temperature
      heartbeat.supply_voltage_V = 48.0;
      heartbeat.counter = heartbeat_counter_[joint];
      heartbeat_counter_[joint] = static_cast<std::uint8_t>((heartbeat_counter_[joint] + 1) & 0x0FU);
      if (can::encode(heartbeat, frame) == can::EncodeStatus::kOk) {
        queue(frame);
      } else {
        ++stats_.encode_failures;
      }
    }
  }
  ++emissions_;
}

void NodeEmulator::queue(const can_frame& frame) noexcept {
  if (queue_size_ == kMaxQueued) return;  // cannot happen: one emission is at most 12 frames
  queue_[(queue_head_ + queue_size_) % kMaxQueued] = frame;
  ++queue_size_;
  ++stats_.frames_queued;
}

bool NodeEmulator::take_frame(can_frame& out) noexcept {
  if (queue_size_ == 0) return false;
  out = queue_[queue_head_];
  queue_head_ = (queue_head_ + 1) % kMaxQueued;
  --queue_size_;
  return true;
}

}  // namespace exo::sim
