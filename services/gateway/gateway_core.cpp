#include "gateway_core.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <variant>

#include "can/bus_load.hpp"

namespace exo::gateway {

void GatewayConfig::validate() const {
  if (joint_count != 1 && joint_count != kMaxJoints) {
    throw std::invalid_argument("joints must be 1 (1-DOF rig) or 4 (HUALEX), got " +
                                std::to_string(joint_count));
  }
  if (node_timeout_ns == 0) throw std::invalid_argument("node_timeout_ms must be > 0");
  if (command_timeout_ns == 0) throw std::invalid_argument("command_timeout_ms must be > 0");
  if (cycle_timeout_ns == 0) throw std::invalid_argument("cycle timeout must be > 0");
  if (cycle_timeout_ns >= node_timeout_ns) {
    throw std::invalid_argument("the cycle timeout must be shorter than node_timeout_ms");
  }
  if (bus_load_window_ns == 0) throw std::invalid_argument("bus-load window must be > 0");
  if (bitrate_bps == 0) throw std::invalid_argument("bit rate must be > 0");
  for (std::size_t joint = 0; joint < joint_count; ++joint) {
    const double limit = torque_limit_Nm[joint];
    if (!(limit > 0) || limit > can::kMaxTorque_Nm) {
      throw std::invalid_argument("torque_limit_nm of joint " + std::to_string(joint) +
                                  " must be > 0 and <= the CAN command frame's range (" +
                                  std::to_string(can::kMaxTorque_Nm) + " N m), got " +
                                  std::to_string(limit));
    }
  }
}

GatewayCore::GatewayCore(const GatewayConfig& config) : config_(config) {
  config_.validate();
  current_.joint_count = static_cast<std::uint32_t>(config_.joint_count);
  // Not measured until the leg's first plantar frame arrives (SensorSample.plantar_pressure).
  current_.plantar_pressure.fill(std::numeric_limits<float>::quiet_NaN());
  for (auto& status : current_.node_status) {
    status = static_cast<std::uint8_t>(can::NodeStatus::kBooting);
  }
}

void GatewayCore::on_frame_received(const can_frame& frame, std::uint64_t now_ns) noexcept {
  ++stats_.frames_received;
  count_bits(frame, now_ns);
  can::DecodedFrame decoded;
  const can::Rejection rejection = decoder_.decode(frame, decoded);
  if (rejection != can::Rejection::kNone) {
    ++stats_.rejected_by_reason[static_cast<std::size_t>(rejection)];
    ++stats_.frames_rejected;
    return;
  }
  ++stats_.frames_accepted;
  switch (decoded.type) {
    case can::FrameType::kJointFeedback:
      handle_feedback(decoded, now_ns);
      break;
    case can::FrameType::kPlantarPressure: {
      const auto& pressure = std::get<can::PlantarPressure>(decoded.payload);
      current_.plantar_pressure[2 * pressure.leg] = static_cast<float>(pressure.heel_counts);
      current_.plantar_pressure[2 * pressure.leg + 1] = static_cast<float>(pressure.toe_counts);
      break;
    }
    case can::FrameType::kImuAcceleration: {
      const auto& acceleration = std::get<can::ImuAcceleration>(decoded.payload);
      if (rate_pending_ && rate_counter_ == acceleration.counter) {
        for (std::size_t axis = 0; axis < 3; ++axis) {
          current_.imu_acceleration_mps2[axis] =
              static_cast<float>(acceleration.acceleration_mps2[axis]);
          current_.imu_angular_rate_radps[axis] = static_cast<float>(pending_rate_[axis]);
        }
        rate_pending_ = false;
      } else {
        if (acceleration_pending_) ++stats_.imu_unpaired;
        acceleration_pending_ = true;
        acceleration_counter_ = acceleration.counter;
        pending_acceleration_ = acceleration.acceleration_mps2;
      }
      break;
    }
    case can::FrameType::kImuAngularRate: {
      const auto& rate = std::get<can::ImuAngularRate>(decoded.payload);
      if (acceleration_pending_ && acceleration_counter_ == rate.counter) {
        for (std::size_t axis = 0; axis < 3; ++axis) {
          current_.imu_acceleration_mps2[axis] = static_cast<float>(pending_acceleration_[axis]);
          current_.imu_angular_rate_radps[axis] = static_cast<float>(rate.angular_rate_radps[axis]);
        }
        acceleration_pending_ = false;
      } else {
        if (rate_pending_) ++stats_.imu_unpaired;
        rate_pending_ = true;
        rate_counter_ = rate.counter;
        pending_rate_ = rate.angular_rate_radps;
      }
      break;
    }
    case can::FrameType::kNodeHeartbeat:
      ++stats_.heartbeats;
      break;
    case can::FrameType::kJointTorqueCommand:
      // Our own frames never come back here (the shell filters them): a second master.
      if (stats_.foreign_command_frames++ == 0) {
        queue_event(GatewayEvent::Kind::kForeignCommand, 0, 0.0, now_ns);
      }
      break;
  }
}

void GatewayCore::handle_feedback(const can::DecodedFrame& decoded, std::uint64_t now_ns) noexcept {
  const auto& feedback = std::get<can::JointFeedback>(decoded.payload);
  const std::size_t node = feedback.node;
  if (node >= config_.joint_count) return;  // a node this rig does not have: ignored
  if (!watchdog_started_) {
    // Nodes that never report are declared missing node_timeout after the first one did.
    watchdog_started_ = true;
    for (NodeState& other : nodes_) other.last_feedback_ns = now_ns;
  }
  NodeState& state = nodes_[node];
  state.last_feedback_ns = now_ns;
  if (!state.seen || state.lost) {
    // Back while others report: its count is checked against theirs (header comment).
    state.resync = state.lost && (alive_mask() & ~(1U << node)) != 0;
    state.seen = true;
    state.lost = false;
    queue_event(GatewayEvent::Kind::kNodeOnline, static_cast<std::uint8_t>(node), 0.0, now_ns);
  }
  if (feedback.status != state.status) {
    state.status = feedback.status;
    queue_event(GatewayEvent::Kind::kNodeStatusChanged, static_cast<std::uint8_t>(node),
                static_cast<double>(feedback.status), now_ns);
  }

  const std::uint32_t bit = 1U << node;
  const std::uint64_t index = frame_sample_index(node, decoded, feedback.status);
  if (index != 0 && (index <= published_index_ || (cycle_open_ && index < cycle_index_))) {
    ++stats_.feedback_frames_late;  // its sample is published (or passed): not a new one
    return;
  }
  if (cycle_open_ && ((cycle_mask_ & bit) != 0 || index != cycle_index_)) {
    close_cycle(false);  // the node's next sample: the open cycle will not complete
  }
  if (!cycle_open_) {
    cycle_open_ = true;
    cycle_start_ns_ = now_ns;
    cycle_mask_ = 0;
    cycle_index_ = index;
    current_.stamp_ns = now_ns;
  }
  cycle_mask_ |= bit;
  cycle_last_frame_ns_ = now_ns;
  current_.encoder_ticks[node] = static_cast<std::int32_t>(feedback.encoder_ticks);
  current_.node_status[node] = static_cast<std::uint8_t>(feedback.status);

  const std::uint32_t expected = expected_mask();
  if ((cycle_mask_ & expected) == expected) close_cycle(false);
}

std::uint64_t GatewayCore::frame_sample_index(std::size_t node, const can::DecodedFrame& decoded,
                                              can::NodeStatus status) noexcept {
  NodeState& state = nodes_[node];
  const std::uint8_t counter = decoded.counter;
  if (!counting_ && status == can::NodeStatus::kBooting) {
    state.last_counter = counter;
    return 0;
  }
  // The others' sample: the one they are assembling, else the next one.
  const std::uint64_t others =
      cycle_open_ && cycle_index_ > published_index_ ? cycle_index_ : published_index_ + 1;
  std::uint64_t index = 1;  // the first sample after boot
  if (state.indexed) {
    const unsigned delta = (counter - state.last_counter) & 0x0FU;
    index = state.index + (delta == 0 ? 16U : delta);
    if (state.resync && others > index + 8) {
      // Back from a silence in which the others went on: it lost whole counter turns.
      index += 16 * ((others - index + 8) / 16);
      ++stats_.sample_index_realignments;
    }
  } else if (counting_) {
    index = others;  // a node first heard after the others left kBooting
  }
  counting_ = true;
  state.indexed = true;
  state.resync = false;
  state.index = index;
  state.last_counter = counter;
  return index;
}

std::uint32_t GatewayCore::expected_mask() const noexcept {
  std::uint32_t mask = 0;
  for (std::size_t node = 0; node < config_.joint_count; ++node) {
    if (!nodes_[node].lost) mask |= 1U << node;
  }
  return mask;
}

std::uint32_t GatewayCore::alive_mask() const noexcept {
  std::uint32_t mask = 0;
  for (std::size_t node = 0; node < config_.joint_count; ++node) {
    if (nodes_[node].seen && !nodes_[node].lost) mask |= 1U << node;
  }
  return mask;
}

void GatewayCore::close_cycle(bool timed_out) noexcept {
  cycle_open_ = false;
  if (timed_out) ++stats_.cycles_timed_out;
  if ((cycle_mask_ & expected_mask()) != expected_mask()) ++stats_.cycles_incomplete;

  SensorSample sample = current_;
  // Plantar values go out once, in the cycle their frame arrived in (SensorSample).
  current_.plantar_pressure.fill(std::numeric_limits<float>::quiet_NaN());
  sample.node_ok_mask = cycle_mask_;
  sample.sample_index = cycle_index_;
  if (cycle_index_ > published_index_) published_index_ = cycle_index_;
  ++stats_.cycles_published;
  SensorSample dropped;
  if (samples_.push_newest(sample, dropped)) {
    ++stats_.samples_dropped;
    if (!samples_drop_reported_) {
      samples_drop_reported_ = true;
      GatewayEvent event;
      event.kind = GatewayEvent::Kind::kSamplesDropped;
      event.value = static_cast<double>(dropped.sample_index);
      event.count = stats_.samples_dropped;
      event.time_ns = sample.stamp_ns;
      queue_event(event);
    }
  }

  // Pairing: the newest cycle is superseded (a re-sent boot sample keeps its record).
  if (!newest_cycle_.valid || newest_cycle_.sample_index != sample.sample_index) {
    if (newest_cycle_.valid && command_seen_) {
      ++stats_.cycles_since_first_command;
      if (!newest_cycle_.commanded) ++stats_.cycles_without_command;
    }
    previous_cycle_ = newest_cycle_;
    newest_cycle_ = CycleRecord{};
    newest_cycle_.valid = true;
    newest_cycle_.sample_index = sample.sample_index;
  }
  newest_cycle_.last_frame_ns = cycle_last_frame_ns_;
  if (command_timed_out_) send_disable(cycle_start_ns_);
}

GatewayCore::CommandVerdict GatewayCore::classify(std::uint64_t index) const noexcept {
  if (frame_index_used_ && index <= last_frame_index_) {
    return index == last_frame_index_ ? CommandVerdict::kDuplicated : CommandVerdict::kStale;
  }
  if (newest_cycle_.valid && index == newest_cycle_.sample_index) {
    return newest_cycle_.answered ? CommandVerdict::kDuplicated : CommandVerdict::kOnTime;
  }
  if (previous_cycle_.valid && index == previous_cycle_.sample_index && !previous_cycle_.answered &&
      !newest_cycle_.answered) {
    return CommandVerdict::kLate;
  }
  return CommandVerdict::kStale;
}

GatewayCore::CommandVerdict GatewayCore::on_command(const CommandRequest& command,
                                                   std::uint64_t now_ns) noexcept {
  ++stats_.commands_received;
  if (command.joint_count != config_.joint_count) {
    ++stats_.commands_rejected_joint_count;
    queue_event(GatewayEvent::Kind::kCommandJointCountRejected, 0,
                static_cast<double>(command.joint_count), now_ns);
    return CommandVerdict::kRejected;
  }
  const CommandVerdict verdict = classify(command.sample_index);
  if (verdict == CommandVerdict::kDuplicated) {
    ++stats_.commands_duplicated;
    // The current cycle went out as a disable frame (command timeout) and this is the controller's
    // answer to it: the controller is back. Nothing is sent (the nodes would reject the repeated
    // counter); the next cycle's command goes out, no disable frame for it.
    if (command_timed_out_ && newest_cycle_.valid &&
        newest_cycle_.sample_index == command.sample_index && !newest_cycle_.commanded) {
      newest_cycle_.commanded = true;
      last_command_ns_ = now_ns;
      command_timed_out_ = false;
      queue_event(GatewayEvent::Kind::kCommandResumed, 0, 0.0, now_ns);
    }
    return verdict;
  }
  if (verdict == CommandVerdict::kStale) {
    ++stats_.commands_stale;
    return verdict;
  }
  CycleRecord& cycle = verdict == CommandVerdict::kOnTime ? newest_cycle_ : previous_cycle_;
  ++(verdict == CommandVerdict::kOnTime ? stats_.commands_on_time : stats_.commands_late);
  command_seen_ = true;
  last_command_ns_ = now_ns;
  if (command_timed_out_) {
    command_timed_out_ = false;
    queue_event(GatewayEvent::Kind::kCommandResumed, 0, 0.0, now_ns);
  }
  const int silent = silent_node();
  if (silent >= 0 && !withholding_) {
    withholding_ = true;
    queue_event(GatewayEvent::Kind::kCommandsWithheld, static_cast<std::uint8_t>(silent), 0.0, now_ns);
  } else if (silent < 0 && withholding_) {
    withholding_ = false;
    queue_event(GatewayEvent::Kind::kCommandsForwarded, 0, 0.0, now_ns);
  }
  can::JointTorqueCommand frame_command;  // all torques 0, every joint disabled
  if (command.enable && !withholding_) {
    // Every joint first: one bad torque rejects the whole command (sent disabled, never clamped).
    GatewayEvent rejection;
    bool rejected = false;
    for (std::size_t joint = 0; joint < config_.joint_count; ++joint) {
      const double torque = command.torque_Nm[joint];
      std::int16_t raw = 0;
      const bool encodable = can::torque_to_raw(torque, raw);  // finite, in the frame's range
      if (encodable && std::abs(torque) <= config_.torque_limit_Nm[joint]) continue;
      ++(encodable ? stats_.torques_over_limit : stats_.joints_disabled_invalid_torque);
      if (!rejected) {
        rejection.kind = encodable ? GatewayEvent::Kind::kTorqueOverLimit
                                   : GatewayEvent::Kind::kCommandRejected;
        rejection.node = static_cast<std::uint8_t>(joint);
        rejection.value = torque;
        rejection.limit = config_.torque_limit_Nm[joint];
      }
      rejected = true;
    }
    if (rejected) {
      ++stats_.commands_rejected_torque;
      const std::size_t kind = rejection.kind == GatewayEvent::Kind::kTorqueOverLimit ? 1 : 0;
      if (!torque_logged_[kind] ||
          now_ns - torque_log_ns_[kind] >= config_.torque_log_interval_ns) {
        torque_logged_[kind] = true;
        torque_log_ns_[kind] = now_ns;
        rejection.time_ns = now_ns;
        rejection.count = stats_.commands_rejected_torque;
        queue_event(rejection);
      }
    } else {
      for (std::size_t joint = 0; joint < config_.joint_count; ++joint) {
        frame_command.torque_Nm[joint] = command.torque_Nm[joint];
        frame_command.enable[joint] = true;
      }
    }
  }
  frame_command.counter = can::command_counter(cycle.sample_index);
  cycle.answered = true;
  cycle.commanded = true;
  frame_index_used_ = true;
  last_frame_index_ = cycle.sample_index;
  std::array<can_frame, can::kLegCount> frames{};
  if (can::encode(frame_command, frames) == can::EncodeStatus::kOk) {
    ++(withholding_ ? stats_.commands_withheld_node_silent : stats_.commands_sent);
    queue_command_frames(frames, cycle.last_frame_ns);
  }
  return verdict;
}

int GatewayCore::silent_node() const noexcept {
  if (!watchdog_started_) return -1;
  for (std::size_t node = 0; node < config_.joint_count; ++node) {
    if (nodes_[node].lost) return static_cast<int>(node);
  }
  return -1;
}

void GatewayCore::send_disable(std::uint64_t now_ns) noexcept {
  (void)now_ns;
  // A disable frame answers the newest cycle like a command would, so its counter never repeats
  // (the nodes would reject it); when that cycle is answered already the next cycle's close sends
  // it (within one sample period while the nodes report).
  if (!newest_cycle_.valid || newest_cycle_.answered ||
      (frame_index_used_ && newest_cycle_.sample_index <= last_frame_index_)) {
    return;
  }
  can::JointTorqueCommand disable;  // all torques 0, every joint disabled (raw -32768 on the bus)
  disable.counter = can::command_counter(newest_cycle_.sample_index);
  newest_cycle_.answered = true;
  frame_index_used_ = true;
  last_frame_index_ = newest_cycle_.sample_index;
  std::array<can_frame, can::kLegCount> frames{};
  if (can::encode(disable, frames) == can::EncodeStatus::kOk) {
    ++stats_.disable_frames_sent;
    queue_command_frames(frames, 0);
  }
}

void GatewayCore::poll(std::uint64_t now_ns) noexcept {
  if (cycle_open_ && now_ns - cycle_start_ns_ >= config_.cycle_timeout_ns) close_cycle(true);

  for (std::size_t node = 0; node < config_.joint_count; ++node) {
    NodeState& state = nodes_[node];
    if (watchdog_started_ && !state.lost &&
        now_ns - state.last_feedback_ns > config_.node_timeout_ns) {
      state.lost = true;
      ++stats_.node_timeouts;
      // Its counter reference is meaningless after a gap this long.
      decoder_.reset_stream(can::joint_feedback_id(node));
      queue_event(GatewayEvent::Kind::kNodeTimeout, static_cast<std::uint8_t>(node),
                  static_cast<double>(now_ns - state.last_feedback_ns) * 1e-6, now_ns);
    }
  }

  // Only after the controller spoke once: before that (startup, lock-step handshake) the nodes
  // are booting or disabled and must not be stepped by frames of ours.
  if (command_seen_ && !command_timed_out_ &&
      now_ns - last_command_ns_ > config_.command_timeout_ns) {
    command_timed_out_ = true;
    ++stats_.command_timeouts;
    queue_event(GatewayEvent::Kind::kCommandTimeout, 0,
                static_cast<double>(now_ns - last_command_ns_) * 1e-6, now_ns);
    send_disable(now_ns);
  }

  if (window_started_ && now_ns - window_start_ns_ >= config_.bus_load_window_ns) {
    const double seconds = static_cast<double>(now_ns - window_start_ns_) * 1e-9;
    stats_.bus_load_percent =
        100.0 * static_cast<double>(window_bits_) / (seconds * config_.bitrate_bps);
    window_start_ns_ = now_ns;
    window_bits_ = 0;
  }
}

void GatewayCore::on_frame_sent(const can_frame& frame, std::uint64_t now_ns) noexcept {
  ++stats_.frames_sent;
  count_bits(frame, now_ns);
  // A cycle is answered when both legs' frames went out (left first, as queued): the latency is
  // measured at the right leg's frame, if the left one of the same command went out before it.
  const bool left = frame.can_id == can::joint_torque_command_id(0);
  const bool right = frame.can_id == can::joint_torque_command_id(1);
  const std::uint64_t left_sent_cycle_ns = left_sent_cycle_ns_;
  left_sent_cycle_ns_ = left ? in_flight_cycle_ns_ : 0;
  if (right && in_flight_cycle_ns_ != 0 && left_sent_cycle_ns == in_flight_cycle_ns_) {
    const std::uint64_t latency_ns =
        now_ns > in_flight_cycle_ns_ ? now_ns - in_flight_cycle_ns_ : 0;
    ++stats_.latency_histogram[metrics::latency_bin(latency_ns)];
    ++stats_.latency_samples;
    if (latency_ns > stats_.latency_max_ns) stats_.latency_max_ns = latency_ns;
  }
  in_flight_cycle_ns_ = 0;
}

void GatewayCore::count_bits(const can_frame& frame, std::uint64_t now_ns) noexcept {
  if (!window_started_) {
    window_started_ = true;
    window_start_ns_ = now_ns;
  }
  const bool extended = (frame.can_id & CAN_EFF_FLAG) != 0;
  const std::uint8_t dlc = frame.len > CAN_MAX_DLEN ? CAN_MAX_DLEN : frame.len;
  window_bits_ += can::worst_case_frame_bits(dlc, extended);
}

void GatewayCore::queue_event(GatewayEvent::Kind kind, std::uint8_t node, double value,
                              std::uint64_t time_ns) noexcept {
  GatewayEvent event;
  event.kind = kind;
  event.node = node;
  event.value = value;
  event.time_ns = time_ns;
  queue_event(event);
}

void GatewayCore::queue_event(const GatewayEvent& event) noexcept {
  if (!events_.push(event)) ++stats_.events_dropped;
}

void GatewayCore::queue_frame(const can_frame& frame, std::uint64_t answered_cycle_ns) noexcept {
  if (!frames_.push({frame, answered_cycle_ns})) ++stats_.outputs_dropped;
}

void GatewayCore::queue_command_frames(const std::array<can_frame, can::kLegCount>& frames,
                                       std::uint64_t answered_cycle_ns) noexcept {
  // Both or neither: half a command would leave one leg on its last torque until its watchdog.
  if (frames_.size + frames.size() > frames_.items.size()) {
    stats_.outputs_dropped += frames.size();
    return;
  }
  for (const can_frame& frame : frames) queue_frame(frame, answered_cycle_ns);
}

bool GatewayCore::take_sample(SensorSample& out) noexcept {
  if (samples_.pop(out)) return true;
  samples_drop_reported_ = false;  // drained: the next overflow is a new burst
  return false;
}
bool GatewayCore::take_frame_to_send(can_frame& out) noexcept {
  OutFrame item{};
  if (!frames_.pop(item)) return false;
  out = item.frame;
  in_flight_cycle_ns_ = item.answered_cycle_ns;
  return true;
}
bool GatewayCore::take_event(GatewayEvent& out) noexcept { return events_.pop(out); }

GatewayStatistics GatewayCore::statistics() const noexcept {
  GatewayStatistics stats = stats_;
  stats.node_ok_mask = alive_mask();
  return stats;
}

std::uint64_t GatewayCore::cycle_deadline_ns() const noexcept {
  return cycle_open_ ? cycle_start_ns_ + config_.cycle_timeout_ns : 0;
}

const char* to_string(GatewayEvent::Kind kind) noexcept {
  switch (kind) {
    case GatewayEvent::Kind::kNodeOnline:
      return "node online";
    case GatewayEvent::Kind::kNodeTimeout:
      return "node timeout";
    case GatewayEvent::Kind::kCommandRejected:
      return "command rejected, sent disabled: invalid torque";
    case GatewayEvent::Kind::kTorqueOverLimit:
      return "command rejected, sent disabled: torque beyond the joint's limit";
    case GatewayEvent::Kind::kCommandTimeout:
      return "controller command timeout: sending enable=false";
    case GatewayEvent::Kind::kCommandResumed:
      return "controller commands resumed";
    case GatewayEvent::Kind::kCommandsWithheld:
      return "a node is silent: controller commands withheld, sending enable=false";
    case GatewayEvent::Kind::kCommandsForwarded:
      return "every node reports again: controller commands forwarded";
    case GatewayEvent::Kind::kForeignCommand:
      return "torque commands from another sender on the bus";
    case GatewayEvent::Kind::kNodeStatusChanged:
      return "node status changed";
    case GatewayEvent::Kind::kSamplesDropped:
      return "sample queue full: the oldest samples dropped for the newest";
    case GatewayEvent::Kind::kCommandWriterBound:
      return "joint_command bound to controller writer";
    case GatewayEvent::Kind::kCommandWriterForeign:
      return "joint_command from a second writer rejected: commands are taken from the bound "
             "controller writer only, until it is gone";
    case GatewayEvent::Kind::kCommandWriterRebound:
      return "the bound controller writer is gone: joint_command now bound to writer";
    case GatewayEvent::Kind::kCommandJointCountRejected:
      return "command rejected: joint_count is not the rig's, not forwarded";
  }
  return "unknown event";
}

}  // namespace exo::gateway
