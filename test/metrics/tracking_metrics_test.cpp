// The tracking metrics of DESIGN.md on signals with known answers, and the RMS interaction torque
// over several joints that exo-sim's JSON, Table C1 and the adaptation experiment report.
#include "metrics/tracking_metrics.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

namespace exo::metrics {
namespace {

constexpr double kPi = 3.141592653589793;

// The pilot a sine of amplitude A, the exo lagging by a constant error e, the interaction torque
// a sine of amplitude T: MSE e^2, nMSE e^2 / (A^2 / 2), RMS T / sqrt(2), over whole periods.
TEST(TrackingMetrics, KnownSignalsGiveTheirClosedForms) {
  TrackingMetrics m;
  const double amplitude = 0.5, error = 0.01, torque = 20.0;
  for (int k = 0; k < 10000; ++k) {
    const double phase = 2 * kPi * k / 1000.0;  // ten periods
    const double pilot = amplitude * std::sin(phase);
    m.add(pilot, pilot - error, torque * std::sin(phase), k == 1234 ? -55.0 : 3.0);
  }
  const TrackingSummary s = m.summary();
  EXPECT_EQ(s.samples, 10000U);
  EXPECT_NEAR(s.mse_rad2, error * error, 1e-15);
  EXPECT_NEAR(s.pilot_variance_rad2, amplitude * amplitude / 2, 1e-12);
  EXPECT_NEAR(s.nmse, error * error / (amplitude * amplitude / 2), 1e-12);
  EXPECT_NEAR(s.rms_interaction_torque_nm, torque / std::sqrt(2.0), 1e-9);
  EXPECT_EQ(s.max_abs_torque_nm, 55.0);
}

TEST(TrackingMetrics, NoSamplesOrAStillPilotHaveNoNmse) {
  EXPECT_TRUE(std::isnan(TrackingMetrics{}.summary().nmse));
  TrackingMetrics still;
  for (int k = 0; k < 100; ++k) still.add(0.3, 0.2, 1.0, 0.0);
  EXPECT_TRUE(std::isnan(still.summary().nmse));
  EXPECT_NEAR(still.summary().mse_rad2, 0.01, 1e-15);
}

// Joints with equally many samples: the RMS over the joints is the RMS of all their samples
// pooled, not the mean of the joints' RMS values.
TEST(TrackingMetrics, RmsOverJointsIsTheRmsOfAllTheirSamples) {
  std::array<TrackingMetrics, 4> joints;
  TrackingMetrics pooled;
  const std::array<double, 4> torque = {30.0, 10.0, 25.0, 5.0};
  for (int k = 0; k < 4000; ++k) {
    for (std::size_t j = 0; j < 4; ++j) {
      const double tau = torque[j] * std::sin(2 * kPi * k / 400.0 + static_cast<double>(j));
      joints[j].add(0.0, 0.0, tau, 0.0);
      pooled.add(0.0, 0.0, tau, 0.0);
    }
  }
  std::array<TrackingSummary, 4> summaries;
  double mean_of_rms = 0.0;
  for (std::size_t j = 0; j < 4; ++j) {
    summaries[j] = joints[j].summary();
    mean_of_rms += summaries[j].rms_interaction_torque_nm / 4.0;
  }
  const double over_joints = rms_interaction_over_joints(summaries);
  EXPECT_NEAR(over_joints, pooled.summary().rms_interaction_torque_nm, 1e-9);
  EXPECT_NEAR(over_joints, std::sqrt((900.0 + 100.0 + 625.0 + 25.0) / 8.0), 1e-9);
  EXPECT_GT(over_joints, mean_of_rms + 1.0);  // 14.4 against 12.4: the two differ
  EXPECT_EQ(rms_interaction_over_joints(std::array<TrackingSummary, 1>{summaries[0]}),
            summaries[0].rms_interaction_torque_nm);
}

}  // namespace
}  // namespace exo::metrics
