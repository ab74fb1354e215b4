#include "gait_core.hpp"

#include <cmath>

namespace exo::gait {

GaitCore::GaitCore(const GaitCoreConfig& config)
    : config_(config), classifier_(config.classifier) {}

const GaitPhaseSample& GaitCore::step(const PlantarSample& frame) {
  ++counters_.frames;
  rejected_ = true;
  bool unmeasured = false;
  for (const double p : frame.pressure) {
    if (std::isnan(p)) {
      unmeasured = true;  // not measured in this cycle: the classifier leaves that cell as it was
    } else if (!std::isfinite(p) || p < 0.0 || p > config_.max_pressure_counts) {
      ++counters_.pressure_invalid;
      counters_.note_rejection(can::SensorFrameRejection::plantar_pressure, frame.sample_index);
      return output_;
    }
  }
  if (can::reject_sensor_frame(frame.joint_count, can::kJointCount, frame.node_status,
                               frame.stamp_ns, frame.received_ns, config_.max_future_stamp_ns,
                               frame.sample_index, counters_)) {
    return output_;
  }
  rejected_ = false;
  if (unmeasured) ++counters_.pressure_unmeasured;
  const std::uint64_t index = frame.sample_index;
  if (started_ && index <= last_index_) {
    if (last_index_ - index > config_.restart_backstep_samples) {
      ++counters_.restarts;
      classifier_ = gait::GaitPhaseClassifier(config_.classifier);
    } else {
      ++counters_.repeated_frames;
      output_.sample_index = index;
      return output_;
    }
  }
  started_ = true;
  last_index_ = index;

  gait::FootPressures pressures;
  pressures.left[0] = frame.pressure[0];
  pressures.left[1] = frame.pressure[1];
  pressures.right[0] = frame.pressure[2];
  pressures.right[1] = frame.pressure[3];
  const gait::GaitPhaseEstimate& estimate =
      classifier_.step(pressures, static_cast<double>(index) * config_.sample_period_s);

  output_.left = estimate.left().phase;
  output_.right = estimate.right().phase;
  output_.left_progress = estimate.left().progress_valid ? estimate.left().gait_progress : 0.0;
  output_.right_progress = estimate.right().progress_valid ? estimate.right().gait_progress : 0.0;
  output_.left_progress_valid = estimate.left().progress_valid;
  output_.right_progress_valid = estimate.right().progress_valid;
  output_.left_cycle_frequency_hz = estimate.left().progress_valid ? estimate.left().cycle_frequency_hz : 0.0;
  output_.right_cycle_frequency_hz = estimate.right().progress_valid ? estimate.right().cycle_frequency_hz : 0.0;
  output_.left_load_fraction = estimate.left().load_fraction;
  output_.right_load_fraction = estimate.right().load_fraction;
  output_.sample_index = index;
  counters_.left_strides = estimate.left().stride_count;
  counters_.right_strides = estimate.right().stride_count;
  return output_;
}

}  // namespace exo::gait
