#pragma once
// Core of exo-estimator: SensorFrame contents -> JointState contents. Pure (no DDS, no clock):
// the DDS shell and the in-process simulator call the same step().
//
// Time is the nodes' sample clock (sample_index, one per 1 ms node period), not arrival time:
//  - index advanced by 1: one filter step per joint (an update if the joint's node is ok, a
//    prediction otherwise, counted per joint);
//  - index advanced by k > 1 (frames lost between gateway and here, the gateway's burst after a
//    stall, this process stalled): k - 1 predictions, then the step, so velocity and acceleration
//    stay consistent with the real elapsed time (counted); the reading after the gap is weighted
//    with the gain of the grown uncertainty, not the steady-state one (joint_state_estimator.hpp,
//    "Missed readings"); a gap longer than max_predicted_gap_samples restarts the filters at the
//    next reading with velocity and acceleration unknown (InitialMotion::kUnknown), not at rest;
//  - index not advanced (a repeated frame, e.g. the booting nodes' index 0 or a lock-step
//    re-send, or a late reordered frame): no filter step, the current estimate is returned again
//    with the frame's index (the controller answers every frame);
//  - index far behind (more than restart_backstep_samples): the gateway or the nodes restarted;
//    everything is reset (the joints with their motion unknown, as after a long gap).
//
// Input checks (a buggy or compromised gateway; the shell logs the counters when they grow):
//  - a frame whose joint_count is not the configured one, whose node_status holds a value no
//    node sends (> can::NodeStatus::kBooting = 6), or stamped more than max_future_stamp_ns
//    after it was received (when the shell passes both times) is rejected whole: no filter
//    step, the sample clock does not move, nothing to publish (rejected() is true);
//  - an encoder reading outside the feedback frame's 19-bit range or an implausible jump is
//    rejected per joint by the joint filter (rejected_readings; the joint is predicted; readings
//    that keep agreeing with each other but not with the prediction restart it: reacquisitions);
//  - a non-finite IMU value or one beyond the protocol's range (|a| <= 160 m/s^2, |w| <= 32
//    rad/s) is not given to the walking-speed estimator (imu_rejected; the speed is held).
// Every rejection, whole frame or value, is also noted as counters().last_rejection with its
// frame's sample index (EstimatorStatus carries both).
#include <array>
#include <cstddef>
#include <cstdint>

#include "can/sensor_frame_checks.hpp"
#include "estimation/joint_state_estimator.hpp"
#include "walking_speed_estimator.hpp"

namespace exo::estimator {

inline constexpr std::size_t kMaxJoints = 4;  // 0 left hip, 1 left knee, 2 right hip, 3 right knee

struct EstimatorConfig {
  std::size_t joint_count = 4;  // 4 (HUALEX) or 1 (1-DOF rig)
  estimation::JointStateEstimatorConfig joint{};  // sample period, jerk density, max step
  // The joints' encoders, bits per revolution (10..19): SensorFrame ticks are the feedback frame's
  // 19-bit scale, read back at this resolution for the filter's noise model (it overrides
  // joint.encoder_bits). 0: the plant's, 17 for the 1-DOF rig (1 joint), 19 for HUALEX (4).
  int encoder_bits = 0;
  WalkingSpeedConfig walking_speed{};              // used only with 4 joints
  std::uint64_t max_predicted_gap_samples = 50;
  std::uint64_t restart_backstep_samples = 1000;
  std::uint64_t max_future_stamp_ns = 1'000'000'000;  // stamp - received beyond this: rejected
};

// What the core reads of a SensorFrame.
struct SensorSample {
  std::uint32_t joint_count = 0;
  std::array<std::int32_t, kMaxJoints> encoder_ticks{};  // 19-bit feedback-frame ticks
  std::uint32_t node_ok_mask = 0;  // bit i: node i reported in time with a valid frame
  std::array<double, 3> imu_acceleration_mps2{};  // specific force, backpack frame
  std::array<double, 3> imu_angular_rate_radps{};
  std::uint64_t sample_index = 0;
  std::array<std::uint8_t, kMaxJoints> node_status{};  // can::NodeStatus values (0..6)
  std::uint64_t stamp_ns = 0;                          // the frame's header stamp (CLOCK_MONOTONIC)
  std::uint64_t received_ns = 0;  // when it arrived (0: the future-stamp check is off)
};

// What goes into a JointState.
struct JointStateSample {
  std::uint32_t joint_count = 0;
  std::array<double, kMaxJoints> position_rad{};
  std::array<double, kMaxJoints> velocity_radps{};
  std::array<double, kMaxJoints> acceleration_radps2{};
  double walking_speed_mps = 0.0;  // 0 on the 1-DOF rig
  std::uint64_t sample_index = 0;
};

// Frames rejected whole by reason: can::SensorFrameRejections (joint_count, node_status, future
// stamp).
struct EstimatorCounters : can::SensorFrameRejections {
  std::uint64_t frames = 0;
  std::array<std::uint64_t, kMaxJoints> node_not_ok_samples{};  // predicted: node not ok
  std::uint64_t skipped_samples = 0;     // sample indices never received (predicted)
  std::uint64_t long_gaps = 0;           // gaps > max_predicted_gap_samples (filters restarted)
  std::uint64_t repeated_frames = 0;     // index not advanced (no filter step)
  std::uint64_t restarts = 0;            // index went far back: full reset
  std::uint64_t imu_rejected = 0;            // non-finite / out-of-range IMU: speed not stepped
  std::uint64_t rejected_frames() const {
    return joint_count_mismatches + node_status_invalid + future_stamps;
  }
};

class EstimatorCore {
 public:
  // Throws std::invalid_argument for joint_count other than 1 or 4 or a bad filter config.
  explicit EstimatorCore(const EstimatorConfig& config);

  // One SensorFrame. Allocation-free. A rejected frame (see "Input checks") changes nothing and
  // returns the previous output; rejected() tells.
  const JointStateSample& step(const SensorSample& frame);
  bool rejected() const { return rejected_; }

  const JointStateSample& output() const { return output_; }
  const EstimatorCounters& counters() const { return counters_; }
  std::uint64_t rejected_readings(std::size_t joint) const {
    return joints_[joint].rejected_readings();
  }
  // Restarts of a joint's filter on its readings after rejected ones that agreed with each other
  // (joint_state_estimator.hpp, "No lock-out").
  std::uint64_t reacquisitions(std::size_t joint) const { return joints_[joint].reacquisitions(); }
  const WalkingSpeedEstimator& walking_speed() const { return walking_speed_; }
  const EstimatorConfig& config() const { return config_; }

 private:
  void reset_filters(estimation::InitialMotion motion);
  void predict_all();
  void write_output(std::uint64_t sample_index);

  EstimatorConfig config_;
  std::array<estimation::JointStateEstimator, kMaxJoints> joints_;
  WalkingSpeedEstimator walking_speed_;
  bool started_ = false;
  bool rejected_ = false;
  std::uint64_t last_index_ = 0;
  JointStateSample output_{};
  EstimatorCounters counters_{};
};

}  // namespace exo::estimator
