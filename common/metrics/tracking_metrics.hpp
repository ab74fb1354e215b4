#pragma once
// Tracking metrics of DESIGN.md: MSE = mean((th_h - th_e)^2) in rad^2, nMSE = MSE / var(th_h),
// RMS of the interaction torque and the largest actuator torque. Streaming (Welford for the
// variance), constant memory, so the monitor can keep one per joint for hours.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace exo::metrics {

struct TrackingSummary {
  uint64_t samples = 0;
  double mse_rad2 = 0.0;
  double nmse = 0.0;  // NaN when the pilot did not move (variance 0)
  double pilot_variance_rad2 = 0.0;
  double rms_interaction_torque_nm = 0.0;
  double max_abs_torque_nm = 0.0;
};

// The RMS interaction torque over several joints: the square root of the mean of their squared
// RMS values (the joints' runs have equally many samples, so this is the RMS of all their
// samples together). What exo-sim's JSON, Table C1 and the adaptation experiment report.
template <std::size_t N>
double rms_interaction_over_joints(const std::array<TrackingSummary, N>& joints) {
  double sum_sq = 0.0;
  for (const TrackingSummary& joint : joints) {
    sum_sq += joint.rms_interaction_torque_nm * joint.rms_interaction_torque_nm;
  }
  return std::sqrt(sum_sq / static_cast<double>(N));
}

class TrackingMetrics {
 public:
  void add(double pilot_angle, double exo_angle, double interaction_torque, double actuator_torque);
  TrackingSummary summary() const;
  void reset() { *this = TrackingMetrics{}; }

 private:
  uint64_t n_ = 0;
  double sum_sq_error_ = 0.0;
  double pilot_mean_ = 0.0;
  double pilot_m2_ = 0.0;
  double sum_sq_interaction_ = 0.0;
  double max_abs_torque_ = 0.0;
};

}  // namespace exo::metrics
