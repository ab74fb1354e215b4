#pragma once
// The node controllers as exo-sim-nodes emulates them on the bus: a NodePlant behind one node per
// joint. Pure logic (no clock, no socket): the shell calls realtime_tick() every 1 ms, or
// lockstep_poll() whenever a frame arrived or the boot re-send period elapsed, and sends the
// frames it queues.
//
// Per plant sample: one JointFeedback frame per joint (ticks, status, counter); every 10th sample
// the plantar frames of both legs and the IMU pair (same counter); every 100th emission a
// heartbeat per node (10 Hz in real time).
//
// Start-up (both modes). Until the first valid command frame arrives the nodes report kBooting
// and the plant does not move: the frames of sample 0 are re-sent (every tick in real time, every
// boot_resend_ticks in lock-step) with advancing counters, so the gateway's counter checks and
// watchdog stay happy. The first command is applied to sample 0, so plant sample k is always "k
// commands applied" and its frames carry sample index k in both modes: the gateway derives the
// same number from the counters and SimTruth.sample_index uses it too.
//
// Commands come as one frame per leg (0x010 joints 0-1, 0x011 joints 2-3); the rig's single
// joint is joint 0, so it needs only the left leg's frame.
// Real time: each tick applies, per leg, the newest valid command frame (joint disabled ->
// 0 N m), steps the plant, sends the new sample. A frame is valid when it passes the rolling
// counter check of its leg's stream (8-bit counter, can::kCommandCounterMaxDelta): a repeated,
// replayed or held-back frame is behind the last one accepted and is rejected. Node watchdog, per
// leg: no valid frame for command_timeout_ticks -> zero torque on that leg's joints, status
// kCommandTimeout (counted once per episode: from no leg timed out to some leg timed out).
// Lock-step: after sending sample k the nodes wait for the valid command frames that answer it
// (counter == can::command_counter(k)) for every leg they have, apply them, step, send sample
// k + 1; other commands (a replay, a late or early frame) are counted (commands_not_current) and
// ignored. Deterministic: nothing depends on arrival times or on arrival order.
#include <linux/can.h>

#include <array>
#include <cstddef>
#include <cstdint>

#include "can/frame_decoder.hpp"
#include "can/protocol.hpp"
#include "nodes/node_plant.hpp"

namespace exo::sim {

enum class NodeTiming { kRealtime, kLockstep };
NodeTiming parse_node_timing(const char* name);  // "realtime" | "lockstep", else throws
const char* to_string(NodeTiming timing);

struct NodeEmulatorConfig {
  NodeTiming timing = NodeTiming::kRealtime;
  double control_period_s = 0.001;
  std::uint32_t command_timeout_ticks = 20;   // real time: node watchdog
  std::uint32_t boot_resend_ticks = 10;       // lock-step: re-send sample 0 this often
  std::uint32_t slow_frame_period_samples = 10;  // plantar: 100 Hz
  std::uint32_t imu_period_samples = 20;         // backpack IMU: 50 Hz (the CAN budget)
  std::uint32_t heartbeat_period = 100;         // emissions between heartbeats: 10 Hz
};

struct NodeEmulatorStatistics {
  std::uint64_t steps = 0;               // plant samples advanced
  std::uint64_t commands_applied = 0;    // valid command frames (one per leg) used for a step
  std::uint64_t commands_superseded = 0;  // valid frames replaced by a newer one before use
  std::uint64_t commands_received = 0;   // valid command frames
  std::uint64_t commands_not_current = 0;  // lock-step: valid, but not answering the current sample
  std::array<std::uint64_t, can::kRejectionCount> commands_rejected{};  // by reason
  std::uint64_t commands_rejected_total = 0;
  std::uint64_t command_timeouts = 0;    // real time: watchdog episodes
  std::uint64_t timeout_ticks = 0;       // real time: steps taken with zero torque by timeout
  std::uint64_t boot_resends = 0;        // emissions of sample 0 while booting
  std::uint64_t frames_queued = 0;
  std::uint64_t encode_failures = 0;     // a reading outside the protocol's range: not sent
};

class NodeEmulator {
 public:
  // The plant must outlive the emulator. Throws std::invalid_argument for a bad configuration.
  NodeEmulator(NodePlant& plant, const NodeEmulatorConfig& config);

  // Every frame from the bus (other senders'); only torque commands are used.
  void on_frame(const can_frame& frame) noexcept;

  enum class Outcome : std::uint8_t {
    kNothing,     // nothing sent (lock-step: still waiting)
    kBootFrames,  // sample 0 (re-)sent with status kBooting
    kStepped,     // the plant advanced one sample and its frames are queued
  };
  // Real time: once per control period.
  Outcome realtime_tick();
  // Lock-step: after a frame arrived (on_frame) or when `resend_due` (boot_resend_ticks passed
  // since the last boot emission; see boot_resend_ticks()).
  Outcome lockstep_poll(bool resend_due);
  // The first emission of sample 0 (both modes: call once at start).
  Outcome start();

  bool take_frame(can_frame& out) noexcept;

  bool started() const noexcept { return started_; }  // the first command arrived
  std::uint64_t sample_index() const noexcept { return sample_index_; }
  const NodeEmulatorStatistics& statistics() const noexcept { return stats_; }
  const NodeEmulatorConfig& config() const noexcept { return config_; }
  // The torques applied at the last step (after the disabled joints and the watchdog).
  const std::array<double, kMaxNodeJoints>& applied_torque() const noexcept { return applied_; }
  can::NodeStatus joint_status(std::size_t joint) const noexcept { return status_[joint]; }

 private:
  // Per leg: the frame to apply (nullptr: that leg's watchdog tripped) and whether it is new.
  void step_with(const std::array<const can::LegTorqueCommand*, can::kLegCount>& commands,
                 const std::array<bool, can::kLegCount>& fresh);
  std::size_t legs() const noexcept { return (joints_ + 1) / can::kJointsPerLeg; }
  // The frames of one sample; `count` (sample or emission index) says which periodic ones are due.
  void emit_sample(std::uint64_t count);
  void queue(const can_frame& frame) noexcept;

  NodePlant& plant_;
  NodeEmulatorConfig config_;
  std::size_t joints_;
  can::FrameDecoder decoder_;

  bool started_ = false;
  std::array<bool, can::kLegCount> has_new_command_{};
  std::array<can::LegTorqueCommand, can::kLegCount> newest_{};
  std::array<std::uint64_t, can::kLegCount> ticks_since_command_{};
  std::array<bool, can::kLegCount> timed_out_{};

  std::uint64_t sample_index_ = 0;
  std::uint64_t emissions_ = 0;
  std::array<can::NodeStatus, kMaxNodeJoints> status_{};
  std::array<double, kMaxNodeJoints> applied_{};
  std::array<std::uint8_t, can::kJointCount> feedback_counter_{};
  std::array<std::uint8_t, can::kLegCount> plantar_counter_{};
  std::uint8_t imu_counter_ = 0;
  std::array<std::uint8_t, can::kJointCount> heartbeat_counter_{};

  static constexpr std::size_t kMaxQueued = 16;  // one emission is at most 12 frames
  std::array<can_frame, kMaxQueued> queue_{};
  std::size_t queue_head_ = 0, queue_size_ = 0;
  NodeEmulatorStatistics stats_;
};

}  // namespace exo::sim
