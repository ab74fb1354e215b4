#pragma once

// The checks every reader of the gateway's SensorFrame makes before using one (the estimator and
// the gait classifier; README, fault table "hostile sensor_frame"): a frame is rejected whole when
// its joint_count is not the reader's, a node_status holds a value no node sends (above
// kMaxNodeStatus), or it is stamped more than max_future_stamp_ns after it was received (checked
// only when the shell passes the receive time). Header-only: the cores use no other CAN code.

#include <array>
#include <cstddef>
#include <cstdint>

#include "can/protocol.hpp"

namespace exo::can {

// Why a reader last refused a frame or part of one: the checks here (the frame whole) and the
// readers' own (plantar values: the frame whole in exo-gait; IMU values and encoder readings:
// those values only, in exo-estimator). The order and values are msg::SensorFrameRejection's
// (idl/status.idl), which carries it in EstimatorStatus and GaitStatus.
enum class SensorFrameRejection : std::uint8_t {
  none,
  joint_count,
  node_status,
  future_stamp,
  plantar_pressure,
  imu,
  encoder_reading,
};

// Rejected frames by reason; a reader's counters extend this.
struct SensorFrameRejections {
  std::uint64_t joint_count_mismatches = 0;  // joint_count != the reader's: rejected
  std::uint64_t node_status_invalid = 0;     // a node_status value > kMaxNodeStatus: rejected
  std::uint64_t future_stamps = 0;           // stamped beyond max_future_stamp_ns: rejected
  // The newest rejection of any reason (these and the reader's) and the frame it was in.
  SensorFrameRejection last_rejection = SensorFrameRejection::none;
  std::uint64_t last_rejection_sample_index = 0;

  void note_rejection(SensorFrameRejection reason, std::uint64_t sample_index) noexcept {
    last_rejection = reason;
    last_rejection_sample_index = sample_index;
  }
};

// Whether the frame must be rejected; if so, counts it under its first failing check (in the
// order above) and notes it as the last rejection.
template <std::size_t N>
[[nodiscard]] bool reject_sensor_frame(std::size_t joint_count, std::size_t expected_joint_count,
                                       const std::array<std::uint8_t, N>& node_status,
                                       std::uint64_t stamp_ns, std::uint64_t received_ns,
                                       std::uint64_t max_future_stamp_ns,
                                       std::uint64_t sample_index,
                                       SensorFrameRejections& rejections) noexcept {
  if (joint_count != expected_joint_count) {
    ++rejections.joint_count_mismatches;
    rejections.note_rejection(SensorFrameRejection::joint_count, sample_index);
    return true;
  }
  for (const std::uint8_t status : node_status) {
    if (status > kMaxNodeStatus) {
      ++rejections.node_status_invalid;
      rejections.note_rejection(SensorFrameRejection::node_status, sample_index);
      return true;
    }
  }
  if (received_ns != 0 && stamp_ns > received_ns && stamp_ns - received_ns > max_future_stamp_ns) {
    ++rejections.future_stamps;
    rejections.note_rejection(SensorFrameRejection::future_stamp, sample_index);
    return true;
  }
  return false;
}

}  // namespace exo::can
