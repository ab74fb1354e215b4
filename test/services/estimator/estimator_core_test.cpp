// EstimatorCore: the sample-index clock (gaps, repeats, restarts), nodes that are not ok, and the
// walking-speed estimator on synthetic signals with known answers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "estimation/absolute_encoder.hpp"
#include "estimator_core.hpp"
#include "walking_speed_estimator.hpp"

namespace exo::estimator {
namespace {

constexpr double kPi = 3.141592653589793;
constexpr double kGravity = 9.81;

// A frame where joint j sits at angle(j, t) and the IMU is at rest, level.
SensorSample frame_at(std::uint64_t index, double (*angle)(std::size_t, double),
                      std::uint32_t ok_mask = 0xF) {
  SensorSample s;
  s.joint_count = 4;
  const double t = 0.001 * static_cast<double>(index);
  for (std::size_t j = 0; j < 4; ++j)
    s.encoder_ticks[j] = estimation::angle_to_ticks(angle(j, t), estimation::kFeedbackTickBits);
  s.node_ok_mask = ok_mask;
  s.imu_acceleration_mps2 = {0.0, 0.0, kGravity};
  s.sample_index = index;
  return s;
}

// Each joint ramps at (j + 1) x 0.5 rad/s from 0.1 rad.
double ramp(std::size_t j, double t) { return 0.1 + 0.5 * static_cast<double>(j + 1) * t; }

TEST(EstimatorCore, RejectsJointCountsOtherThanOneOrFour) {
  EstimatorConfig config;
  config.joint_count = 2;
  EXPECT_THROW(EstimatorCore core(config), std::invalid_argument);
  config.joint_count = 1;
  EXPECT_NO_THROW(EstimatorCore core(config));
}

// sensor_frame carries the feedback frame's 19-bit ticks; the core reads them at the encoders'
// resolution: the plant's by default (the rig 17, HUALEX 19), or as configured (10..19).
TEST(EstimatorCore, ReadsNineteenBitTicksAtTheEncodersResolution) {
  EstimatorConfig rig;
  rig.joint_count = 1;
  EXPECT_EQ(EstimatorCore(rig).config().encoder_bits, 17);
  EXPECT_EQ(EstimatorCore(rig).config().joint.encoder_bits, 17);
  EXPECT_EQ(EstimatorCore(EstimatorConfig{}).config().encoder_bits, 19);
  for (const int bad : {-1, 9, 20, 24}) {
    EstimatorConfig config;
    config.encoder_bits = bad;
    EXPECT_THROW(EstimatorCore core(config), std::invalid_argument) << bad;
  }
  // The rig over the bus equals a 17-bit filter fed the encoder directly, bit for bit.
  EstimatorCore core(rig);
  estimation::JointStateEstimatorConfig direct_config;
  direct_config.encoder_bits = 17;
  estimation::JointStateEstimator direct(direct_config);
  for (std::uint64_t k = 0; k < 1000; ++k) {
    const double angle = 0.4 * std::sin(6.0 * 0.001 * static_cast<double>(k));
    const int32_t ticks = estimation::angle_to_ticks(angle, 17);
    SensorSample s;
    s.joint_count = 1;
    s.node_ok_mask = 0x1;
    s.sample_index = k;
    s.encoder_ticks[0] = estimation::to_feedback_ticks(ticks, 17);
    core.step(s);
    const auto e = direct.step(ticks);
    ASSERT_EQ(core.output().position_rad[0], e.position) << k;
    ASSERT_EQ(core.output().velocity_radps[0], e.velocity) << k;
    ASSERT_EQ(core.output().acceleration_radps2[0], e.acceleration) << k;
  }
  EXPECT_EQ(core.counters().rejected_frames(), 0U);
}

TEST(EstimatorCore, TracksRampsAndCopiesTheSampleIndex) {
  EstimatorCore core(EstimatorConfig{});
  for (std::uint64_t k = 0; k < 2000; ++k) core.step(frame_at(k, ramp));
  const auto& out = core.output();
  EXPECT_EQ(out.sample_index, 1999U);
  EXPECT_EQ(out.joint_count, 4U);
  for (std::size_t j = 0; j < 4; ++j) {
    EXPECT_NEAR(out.position_rad[j], ramp(j, 1.999), 1e-3) << "joint " << j;
    EXPECT_NEAR(out.velocity_radps[j], 0.5 * static_cast<double>(j + 1), 0.05) << "joint " << j;
  }
}

TEST(EstimatorCore, MissingNodeIsPredictedAndCounted) {
  EstimatorCore core(EstimatorConfig{});
  for (std::uint64_t k = 0; k < 2000; ++k) core.step(frame_at(k, ramp));
  // Node 2 (right hip) drops out for 30 samples, the others keep reporting. Its encoder field
  // holds garbage meanwhile: the core must not read it.
  for (std::uint64_t k = 2000; k < 2030; ++k) {
    SensorSample s = frame_at(k, ramp, 0xF & ~(1U << 2));
    s.encoder_ticks[2] = 12345;
    core.step(s);
  }
  const auto& c = core.counters();
  EXPECT_EQ(c.node_not_ok_samples[2], 30U);
  EXPECT_EQ(c.node_not_ok_samples[0], 0U);
  EXPECT_EQ(c.node_not_ok_samples[1], 0U);
  EXPECT_EQ(c.node_not_ok_samples[3], 0U);
  // Constant-velocity prediction keeps following the ramp (1.5 rad/s x 30 ms = 45 mrad moved).
  EXPECT_NEAR(core.output().position_rad[2], ramp(2, 2.029), 2e-3);
  EXPECT_NEAR(core.output().position_rad[0], ramp(0, 2.029), 1e-3);
}

TEST(EstimatorCore, SkippedIndicesArePredictedSoTheStateMatchesElapsedTime) {
  EstimatorCore core(EstimatorConfig{});
  EstimatorCore naive(EstimatorConfig{});  // what ignoring the gap would do
  for (std::uint64_t k = 0; k < 2000; ++k) {
    core.step(frame_at(k, ramp));
    naive.step(frame_at(k, ramp));
  }
  // Ten frames never arrive: the next one is index 2010.
  core.step(frame_at(2010, ramp));
  SensorSample relabelled = frame_at(2010, ramp);
  relabelled.sample_index = 2000;  // as if it were the next period
  naive.step(relabelled);
  EXPECT_EQ(core.counters().skipped_samples, 10U);
  EXPECT_EQ(core.output().sample_index, 2010U);
  // Joint 3 moves 2 rad/s x 10 ms = 20 mrad during the gap. Ignoring the gap, the filter reads
  // that as one period's motion (a 20 rad/s velocity spike, attenuated by the gain); predicting
  // through it leaves only the filter's own extrapolation error over 11 ms.
  const double error = std::abs(core.output().velocity_radps[3] - 2.0);
  const double naive_error = std::abs(naive.output().velocity_radps[3] - 2.0);
  EXPECT_LT(error, 0.1 * naive_error) << "predicted " << error << " naive " << naive_error;
  EXPECT_NEAR(core.output().position_rad[3], ramp(3, 2.010), 1e-3);
}

// Joint j walks like a knee (1 Hz, two harmonics; |a| up to ~90 rad/s^2), shifted per joint.
double walking(std::size_t j, double t) {
  const double s = t + 0.25 * static_cast<double>(j);
  return 0.6 * std::sin(2 * kPi * s) + 0.25 * std::sin(4 * kPi * s + 0.7) +
         0.08 * std::sin(6 * kPi * s + 1.3);
}
double walking_acceleration(std::size_t j, double t) {
  const double s = t + 0.25 * static_cast<double>(j);
  const double w = 2 * kPi;
  return -0.6 * w * w * std::sin(w * s) - 0.25 * 4 * w * w * std::sin(2 * w * s + 0.7) -
         0.08 * 9 * w * w * std::sin(3 * w * s + 1.3);
}

// The largest |estimated - true acceleration| over joints and the frames [from, to) of a stream
// with the indices [gap_from, gap_from + gap) missing (what exo-estimator saw after the gateway's
// burst: the burst's first 8 samples, then a gap, or after its own stall: the newest sample only).
double worst_acceleration_error(std::uint64_t gap_from, std::uint64_t gap, std::uint64_t from,
                                std::uint64_t to, EstimatorCounters* counters = nullptr) {
  EstimatorCore core(EstimatorConfig{});
  double worst = 0.0;
  for (std::uint64_t k = 0; k < to; ++k) {
    if (k >= gap_from && k < gap_from + gap) continue;
    const auto& out = core.step(frame_at(k, walking));
    if (k < from) continue;
    for (std::size_t j = 0; j < 4; ++j) {
      worst = std::max(worst, std::abs(out.acceleration_radps2[j] -
                                       walking_acceleration(j, 0.001 * static_cast<double>(k))));
    }
  }
  if (counters != nullptr) *counters = core.counters();
  return worst;
}

// A gap the core predicts through (here 22 and 40 samples: a 30 or 48 ms gateway stall) on a
// walking motion: the first frame after it must not become an acceleration spike (before the
// fix: the steady-state gain turned the extrapolation error into 1e3-1e4 rad/s^2, which SAC feeds
// back as torque).
TEST(EstimatorCore, AGapOnAWalkingMotionLeavesNoAccelerationSpike) {
  const double own = worst_acceleration_error(0, 0, 1000, 2600);  // no gap: the filter's own error
  for (std::uint64_t gap : {22U, 40U}) {
    for (std::uint64_t at : {2000U, 2137U, 2290U}) {
      EstimatorCounters c;
      const double worst = worst_acceleration_error(at, gap, at, at + gap + 300, &c);
      EXPECT_EQ(c.skipped_samples, gap);
      EXPECT_EQ(c.long_gaps, 0U);
      EXPECT_LT(worst, 3.0 * own) << "gap " << gap << " at " << at << " (own error " << own << ")";
    }
  }
}

// A gap longer than the core predicts through restarts the filters with the motion unknown: from
// the fourth frame on the acceleration is at the filter's own error level again (restarted at
// rest, the filter took up to 5 rad/s for 0 and answered with a transient of ~2e3 rad/s^2).
TEST(EstimatorCore, ALongGapRestartsTheFiltersWithTheirMotionUnknown) {
  const double own = worst_acceleration_error(0, 0, 1000, 2600);
  for (std::uint64_t at : {2000U, 2137U, 2290U}) {
    EstimatorCounters c;
    const std::uint64_t gap = 80;
    const double worst = worst_acceleration_error(at, gap, at + gap + 3, at + gap + 300, &c);
    EXPECT_EQ(c.long_gaps, 1U);
    EXPECT_LT(worst, 3.0 * own) << "at " << at << " (own error " << own << ")";
  }
}

TEST(EstimatorCore, RepeatedIndexIsNotAFilterStep) {
  EstimatorCore core(EstimatorConfig{});
  for (std::uint64_t k = 0; k < 500; ++k) core.step(frame_at(k, ramp));
  const JointStateSample before = core.output();
  // The same index again, with a different reading (e.g. a lock-step re-send).
  SensorSample repeat = frame_at(499, ramp);
  repeat.encoder_ticks[0] = estimation::angle_to_ticks(1.0, estimation::kFeedbackTickBits);
  core.step(repeat);
  EXPECT_EQ(core.counters().repeated_frames, 1U);
  EXPECT_EQ(core.output().sample_index, 499U);
  EXPECT_EQ(core.output().position_rad[0], before.position_rad[0]);
  EXPECT_EQ(core.output().velocity_radps[0], before.velocity_radps[0]);
}

TEST(EstimatorCore, IndexFarBehindRestartsTheFilters) {
  EstimatorCore core(EstimatorConfig{});
  for (std::uint64_t k = 0; k < 3000; ++k) core.step(frame_at(k, ramp));
  core.step(frame_at(0, ramp));
  EXPECT_EQ(core.counters().restarts, 1U);
  // Re-initialised at rest on the new first reading.
  EXPECT_NEAR(core.output().position_rad[1], ramp(1, 0.0), 1e-4);
  EXPECT_EQ(core.output().velocity_radps[1], 0.0);
}

TEST(EstimatorCore, OneDofRigReportsOneJointAndNoWalkingSpeed) {
  EstimatorConfig config;
  config.joint_count = 1;
  EstimatorCore core(config);
  for (std::uint64_t k = 0; k < 1000; ++k) {
    SensorSample s = frame_at(k, ramp, 0x1);
    s.joint_count = 1;
    s.imu_acceleration_mps2 = {3.0, 0.0, kGravity};  // would integrate to 3 m/s if it were used
    core.step(s);
  }
  EXPECT_EQ(core.output().joint_count, 1U);
  EXPECT_EQ(core.output().walking_speed_mps, 0.0);
  EXPECT_EQ(core.counters().joint_count_mismatches, 0U);
  EXPECT_NEAR(core.output().position_rad[0], ramp(0, 0.999), 1e-3);
}

TEST(WalkingSpeedEstimator, CadenceEstimateFollowsThePendulumModel) {
  WalkingSpeedConfig config;
  WalkingSpeedEstimator speed(config);
  // Hip sweeps +-0.3 rad at 1 Hz; the backpack stays level and unaccelerated.
  const double amplitude = 0.3, frequency_hz = 1.0;
  const double force[3] = {0.0, 0.0, kGravity};
  const double rate[3] = {0.0, 0.0, 0.0};
  for (int k = 0; k < 20000; ++k) {
    const double t = 0.001 * k;
    speed.step(force, rate, amplitude * std::sin(2 * kPi * frequency_hz * t));
  }
  // v = 4 L sin(D / 2) / T with D = 2 A.
  const double expected = 4.0 * config.leg_length_m * std::sin(amplitude) * frequency_hz;
  EXPECT_GE(speed.counters().strides, 15U);
  EXPECT_NEAR(speed.cadence_speed_mps(), expected, 0.02 * expected);
  EXPECT_NEAR(speed.speed_mps(), expected, 0.05 * expected);
}

TEST(WalkingSpeedEstimator, TiltedStandingBackpackDoesNotIntegrateGravity) {
  WalkingSpeedEstimator speed;
  // Pitched 10 degrees nose down at rest: f_x = -g sin(th) = -1.7 m/s^2. Without gravity removal
  // the integral would run away towards -3.4 m/s (the leak's steady state).
  const double th = 10.0 * kPi / 180.0;
  const double force[3] = {-kGravity * std::sin(th), 0.0, kGravity * std::cos(th)};
  const double rate[3] = {0.0, 0.0, 0.0};
  for (int k = 0; k < 10000; ++k) speed.step(force, rate, 0.0);
  EXPECT_NEAR(speed.pitch_rad(), th, 1e-6);
  EXPECT_NEAR(speed.speed_mps(), 0.0, 1e-6);
  EXPECT_EQ(speed.counters().strides, 0U);
}

TEST(WalkingSpeedEstimator, ForwardAccelerationIsIntegratedThenLeaksToTheCadenceEstimate) {
  WalkingSpeedConfig config;
  WalkingSpeedEstimator speed(config);
  const double rate[3] = {0.0, 0.0, 0.0};
  const double push[3] = {1.0, 0.0, kGravity};
  const double still[3] = {0.0, 0.0, kGravity};
  // Settle level, then 1 m/s^2 forward for 0.5 s: +0.5 m/s minus what leaked meanwhile.
  for (int k = 0; k < 1000; ++k) speed.step(still, rate, 0.0);
  for (int k = 0; k < 500; ++k) speed.step(push, rate, 0.0);
  // The accelerometer tilt sees the push as pitch (its known weakness), so the gain is a bit
  // below the leak-only value 2 (1 - exp(-0.25)) = 0.44 m/s.
  EXPECT_GT(speed.speed_mps(), 0.3);
  EXPECT_LT(speed.speed_mps(), 0.45);
  // No strides: it decays back towards 0 with the 2 s fusion time constant.
  for (int k = 0; k < 10000; ++k) speed.step(still, rate, 0.0);
  EXPECT_LT(std::abs(speed.speed_mps()), 0.05);
}

// The backpack IMU's frames come at 50 Hz (the CAN budget) and the gateway holds each value for
// the 20 samples until the next: the walking speed from a walking trunk's motion (2 Hz steps with
// harmonics, pitch sway) and a 1 Hz hip sweep stays within 2 % of the one from 1 kHz readings.
TEST(WalkingSpeedEstimator, AFiftyHertzImuHeldBetweenFramesGivesTheSameSpeed) {
  WalkingSpeedEstimator every_sample, held_50hz;
  double held_force[3] = {0.0, 0.0, kGravity}, held_rate[3] = {0.0, 0.0, 0.0};
  double largest_difference = 0.0;
  for (int k = 0; k < 20000; ++k) {
    const double t = 0.001 * k;
    const double pitch = 0.05 * std::sin(2 * kPi * 2.0 * t);
    const double pitch_rate = 0.05 * 2 * kPi * 2.0 * std::cos(2 * kPi * 2.0 * t);
    const double forward =
        0.8 * std::sin(2 * kPi * 2.0 * t) + 0.3 * std::sin(2 * kPi * 4.0 * t + 1.0);
    const double force[3] = {forward - kGravity * std::sin(pitch), 0.0,
                             kGravity * std::cos(pitch) + 1.5 * std::sin(2 * kPi * 4.0 * t)};
    const double rate[3] = {0.0, pitch_rate, 0.0};
    const double hip = 0.35 * std::sin(2 * kPi * 1.0 * t);
    if (k % 20 == 0) {
      for (int axis = 0; axis < 3; ++axis) {
        held_force[axis] = force[axis];
        held_rate[axis] = rate[axis];
      }
    }
    const double a = every_sample.step(force, rate, hip);
    const double b = held_50hz.step(held_force, held_rate, hip);
    if (t > 5.0) largest_difference = std::max(largest_difference, std::abs(a - b));
  }
  EXPECT_GE(held_50hz.counters().strides, 15U);
  EXPECT_GT(every_sample.speed_mps(), 0.5);  // walking
  // 2 % of the speed, a tenth of the estimator's stated +-20 % against a treadmill.
  EXPECT_LT(largest_difference, 0.02 * every_sample.speed_mps());
  std::printf("50 Hz held IMU: walking speed (%.3f m/s) within %.4f m/s of the 1 kHz one\n",
              every_sample.speed_mps(), largest_difference);
}

// A buggy or compromised gateway: frames with a wrong joint_count, a node status no node sends
// or a stamp from the future are rejected whole (nothing changes, nothing to publish); NaN / Inf
// or out-of-range IMU values never reach the walking speed; encoder ticks outside the feedback
// frame's 19-bit range are rejected per joint. No output value is non-finite or derived from the
// bad input.
TEST(EstimatorCore, HostileFramesAreRejectedCountedAndLeaveNoTrace) {
  EstimatorCore core(EstimatorConfig{});
  EstimatorCore clean(EstimatorConfig{});  // the same good frames only
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const std::uint64_t now = 5'000'000'000ULL;
  std::uint64_t whole = 0, wrong_count = 0, imu = 0, readings = 0;
  for (std::uint64_t k = 0; k < 3000; ++k) {
    SensorSample good = frame_at(k, ramp);
    good.stamp_ns = now;
    good.received_ns = now;
    clean.step(good);
    core.step(good);
    ASSERT_FALSE(core.rejected());
    if (k < 1000 || k % 5 != 0) continue;
    // A hostile frame after good frame k, with the next index (or the same one).
    SensorSample bad = frame_at(k + 1, ramp);
    bad.stamp_ns = now;
    bad.received_ns = now;
    bool rejected_whole = true;
    switch ((k / 5) % 10) {
      case 0:
        bad.joint_count = 0;
        ++wrong_count;
        break;
      case 1:
        bad.joint_count = 5;
        ++wrong_count;
        break;
      case 2:
        bad.joint_count = 1;
        ++wrong_count;
        break;
      case 3:
        bad.node_status[1] = 7;
        break;
      case 4:
        bad.node_status[3] = 255;
        break;
      case 5:
        bad.stamp_ns = now + 10'000'000'000ULL;
        break;
      case 6:
        bad.stamp_ns = std::numeric_limits<std::uint64_t>::max();
        break;
      default:
        rejected_whole = false;
        break;
    }
    if (rejected_whole) {
      const JointStateSample before = core.output();
      const JointStateSample& out = core.step(bad);
      EXPECT_TRUE(core.rejected()) << k;
      ++whole;
      EXPECT_EQ(out.sample_index, before.sample_index) << "the sample clock must not move";
      for (std::size_t j = 0; j < 4; ++j) EXPECT_EQ(out.position_rad[j], before.position_rad[j]);
      continue;
    }
  }
  EXPECT_EQ(core.counters().rejected_frames(), whole);
  EXPECT_EQ(core.counters().joint_count_mismatches, wrong_count);
  EXPECT_EQ(core.counters().future_stamps, 2 * wrong_count / 3);
  for (std::size_t j = 0; j < 4; ++j) {
    EXPECT_EQ(core.output().position_rad[j], clean.output().position_rad[j]) << "joint " << j;
  }

  // Per-field: NaN / Inf / out-of-range IMU and encoder ticks, in frames that are otherwise good.
  for (std::uint64_t k = 3000; k < 4000; ++k) {
    SensorSample s = frame_at(k, ramp);
    switch (k % 8) {
      case 0:
        s.imu_acceleration_mps2[0] = kNan;
        ++imu;
        break;
      case 1:
        s.imu_angular_rate_radps[2] = kInf;
        ++imu;
        break;
      case 2:
        s.imu_acceleration_mps2[2] = -kInf;
        ++imu;
        break;
      case 3:
        s.imu_acceleration_mps2[1] = 1e9;
        ++imu;
        break;
      case 4:
        s.encoder_ticks[0] = -1;
        ++readings;
        break;
      case 5:
        s.encoder_ticks[2] = 524288;  // 2^19: beyond the frame's ticks
        ++readings;
        break;
      case 6:
        s.encoder_ticks[3] = std::numeric_limits<std::int32_t>::max();
        ++readings;
        break;
      default:
        break;
    }
    const JointStateSample& out = core.step(s);
    ASSERT_FALSE(core.rejected());
    ASSERT_TRUE(std::isfinite(out.walking_speed_mps)) << k;
    for (std::size_t j = 0; j < 4; ++j) {
      ASSERT_TRUE(std::isfinite(out.position_rad[j]) && std::isfinite(out.velocity_radps[j]) &&
                  std::isfinite(out.acceleration_radps2[j]))
          << k;
      // The predicted joint follows the ramp: the bad reading left no mark.
      EXPECT_NEAR(out.position_rad[j], ramp(j, 0.001 * static_cast<double>(k)), 2e-3)
          << k << " " << j;
    }
  }
  EXPECT_EQ(core.counters().imu_rejected, imu);
  std::uint64_t rejected_readings = 0;
  for (std::size_t j = 0; j < 4; ++j) rejected_readings += core.rejected_readings(j);
  EXPECT_EQ(rejected_readings, readings);
}

// The newest rejection and its frame's index, whole frames and single values alike
// (EstimatorStatus.last_rejection).
TEST(EstimatorCore, NotesTheLastRejectionAndItsSampleIndex) {
  using can::SensorFrameRejection;
  EstimatorCore core(EstimatorConfig{});
  const std::uint64_t now = 5'000'000'000ULL;
  std::uint64_t index = 0;
  const auto step = [&](auto&& spoil) {
    SensorSample s = frame_at(++index, ramp);
    s.stamp_ns = s.received_ns = now;
    spoil(s);
    core.step(s);
  };
  for (int k = 0; k < 100; ++k) step([](SensorSample&) {});
  EXPECT_EQ(core.counters().last_rejection, SensorFrameRejection::none);
  const auto expect_last = [&](SensorFrameRejection reason, bool whole) {
    EXPECT_EQ(core.rejected(), whole) << index;
    EXPECT_EQ(core.counters().last_rejection, reason) << index;
    EXPECT_EQ(core.counters().last_rejection_sample_index, index);
  };
  step([](SensorSample& s) { s.joint_count = 1; });
  expect_last(SensorFrameRejection::joint_count, true);
  step([](SensorSample& s) { s.node_status[2] = 200; });
  expect_last(SensorFrameRejection::node_status, true);
  step([&](SensorSample& s) { s.stamp_ns = now + 3'000'000'000ULL; });
  expect_last(SensorFrameRejection::future_stamp, true);
  step([](SensorSample& s) { s.encoder_ticks[1] = -5; });
  expect_last(SensorFrameRejection::encoder_reading, false);
  step([](SensorSample& s) { s.imu_angular_rate_radps[0] = std::nan(""); });
  expect_last(SensorFrameRejection::imu, false);
  const std::uint64_t last = index;
  step([](SensorSample&) {});  // accepted: the last rejection stays
  EXPECT_EQ(core.counters().last_rejection, SensorFrameRejection::imu);
  EXPECT_EQ(core.counters().last_rejection_sample_index, last);
}

TEST(WalkingSpeedEstimator, RejectsNonPositiveSettings) {
  WalkingSpeedConfig config;
  config.leg_length_m = 0.0;
  EXPECT_THROW(WalkingSpeedEstimator s(config), std::invalid_argument);
}

}  // namespace
}  // namespace exo::estimator
