#pragma once
// The gateway's pure core: CAN frames of the node controllers in, one sensor sample per node
// sample cycle out; controller commands in, the two per-leg torque frames out. No clocks, threads,
// sockets or DDS: the shell (main.cpp) passes the time of every event in nanoseconds
// (CLOCK_MONOTONIC there, anything monotonic in tests) and drains the output queues.
//
// Cycle assembly. Every node sends one feedback frame per sample period (1 ms). A cycle opens with
// the first feedback frame after the previous cycle closed and closes when
//   - every node the watchdog has not declared lost has contributed a frame (the normal case;
//     at start-up every configured node is expected until node_timeout has passed), or
//   - a node that already contributed sends again (its next sample: the cycle is over), or
//   - cycle_timeout has passed since it opened (a frame was lost or is late).
// The sample carries the nodes that contributed in node_ok_mask; others keep their last values.
//
// sample_index. The node sample period count since the nodes left kBooting, from the 4-bit rolling
// counters, not from arrival times, so it is the nodes' clock in real-time and lock-step runs
// alike (and the index exo-sim-nodes puts in SimTruth). Cycles whose nodes all still boot carry 0.
// Every node keeps its own index: its first frame that is not kBooting is sample 1 (the nodes
// leave kBooting together, at the first command), and each later frame adds its counter delta
// to the node's last frame (mod 16, 0 taken as 16), across a gateway stall and a watchdog timeout
// alike: frames the gateway reads late in a burst still step by 1, lost frames by 1 + the lost.
// A cycle holds the frames of one index: a frame of a later index closes the open cycle, a frame
// of an index already published (or older than the open cycle's) is late: counted in
// feedback_frames_late and dropped (the watchdog still sees it), so no index is published twice
// and the published index only grows. A node that comes back from a watchdog timeout while other
// nodes reported keeps its counter delta unless that leaves it 9 or more samples behind the
// others (the open cycle's index, else the next one): then whole counter turns are added, the
// nearest to theirs (counted in sample_index_realignments); its counter alone cannot tell 16
// lost frames from none. A node first heard after the others left kBooting takes their index.
// Limits: a gap of 16 or more frames in which every node is silent (a bus outage, not a stall:
// a stall loses nothing) is counted as its counter delta, short by a multiple of 16; a gateway
// started (or restarted) after the nodes left kBooting counts from its own first frame. Neither
// can be seen from a 4-bit counter; arrival times cannot tell them either, because a stalled
// gateway reads frames of many periods at once and emulated nodes do not sample while stalled.
//
// Command pairing. Every controller command names the sample it answers (JointCommand.sample_index,
// the cycle's sample_index). The core keeps the newest two published cycles and forwards a command
// only if it answers one of them and is newer than every command already sent:
//   - the newest cycle: on time;
//   - the previous cycle while the newest is unanswered: late (the controller missed a cycle);
//   - a cycle already answered: duplicated, dropped (the nodes would reject the repeated counter);
//   - anything else (older, unknown, from the future): stale, dropped.
// A forwarded command goes out as both legs' frames (left 0x010, then right 0x011, queued together
// or not at all), both with the low 8 bits of that sample index as counter (can::command_counter).
// End-to-end latency per forwarded command: from the arrival of the answered cycle's last feedback
// frame to the moment the shell put the second (right leg's) frame of it on the bus, the left one
// having gone out before it (on_frame_sent): a cycle is answered when both frames went out. In a
// fixed histogram. A
// cycle that the next cycle closed before any command answered it counts as a cycle without
// command (from the first forwarded command on). The command watchdog counts forwarded commands
// only: a controller that sends only stale commands is a silent controller.
//
// A silent node stops the commands. While any configured node is declared lost (node_timeout,
// including a node that never reported), a command that would be forwarded goes out as an
// enable=false command (both frames) with zero torque for every joint instead (same counter: it
// answers the same cycle), counted in commands_withheld_node_silent: the other joints must not push
// against a joint whose node no longer reports. Forwarding resumes at the first command after every
// node reports again.
//
// Command validation (a buggy or compromised controller). A command whose joint_count is not
// the rig's (0, above it, or below it) is rejected whole: counted in
// commands_rejected_joint_count, logged (kCommandJointCountRejected), nothing is queued and the
// cycle stays unanswered (the nodes get no frame for it; the command watchdog counts forwarded
// commands only, so a controller sending only such commands is a silent one: enable=false after
// command_timeout). An enabled command with any joint's torque NaN, infinite, beyond the
// protocol's range or beyond that joint's torque_limit_Nm (the plant's actuator limit; never
// clamped) is rejected whole too, but answered: it goes out as an enable=false command with zero
// torque for every joint (the cycle is answered, like a withheld command: the other joints must
// not go on alone with torques of a controller that computed a bad one). Counted per joint
// (joints_disabled_invalid_torque: non-finite or beyond the protocol; torques_over_limit: finite,
// beyond the plant's limit) and per command (commands_rejected_torque); logged rate-limited:
// kCommandRejected / kTorqueOverLimit (by the command's first bad joint) for the first rejected
// command of each kind and then at most one per kind per torque_log_interval_ns
// (GatewayEvent::count: the rejected commands so far, both kinds). Commands answering
// no current cycle are stale or duplicated (see "Command pairing").
#include <linux/can.h>

#include <array>
#include <cstddef>
#include <cstdint>

#include "can/frame_decoder.hpp"
#include "can/protocol.hpp"
#include "metrics/latency_histogram.hpp"

namespace exo::gateway {

constexpr std::size_t kMaxJoints = can::kJointCount;

struct GatewayConfig {
  std::size_t joint_count = 4;                       // 1 (rig: node 0 only) or 4 (HUALEX)
  std::uint64_t node_timeout_ns = 10'000'000;        // node silent this long -> not ok
  std::uint64_t command_timeout_ns = 20'000'000;     // controller silent this long -> disable
  std::uint64_t cycle_timeout_ns = 1'500'000;        // wait for a cycle's missing frames
  std::uint64_t bus_load_window_ns = 1'000'000'000;  // bus-load measurement window
  std::uint32_t bitrate_bps = can::kBitrate_bps;
  // Per joint, |torque| allowed in a command (N m): the plant's actuator limit. Each configured
  // joint's must be > 0 and within the protocol's +-can::kMaxTorque_Nm; joints beyond
  // joint_count are ignored.
  std::array<double, kMaxJoints> torque_limit_Nm{can::kMaxTorque_Nm, can::kMaxTorque_Nm,
                                                 can::kMaxTorque_Nm, can::kMaxTorque_Nm};
  std::uint64_t torque_log_interval_ns = 1'000'000'000;  // bad-torque events: at most one per

  // Throws std::invalid_argument naming the bad value.
  void validate() const;
};

// One assembled node sample cycle (the shell turns it into an exo::msg::SensorFrame).
struct SensorSample {
  std::uint64_t stamp_ns = 0;  // arrival of the cycle's first frame
  std::uint32_t joint_count = 0;
  std::array<std::int32_t, kMaxJoints> encoder_ticks{};
  // Left heel, left toe, right heel, right toe (counts) of the plantar frame that arrived since
  // the previous cycle was published; NaN for a leg none arrived from (the frames come at 100 Hz:
  // 9 cycles in 10; and before the first). NaN is "not measured in this cycle": repeating the
  // newest value instead made the gait classifier count it as a measured change of 0
  // (gait::GaitPhaseClassifier).
  std::array<float, 4> plantar_pressure{};
  std::array<float, 3> imu_acceleration_mps2{};
  std::array<float, 3> imu_angular_rate_radps{};
  std::uint32_t node_ok_mask = 0;  // bit i: node i's feedback frame is part of this cycle
  std::array<std::uint8_t, kMaxJoints> node_status{};  // can::NodeStatus of the last feedback
  std::uint64_t sample_index = 0;
};

// What the controller asked for (from exo::msg::JointCommand).
struct CommandRequest {
  std::uint32_t joint_count = 0;
  std::array<double, kMaxJoints> torque_Nm{};
  bool enable = false;
  std::uint64_t sample_index = 0;
};

// Things the shell logs. Queued by the core, at most once per transition.
struct GatewayEvent {
  enum class Kind : std::uint8_t {
    kNodeOnline,          // first valid feedback of a node, or back after a timeout
    kNodeTimeout,         // node silent for longer than node_timeout
    kCommandRejected,     // a joint's torque was non-finite or beyond the protocol: sent disabled
    kCommandTimeout,      // controller silent: sending enable=false frames
    kCommandResumed,      // controller commands again
    kCommandsWithheld,    // a node is silent: commands go out as enable=false (node: the silent one)
    kCommandsForwarded,   // every node reports again: commands are forwarded again
    kForeignCommand,      // another sender put torque commands on the bus (first one only)
    kNodeStatusChanged,   // a node's reported status changed
    // Posted by the shell (dds::WriterBinding on joint_command), with the writer's GUID:
    kCommandWriterBound,    // the first controller writer heard
    kCommandWriterForeign,  // the first command of another writer (rejected)
    kCommandWriterRebound,  // the bound writer was gone: this one is bound now
    kCommandJointCountRejected,  // a command's joint_count is not the rig's (value: it): dropped
    kTorqueOverLimit,  // a joint's torque (value) beyond its limit (limit): sent disabled
    // The sample queue was full: its oldest sample (index: value) dropped for a newer one. Once
    // per burst (the first drop after take_sample() emptied the queue); count: dropped so far.
    kSamplesDropped,
  };
  Kind kind = Kind::kNodeOnline;
  std::uint8_t node = 0;   // node / joint index where it applies
  double value = 0.0;      // rejected torque, silence in ms, or the new status
  std::uint64_t time_ns = 0;
  std::array<std::uint8_t, 16> writer{};  // the kCommandWriter* events
  double limit = 0.0;      // kTorqueOverLimit: the joint's limit
  std::uint64_t count = 0;  // kCommandRejected, kTorqueOverLimit: commands rejected so far;
                            // kSamplesDropped: samples dropped so far
};

struct GatewayStatistics {
  std::uint64_t frames_received = 0;  // every frame seen on the bus (accepted or rejected)
  std::uint64_t frames_accepted = 0;
  std::uint64_t frames_sent = 0;
  std::array<std::uint64_t, can::kRejectionCount> rejected_by_reason{};
  std::uint64_t frames_rejected = 0;
  std::uint64_t cycles_published = 0;   // closed and queued (samples_dropped of them dropped since)
  std::uint64_t cycles_incomplete = 0;  // published with at least one alive node missing
  std::uint64_t cycles_timed_out = 0;   // closed by cycle_timeout
  std::uint64_t feedback_frames_late = 0;       // of a sample already published: dropped
  std::uint64_t sample_index_realignments = 0;  // a node came back 9+ behind: turns added
  std::uint64_t node_timeouts = 0;             // transitions to not ok
  std::uint64_t commands_received = 0;
  std::uint64_t commands_sent = 0;
  std::uint64_t joints_disabled_invalid_torque = 0;  // non-finite / out-of-range torques
  std::uint64_t command_timeouts = 0;                // transitions into the command timeout
  std::uint64_t disable_frames_sent = 0;  // enable=false commands (2 frames each) in a timeout
  std::uint64_t commands_withheld_node_silent = 0;   // sent as enable=false: a node was silent
  std::uint64_t foreign_command_frames = 0;          // torque commands of another sender
  std::uint64_t imu_unpaired = 0;     // an IMU half replaced before its partner arrived
  std::uint64_t heartbeats = 0;
  std::uint64_t events_dropped = 0;   // event queue full (the shell did not drain it)
  std::uint64_t outputs_dropped = 0;  // frame queue full (command frames not sent)
  // Sample queue full (the shell did not drain it, e.g. after a stall it reads the bus backlog
  // in one burst): the oldest sample is dropped for the newest, which a control loop wants.
  std::uint64_t samples_dropped = 0;
  double bus_load_percent = 0.0;      // of the last complete window
  std::uint32_t node_ok_mask = 0;     // watchdog view: bit i, node i alive

  // Command pairing (see the header comment).
  std::uint64_t commands_on_time = 0;
  std::uint64_t commands_late = 0;
  std::uint64_t commands_duplicated = 0;
  std::uint64_t commands_stale = 0;
  std::uint64_t cycles_without_command = 0;
  std::uint64_t cycles_since_first_command = 0;  // cycles published after the first forwarded one
  metrics::LatencyHistogram latency_histogram{};  // metrics/latency_histogram.hpp
  std::uint64_t latency_samples = 0;
  std::uint64_t latency_max_ns = 0;

  std::uint64_t commands_rejected_joint_count = 0;  // joint_count not the rig's: dropped
  std::uint64_t torques_over_limit = 0;        // finite joint torques beyond torque_limit_Nm
  std::uint64_t commands_rejected_torque = 0;  // sent disabled for a bad torque (any kind)
};


class GatewayCore {
 public:
  // Throws std::invalid_argument for a bad configuration. Allocates only here.
  explicit GatewayCore(const GatewayConfig& config);

  // Every frame seen on the bus except the gateway's own (those go to on_frame_sent).
  void on_frame_received(const can_frame& frame, std::uint64_t now_ns) noexcept;
  // Every frame the shell actually put on the bus (counts toward bus load and frames_sent).
  void on_frame_sent(const can_frame& frame, std::uint64_t now_ns) noexcept;

  // A controller command: queues the two torque command frames if it answers a current cycle (see
  // "Command pairing"). Returns what became of it.
  // kRejected: malformed (joint_count not the rig's), dropped before pairing.
  enum class CommandVerdict : std::uint8_t { kOnTime, kLate, kDuplicated, kStale, kRejected };
  CommandVerdict on_command(const CommandRequest& command, std::uint64_t now_ns) noexcept;

  // Timeouts: open cycle, node watchdog, command watchdog, bus-load window. Call it at least
  // every few hundred microseconds and whenever the shell wakes up.
  void poll(std::uint64_t now_ns) noexcept;

  // Output queues (fixed capacity; overflow counted in samples_dropped, which keeps the newest
  // samples, outputs_dropped and events_dropped, which keep the oldest).
  bool take_sample(SensorSample& out) noexcept;
  bool take_frame_to_send(can_frame& out) noexcept;  // then on_frame_sent if it went out
  bool take_event(GatewayEvent& out) noexcept;

  GatewayStatistics statistics() const noexcept;
  const GatewayConfig& config() const noexcept { return config_; }
  // The deadline of the open cycle (0: none open): the shell may wake up then.
  std::uint64_t cycle_deadline_ns() const noexcept;

 private:
  template <typename T, std::size_t N>
  struct Ring {
    std::array<T, N> items{};
    std::size_t head = 0, size = 0;
    bool push(const T& item) noexcept {
      if (size == N) return false;
      items[(head + size) % N] = item;
      ++size;
      return true;
    }
    // Full: the oldest item makes room for this one. Returns whether one was dropped (into
    // `dropped`).
    bool push_newest(const T& item, T& dropped) noexcept {
      const bool full = size == N;
      if (full) pop(dropped);
      push(item);
      return full;
    }
    bool pop(T& item) noexcept {
      if (size == 0) return false;
      item = items[head];
      head = (head + 1) % N;
      --size;
      return true;
    }
  };

  struct NodeState {
    bool seen = false;  // reported at least once
    bool lost = false;  // the watchdog declared it silent (never-seen nodes too)
    std::uint64_t last_feedback_ns = 0;
    can::NodeStatus status = can::NodeStatus::kBooting;
    bool indexed = false;           // index counts from this node's frames (see "sample_index")
    std::uint64_t index = 0;        // sample index of its last accepted feedback frame
    std::uint8_t last_counter = 0;  // rolling counter of that frame
    bool resync = false;  // back from a timeout while others reported: check against theirs
  };

  void handle_feedback(const can::DecodedFrame& decoded, std::uint64_t now_ns) noexcept;
  void close_cycle(bool timed_out) noexcept;
  std::uint32_t expected_mask() const noexcept;  // nodes a cycle waits for: not lost
  std::uint32_t alive_mask() const noexcept;     // seen and not lost (node_ok_mask)
  // The sample index of a feedback frame of `node` (0 while booting); updates the node's count.
  std::uint64_t frame_sample_index(std::size_t node, const can::DecodedFrame& decoded,
                                   can::NodeStatus status) noexcept;
  void queue_event(GatewayEvent::Kind kind, std::uint8_t node, double value,
                   std::uint64_t time_ns) noexcept;
  void queue_event(const GatewayEvent& event) noexcept;
  void queue_frame(const can_frame& frame, std::uint64_t answered_cycle_ns) noexcept;
  void queue_command_frames(const std::array<can_frame, can::kLegCount>& frames,
                            std::uint64_t answered_cycle_ns) noexcept;
  void send_disable(std::uint64_t now_ns) noexcept;
  // The lowest-numbered configured node the watchdog declared lost, or -1.
  int silent_node() const noexcept;
  void count_bits(const can_frame& frame, std::uint64_t now_ns) noexcept;

  GatewayConfig config_;
  can::FrameDecoder decoder_;
  std::array<NodeState, kMaxJoints> nodes_{};
  bool watchdog_started_ = false;  // from the first feedback frame on

  // Open cycle.
  bool cycle_open_ = false;
  std::uint64_t cycle_start_ns_ = 0;
  std::uint32_t cycle_mask_ = 0;
  SensorSample current_{};  // held values: ticks, plantar, IMU, status

  // sample_index bookkeeping (see the header comment).
  bool counting_ = false;              // a node left kBooting
  std::uint64_t cycle_index_ = 0;      // of the open cycle
  std::uint64_t published_index_ = 0;  // the highest published

  // IMU halves waiting for their partner (same counter).
  bool acceleration_pending_ = false, rate_pending_ = false;
  std::uint8_t acceleration_counter_ = 0, rate_counter_ = 0;
  std::array<double, 3> pending_acceleration_{}, pending_rate_{};

  // Commands.
  bool command_seen_ = false;  // a command was forwarded
  bool withholding_ = false;  // a node is silent: commands are sent as enable=false
  bool command_timed_out_ = false;
  std::uint64_t last_command_ns_ = 0;
  // Per kind of bad torque (0: invalid, kCommandRejected; 1: over the limit, kTorqueOverLimit):
  // an event was queued, at torque_log_ns_. Apart, so a stream of one kind hides no other.
  std::array<bool, 2> torque_logged_{};
  std::array<std::uint64_t, 2> torque_log_ns_{};
  // The newest two published cycles (pairing) and the last sample index put in a frame.
  struct CycleRecord {
    bool valid = false;
    std::uint64_t sample_index = 0;
    std::uint64_t last_frame_ns = 0;  // arrival of its last feedback frame
    bool answered = false;            // a command or disable frame answering it was queued
    bool commanded = false;           // ... and it was the controller's command
  };
  CommandVerdict classify(std::uint64_t sample_index) const noexcept;
  CycleRecord newest_cycle_{}, previous_cycle_{};
  std::uint64_t cycle_last_frame_ns_ = 0;  // of the open cycle
  bool frame_index_used_ = false;
  std::uint64_t last_frame_index_ = 0;
  std::uint64_t in_flight_cycle_ns_ = 0;  // of the frame last taken by the shell (0: not a command)
  std::uint64_t left_sent_cycle_ns_ = 0;  // the last frame sent was that command's left-leg frame

  // Bus load.
  std::uint64_t window_start_ns_ = 0;
  bool window_started_ = false;
  std::uint64_t window_bits_ = 0;

  GatewayStatistics stats_{};
  Ring<SensorSample, 8> samples_;
  bool samples_drop_reported_ = false;  // this burst's kSamplesDropped is queued
  struct OutFrame {
    can_frame frame;
    std::uint64_t answered_cycle_ns;  // 0: a disable frame (no latency to measure)
  };
  Ring<OutFrame, 8> frames_;
  Ring<GatewayEvent, 64> events_;
};

const char* to_string(GatewayEvent::Kind kind) noexcept;

}  // namespace exo::gateway
