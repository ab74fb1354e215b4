#pragma once

// What the status message of a sensor_frame reader (msg::EstimatorStatus, msg::GaitStatus in
// idl/status.idl) carries of can::SensorFrameRejections: the shared counters and the last
// rejection. A template over the message type, so this header needs none of the generated code;
// msg::SensorFrameRejection lists can::SensorFrameRejection's reasons in the same order
// (test_idl_roundtrip checks each one by name).

#include <type_traits>

#include "can/sensor_frame_checks.hpp"

namespace exo::can {

template <class Status>
void fill_sensor_frame_rejections(const SensorFrameRejections& rejections, Status& status) {
  status.joint_count_mismatches(rejections.joint_count_mismatches);
  status.node_status_invalid(rejections.node_status_invalid);
  status.future_stamps(rejections.future_stamps);
  using Reason = std::decay_t<decltype(status.last_rejection())>;
  status.last_rejection(static_cast<Reason>(rejections.last_rejection));
  status.last_rejection_sample_index(rejections.last_rejection_sample_index);
}

}  // namespace exo::can
