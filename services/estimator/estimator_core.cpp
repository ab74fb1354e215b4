#include "estimator_core.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace exo::estimator {
namespace {

// The CAN protocol's ranges (common/can/protocol.hpp).
constexpr double kMaxImuAcceleration = can::kMaxAcceleration_mps2;
constexpr double kMaxImuAngularRate = can::kMaxAngularRate_radps;

EstimatorConfig validated(EstimatorConfig config) {
  if (config.joint_count != 1 && config.joint_count != kMaxJoints) {
    throw std::invalid_argument("estimator: joints must be 1 (1-DOF rig) or 4 (HUALEX), got " +
                                std::to_string(config.joint_count));
  }
  if (config.encoder_bits == 0) {
    config.encoder_bits =
        config.joint_count == 1 ? estimation::kEncoderBits : estimation::kHualexEncoderBits;
  }
  if (!estimation::fits_feedback_frame_bits(config.encoder_bits)) {
    throw std::invalid_argument("estimator: encoder bits must be 0 (the plant's) or " +
                                std::to_string(estimation::kMinEncoderBits) + ".." +
                                std::to_string(estimation::kFeedbackTickBits) +
                                " (the feedback frame's 19-bit ticks), got " +
                                std::to_string(config.encoder_bits));
  }
  config.joint.encoder_bits = config.encoder_bits;
  config.walking_speed.sample_period_s = config.joint.sample_period_s;
  return config;
}

}  // namespace

EstimatorCore::EstimatorCore(const EstimatorConfig& config)
    : config_(validated(config)),
      joints_{estimation::JointStateEstimator(config_.joint),
              estimation::JointStateEstimator(config_.joint),
              estimation::JointStateEstimator(config_.joint),
              estimation::JointStateEstimator(config_.joint)},
      walking_speed_(config_.walking_speed) {
  output_.joint_count = static_cast<std::uint32_t>(config_.joint_count);
}

void EstimatorCore::reset_filters(estimation::InitialMotion motion) {
  for (auto& joint : joints_) joint.reset(motion);
  walking_speed_.reset();
}

void EstimatorCore::predict_all() {
  for (std::size_t j = 0; j < config_.joint_count; ++j) joints_[j].predict_only();
}

const JointStateSample& EstimatorCore::step(const SensorSample& frame) {
  ++counters_.frames;
  rejected_ = true;
  if (can::reject_sensor_frame(frame.joint_count, config_.joint_count, frame.node_status,
                               frame.stamp_ns, frame.received_ns, config_.max_future_stamp_ns,
                               frame.sample_index, counters_)) {
    return output_;
  }
  rejected_ = false;
  const std::uint64_t index = frame.sample_index;
  if (started_ && index <= last_index_) {
    if (last_index_ - index > config_.restart_backstep_samples) {
      ++counters_.restarts;
      reset_filters(estimation::InitialMotion::kUnknown);
      started_ = false;  // fall through: this frame starts the new stream
    } else {
      ++counters_.repeated_frames;
      output_.sample_index = index;
      return output_;
    }
  }
  if (started_) {
    const std::uint64_t skipped = index - last_index_ - 1;
    if (skipped > config_.max_predicted_gap_samples) {
      ++counters_.long_gaps;
      reset_filters(estimation::InitialMotion::kUnknown);
    } else {
      for (std::uint64_t k = 0; k < skipped; ++k) predict_all();
    }
    counters_.skipped_samples += skipped;
  }
  started_ = true;
  last_index_ = index;

  for (std::size_t j = 0; j < config_.joint_count; ++j) {
    const bool present = ((frame.node_ok_mask >> j) & 1U) != 0;
    if (present) {
      const std::uint64_t rejected_before = joints_[j].rejected_readings();
      // -1 (out of range, rejected and counted by the filter) for a value no 19-bit frame holds.
      joints_[j].step(
          estimation::from_feedback_ticks(frame.encoder_ticks[j], config_.encoder_bits));
      if (joints_[j].rejected_readings() != rejected_before) {
        counters_.note_rejection(can::SensorFrameRejection::encoder_reading, index);
      }
    } else {
      joints_[j].predict_only();
      ++counters_.node_not_ok_samples[j];
    }
  }
  if (config_.joint_count == kMaxJoints) {
    const double force[3] = {frame.imu_acceleration_mps2[0], frame.imu_acceleration_mps2[1],
                             frame.imu_acceleration_mps2[2]};
    const double rate[3] = {frame.imu_angular_rate_radps[0], frame.imu_angular_rate_radps[1],
                            frame.imu_angular_rate_radps[2]};
    bool imu_ok = true;
    for (int axis = 0; axis < 3; ++axis) {
      imu_ok = imu_ok && std::isfinite(force[axis]) &&
               std::abs(force[axis]) <= kMaxImuAcceleration && std::isfinite(rate[axis]) &&
               std::abs(rate[axis]) <= kMaxImuAngularRate;
    }
    if (imu_ok) {
      walking_speed_.step(force, rate, joints_[0].estimate().position);
    } else {
      ++counters_.imu_rejected;
      counters_.note_rejection(can::SensorFrameRejection::imu, index);
    }
  }
  write_output(index);
  return output_;
}

void EstimatorCore::write_output(std::uint64_t sample_index) {
  for (std::size_t j = 0; j < config_.joint_count; ++j) {
    const auto& e = joints_[j].estimate();
    output_.position_rad[j] = e.position;
    output_.velocity_radps[j] = e.velocity;
    output_.acceleration_radps2[j] = e.acceleration;
  }
  output_.walking_speed_mps = config_.joint_count == kMaxJoints ? walking_speed_.speed_mps() : 0.0;
  output_.sample_index = sample_index;
}

}  // namespace exo::estimator
