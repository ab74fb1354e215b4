// Encoder quantisation and the Kalman state estimator: correctness, lag and noise, measured.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "estimation/absolute_encoder.hpp"
#include "estimation/joint_state_estimator.hpp"
#include "support/allocation_counter.hpp"

using namespace exo::estimation;

TEST(AbsoluteEncoder, QuantisesAndWraps) {
  EXPECT_EQ(angle_to_ticks(0.0), 0);
  EXPECT_EQ(angle_to_ticks(kRadiansPerTick * 10.4), 10);
  EXPECT_EQ(angle_to_ticks(-kRadiansPerTick), kTicksPerRevolution - 1);
  EXPECT_EQ(angle_to_ticks(2 * M_PI), 0);
  EXPECT_EQ(tick_difference(kTicksPerRevolution - 2, 3), 5);
  EXPECT_EQ(tick_difference(3, kTicksPerRevolution - 2), -5);
  // Resolution of a 17-bit encoder: 2 pi / 131072 = 4.79e-5 rad.
  EXPECT_NEAR(kRadiansPerTick, 4.7937e-5, 1e-8);
}

TEST(AbsoluteEncoder, AFinerEncoderQuantisesAndWrapsAtItsOwnResolution) {
  EXPECT_EQ(ticks_per_revolution(20), 1 << 20);
  EXPECT_DOUBLE_EQ(radians_per_tick(20), 2 * M_PI / (1 << 20));
  EXPECT_EQ(radians_per_tick(kEncoderBits), kRadiansPerTick);
  EXPECT_EQ(angle_to_ticks(radians_per_tick(20) * 10.4, 20), 10);
  EXPECT_EQ(angle_to_ticks(-radians_per_tick(20), 20), (1 << 20) - 1);
  EXPECT_NEAR(angle_to_ticks(1.0, 20) * radians_per_tick(20), 1.0, 0.5 * radians_per_tick(20));
  EXPECT_EQ(tick_difference((1 << 20) - 2, 3, 20), 5);
  EXPECT_EQ(tick_difference(3, (1 << 20) - 2, 20), -5);
  EXPECT_FALSE(valid_encoder_bits(kMinEncoderBits - 1));
  EXPECT_FALSE(valid_encoder_bits(kMaxEncoderBits + 1));
  EXPECT_TRUE(valid_encoder_bits(kEncoderBits));
  // What a feedback frame carries: valid, and at most its 19 bits (20 is valid, too fine for it).
  EXPECT_TRUE(fits_feedback_frame_bits(kMinEncoderBits));
  EXPECT_TRUE(fits_feedback_frame_bits(kFeedbackTickBits));
  EXPECT_FALSE(fits_feedback_frame_bits(kFeedbackTickBits + 1));
  EXPECT_TRUE(valid_encoder_bits(kFeedbackTickBits + 1));
  EXPECT_FALSE(fits_feedback_frame_bits(kMinEncoderBits - 1));
}

// The feedback frame's 19-bit scale: a coarser encoder's ticks go out shifted and come back
// exactly; values between its steps round to the nearest one (wrapping at the top); values no
// frame holds, and resolutions the frame cannot carry, give -1, which the estimator rejects.
TEST(AbsoluteEncoder, FeedbackTicksCarryAnyEncoderUpToNineteenBitsExactly) {
  EXPECT_EQ(kFeedbackTickBits, 19);
  for (const int32_t bits : {kMinEncoderBits, 17, 18, 19}) {
    const int32_t top = ticks_per_revolution(bits) - 1;
    for (const int32_t ticks : {0, 1, 12345 % (top + 1), top / 2, top}) {
      const int32_t sent = to_feedback_ticks(ticks, bits);
      EXPECT_GE(sent, 0);
      EXPECT_LT(sent, ticks_per_revolution(kFeedbackTickBits));
      EXPECT_EQ(from_feedback_ticks(sent, bits), ticks) << bits << " bits, " << ticks;
      // The same angle whatever the resolution.
      EXPECT_NEAR(sent * radians_per_tick(kFeedbackTickBits), ticks * radians_per_tick(bits),
                  1e-12);
    }
  }
  EXPECT_EQ(to_feedback_ticks(131071, 17), 524284);
  EXPECT_EQ(from_feedback_ticks(5, 17), 1);       // 1.25 ticks of 17 bits
  EXPECT_EQ(from_feedback_ticks(6, 17), 2);       // 1.5: half up
  EXPECT_EQ(from_feedback_ticks(524287, 17), 0);  // 131071.75 wraps to 0
  EXPECT_EQ(from_feedback_ticks(-1, 17), -1);
  EXPECT_EQ(from_feedback_ticks(524288, 19), -1);
  EXPECT_EQ(from_feedback_ticks(100, 20), -1);
  EXPECT_EQ(from_feedback_ticks(100, kMinEncoderBits - 1), -1);
  EXPECT_EQ(to_feedback_ticks(131072, 17), -1);  // no 17-bit encoder reads that
  EXPECT_EQ(to_feedback_ticks(-1, 19), -1);
  EXPECT_EQ(to_feedback_ticks(0, 20), -1);  // finer than the frame carries
}

// The same jerk density with less quantisation noise: a larger gain, so less lag AND less noise
// in the derivatives (what lets SAC on HUALEX carry more of the pilot: README "Assistance").
TEST(JointStateEstimator, AFinerEncoderGivesFasterAndLessNoisyDerivatives) {
  struct Errors {
    double velocity, acceleration, lag_ms;
  };
  auto on_sine = [](int bits) {
    JointStateEstimatorConfig config;
    config.encoder_bits = bits;
    JointStateEstimator est(config);
    const double w = 2 * M_PI;
    double v2 = 0.0, a2 = 0.0, lag_num = 0.0, lag_den = 0.0;
    int n = 0;
    for (int k = 0; k < 5000; ++k) {
      const double t = k * 1e-3;
      const auto e = est.step(angle_to_ticks(0.5 * std::sin(w * t), bits));
      if (t < 1.0) continue;
      const double a = -0.5 * w * w * std::sin(w * t), jerk = -0.5 * w * w * w * std::cos(w * t);
      v2 += std::pow(e.velocity - 0.5 * w * std::cos(w * t), 2);
      a2 += std::pow(e.acceleration - a, 2);
      lag_num += (a - e.acceleration) * jerk;  // as in LagAndNoiseOnTheRigSine
      lag_den += jerk * jerk;
      ++n;
    }
    EXPECT_NEAR(est.estimate().position, 0.5 * std::sin(w * 4.999), 2 * radians_per_tick(bits));
    return Errors{std::sqrt(v2 / n), std::sqrt(a2 / n), 1e3 * lag_num / lag_den};
  };
  const Errors coarse = on_sine(17), fine = on_sine(20);
  std::printf(
      "1 Hz sine, rms error velocity / acceleration, acceleration lag: 17 bits %.4f rad/s "
      "/ %.2f rad/s^2, %.2f ms; 20 bits %.4f / %.2f, %.2f ms\n",
      coarse.velocity, coarse.acceleration, coarse.lag_ms, fine.velocity, fine.acceleration,
      fine.lag_ms);
  // Measured: 0.0120 / 6.00 at 17 bits, 0.0036 / 3.58 at 20. The bounds: clearly better.
  EXPECT_LT(fine.velocity, 0.5 * coarse.velocity);
  EXPECT_LT(fine.acceleration, 0.75 * coarse.acceleration);
  EXPECT_LT(std::abs(fine.lag_ms), std::abs(coarse.lag_ms));
  JointStateEstimatorConfig c17, c20;
  c20.encoder_bits = 20;
  const Eigen::Vector3d k17 = JointStateEstimator(c17).steady_state_gain();
  const Eigen::Vector3d k20 = JointStateEstimator(c20).steady_state_gain();
  for (int i = 0; i < 3; ++i) EXPECT_GT(k20(i), k17(i)) << i;
}

TEST(JointStateEstimator, RejectsEncoderBitsOutsideItsRange) {
  for (const int bits : {0, kMinEncoderBits - 1, kMaxEncoderBits + 1}) {
    JointStateEstimatorConfig config;
    config.encoder_bits = bits;
    EXPECT_THROW(JointStateEstimator{config}, std::invalid_argument) << bits;
  }
  JointStateEstimatorConfig config;
  config.encoder_bits = 20;
  JointStateEstimator est(config);
  est.step((1 << 20) - 1);
  EXPECT_EQ(est.rejected_readings(), 0u);  // in range at 20 bits
  est.step(1 << 20);
  EXPECT_EQ(est.rejected_readings(), 1u);
}

TEST(JointStateEstimator, TracksAConstantVelocityAcrossTheWrap) {
  JointStateEstimator est;
  const double v = 0.8;
  double t = 0;
  JointStateEstimate e;
  double mean_acc = 0;
  for (int k = 0; k < 2000; ++k, t += 1e-3) {
    e = est.step(angle_to_ticks(-0.5 + v * t));
    if (k >= 1500) mean_acc += e.acceleration / 500;
  }
  EXPECT_NEAR(e.position, -0.5 + v * (t - 1e-3), 2 * kRadiansPerTick);
  EXPECT_NEAR(e.velocity, v, 0.02);
  EXPECT_NEAR(mean_acc, 0.0, 0.5);  // quantisation noise averages out, no bias
  EXPECT_EQ(est.rejected_readings(), 0u);
}

// The numbers the SAC design rests on: lag and noise of position, velocity and acceleration on a
// 1 Hz, 0.5 rad sine (the rig's test motion), measured against the analytic derivatives.
TEST(JointStateEstimator, LagAndNoiseOnTheRigSine) {
  JointStateEstimator est;
  const double w = 2 * M_PI;
  double err2[3] = {0, 0, 0};
  double lag_num = 0, lag_den = 0;
  int n = 0;
  for (int k = 0; k < 5000; ++k) {
    const double t = k * 1e-3;
    const auto e = est.step(angle_to_ticks(0.5 * std::sin(w * t)));
    if (t < 1.0) continue;  // settle
    const double v = 0.5 * w * std::cos(w * t), a = -0.5 * w * w * std::sin(w * t);
    err2[0] += std::pow(e.position - 0.5 * std::sin(w * t), 2);
    err2[1] += std::pow(e.velocity - v, 2);
    err2[2] += std::pow(e.acceleration - a, 2);
    // Lag of the acceleration estimate by least squares: e_a ~ a(t) - lag * jerk(t).
    const double jerk = -0.5 * w * w * w * std::cos(w * t);
    lag_num += (a - e.acceleration) * jerk;
    lag_den += jerk * jerk;
    ++n;
  }
  const double rms_pos = std::sqrt(err2[0] / n), rms_vel = std::sqrt(err2[1] / n),
               rms_acc = std::sqrt(err2[2] / n), lag_ms = 1e3 * lag_num / lag_den;
  std::printf("estimator on 1 Hz sine: rms error position %.2e rad, velocity %.3f rad/s, "
              "acceleration %.3f rad/s^2, acceleration lag %.2f ms\n",
              rms_pos, rms_vel, rms_acc, lag_ms);
  EXPECT_LT(rms_pos, 2 * kRadiansPerTick);
  // Measured with the default jerk density 1e5: 0.012 rad/s, 6.0 rad/s^2, 1.9 ms (see the table
  // in joint_state_estimator.hpp). Bounds: what the SAC design needs, not the measurement.
  EXPECT_LT(rms_vel, 0.02);          // < 1 % of the 3.1 rad/s velocity amplitude
  EXPECT_LT(rms_acc, 0.4 * 19.7);    // acceleration-noise torque J^ x 7.9 x 0.75 < 2 N m
  EXPECT_LT(std::abs(lag_ms), 3.0);  // SAC at alpha 16 needs < ~3 ms (q = 1e4: 2.9 ms, unstable)
}

// A slower filter has more lag: the trade-off the jerk density sets.
TEST(JointStateEstimator, SmallerJerkDensityMeansMoreLagLessNoise) {
  JointStateEstimatorConfig slow;
  slow.jerk_density = 1e2;
  JointStateEstimator fast_est, slow_est(slow);
  // Bandwidth of the acceleration channel grows with the gain's third entry.
  EXPECT_GT(fast_est.steady_state_gain()(2), 10 * slow_est.steady_state_gain()(2));
  // At rest with one tick of dither, the slow filter's acceleration is quieter.
  double fast_peak = 0, slow_peak = 0;
  for (int k = 0; k < 3000; ++k) {
    const int32_t ticks = 1000 + (k % 2);
    fast_peak = std::max(fast_peak, std::abs(fast_est.step(ticks).acceleration));
    slow_peak = std::max(slow_peak, std::abs(slow_est.step(ticks).acceleration));
  }
  EXPECT_LT(slow_peak, fast_peak);
}

TEST(JointStateEstimator, RejectsOutOfRangeAndJumpsAndCountsThem) {
  JointStateEstimator est;
  for (int k = 0; k < 100; ++k) est.step(5000);
  const auto before = est.estimate();
  est.step(-1);
  est.step(kTicksPerRevolution);
  est.step(5000 + 20000);  // 0.96 rad in 1 ms: implausible
  EXPECT_EQ(est.rejected_readings(), 3u);
  EXPECT_NEAR(est.estimate().position, before.position, 1e-6);
  est.predict_only();
  EXPECT_EQ(est.missed_readings(), 1u);
  EXPECT_NEAR(est.step(5000).position, 5000 * kRadiansPerTick, 1e-6);
}

TEST(JointStateEstimator, RejectsBadConfiguration) {
  JointStateEstimatorConfig c;
  c.jerk_density = -1;
  EXPECT_THROW(JointStateEstimator{c}, std::invalid_argument);
  c = {};
  c.sample_period_s = 0;
  EXPECT_THROW(JointStateEstimator{c}, std::invalid_argument);
  c = {};
  c.reacquire_after_rejections = 1;
  EXPECT_THROW(JointStateEstimator{c}, std::invalid_argument);
  c = {};
  c.restart_velocity_std_radps = 0;
  EXPECT_THROW(JointStateEstimator{c}, std::invalid_argument);
}

// Missed readings (joint_state_estimator.hpp, "Missed readings"): a walking-knee-like motion, 1 Hz
// with two harmonics (|a| up to ~90 rad/s^2, |jerk| up to ~1200 rad/s^3, like the normative knee's
// 84 and 1540).
namespace {

double knee_like(double t) {
  return 0.6 * std::sin(2 * M_PI * t) + 0.25 * std::sin(4 * M_PI * t + 0.7) +
         0.08 * std::sin(6 * M_PI * t + 1.3);
}
double knee_like_rate(double t) {
  return 0.6 * 2 * M_PI * std::cos(2 * M_PI * t) + 0.25 * 4 * M_PI * std::cos(4 * M_PI * t + 0.7) +
         0.08 * 6 * M_PI * std::cos(6 * M_PI * t + 1.3);
}
double knee_like_acceleration(double t) {
  const double w = 2 * M_PI;
  return -0.6 * w * w * std::sin(w * t) - 0.25 * 4 * w * w * std::sin(2 * w * t + 0.7) -
         0.08 * 9 * w * w * std::sin(3 * w * t + 1.3);
}

struct Errors {
  double velocity = 0.0, acceleration = 0.0;  // largest |estimate - truth|
};

// Feeds the motion from t = 0 (readings at k ms) with the readings of [gap_start, gap_start + gap)
// missing; the largest errors of the 200 readings after the gap, and (before) of the second before
// it.
struct GapRun {
  Errors before, after;
};
GapRun run_with_gap(int gap_start, int gap) {
  JointStateEstimator est;
  GapRun r;
  for (int k = 0; k < gap_start + gap + 200; ++k) {
    const double t = k * 1e-3;
    if (k >= gap_start && k < gap_start + gap) {
      est.predict_only();
      continue;
    }
    const auto e = est.step(angle_to_ticks(knee_like(t)));
    if (k < gap_start - 1000) continue;  // the start-up transient (started at rest)
    Errors& into = k < gap_start ? r.before : r.after;
    into.velocity = std::max(into.velocity, std::abs(e.velocity - knee_like_rate(t)));
    into.acceleration =
        std::max(into.acceleration, std::abs(e.acceleration - knee_like_acceleration(t)));
  }
  return r;
}

}  // namespace

// The reading after a gap of k periods carries k periods' extrapolation error; weighted with the
// steady-state gain (K3 ~ 2.9e5 s^-2) it became a velocity and acceleration spike (measured here
// before the fix, largest errors after the gap: 10 periods 0.62 rad/s and 325 rad/s^2, 30 periods
// 7.4 and 3.4e3, 50 periods 27 and 1.2e4; the filter's own 0.03 and 17). With the gain of the
// grown covariance the derivatives stay at the filter's own error level (after: 0.05 / 17, 0.15 /
// 20, 0.31 / 27).
TEST(JointStateEstimator, TheReadingAfterAGapIsNotAnAccelerationSpike) {
  for (int gap : {10, 30, 50}) {
    Errors worst_before, worst_after;
    for (int phase = 0; phase < 20; ++phase) {
      const GapRun r = run_with_gap(1500 + 47 * phase, gap);
      worst_before.velocity = std::max(worst_before.velocity, r.before.velocity);
      worst_before.acceleration = std::max(worst_before.acceleration, r.before.acceleration);
      worst_after.velocity = std::max(worst_after.velocity, r.after.velocity);
      worst_after.acceleration = std::max(worst_after.acceleration, r.after.acceleration);
    }
    std::printf("gap of %d readings: largest error before / after: velocity %.3f / %.3f rad/s, "
                "acceleration %.1f / %.1f rad/s^2\n",
                gap, worst_before.velocity, worst_after.velocity, worst_before.acceleration,
                worst_after.acceleration);
    // The motion during the gap is unknown to the filter; what it could not see shows for a few
    // periods, but no more than a few times its own error on the same motion.
    EXPECT_LT(worst_after.acceleration, 3.0 * worst_before.acceleration) << "gap " << gap;
    EXPECT_LT(worst_after.velocity, 0.5) << "gap " << gap;
  }
}

// The safety side of the same: a joint that really ran away during a gap (0 -> 25 rad/s, faster
// than the controller's velocity fault limit of 1.5 x 15 rad/s) is seen within a few readings.
TEST(JointStateEstimator, ARealSpeedUpDuringAGapIsSeenWithinAFewReadings) {
  JointStateEstimator est;
  for (int k = 0; k < 1000; ++k) est.step(angle_to_ticks(0.1));
  // 25 ms at 1000 rad/s^2 (0 -> 25 rad/s, 0.3125 rad), then 25 rad/s.
  auto angle = [](double s) {
    return s < 0.025 ? 0.1 + 500 * s * s : 0.1 + 0.3125 + 25 * (s - 0.025);
  };
  for (int k = 1; k <= 30; ++k) est.predict_only();
  int readings_to_fault_level = -1;
  for (int k = 31; k <= 60; ++k) {
    const auto e = est.step(angle_to_ticks(angle(k * 1e-3)));
    if (readings_to_fault_level < 0 && e.velocity > 22.5) readings_to_fault_level = k - 30;
  }
  EXPECT_GE(readings_to_fault_level, 1);
  EXPECT_LE(readings_to_fault_level, 5);
  EXPECT_NEAR(est.estimate().velocity, 25.0, 0.5);
}

// Settling ends at the steady-state gain exactly: a run without missed readings is the fixed-gain
// filter, and one with a gap returns to it.
TEST(JointStateEstimator, SettlesBackToTheSteadyStateGain) {
  JointStateEstimator est;
  for (int k = 0; k < 500; ++k) {
    est.step(angle_to_ticks(knee_like(k * 1e-3)));
    ASSERT_FALSE(est.settling());
    if (k > 0) {
      ASSERT_EQ(est.last_gain(), est.steady_state_gain());
    }
  }
  for (int k = 500; k < 530; ++k) est.predict_only();
  EXPECT_TRUE(est.settling());
  int k = 530;
  for (; est.settling() && k < 2000; ++k) est.step(angle_to_ticks(knee_like(k * 1e-3)));
  EXPECT_FALSE(est.settling());
  std::printf("settled %d readings after a 30-reading gap\n", k - 530);
  EXPECT_LT(k - 530, 200);
  est.step(angle_to_ticks(knee_like(k++ * 1e-3)));
  EXPECT_EQ(est.last_gain(), est.steady_state_gain());
  // A rejected reading is a missed one too.
  est.step(angle_to_ticks(knee_like(k++ * 1e-3) + 0.5));
  EXPECT_EQ(est.rejected_readings(), 1u);
  EXPECT_TRUE(est.settling());
}

// A restart while the joint moves (the estimator core after a gap longer than it predicts
// through, a reacquisition): InitialMotion::kUnknown finds velocity and acceleration within three
// readings; at rest (velocity 0 assumed at up to 5 rad/s) the fixed gain answered with a
// transient (measured from the fourth reading: 2.3 rad/s and 1.9e3 rad/s^2 off; unknown motion:
// 0.04 rad/s, 23 rad/s^2).
TEST(JointStateEstimator, ARestartWithUnknownMotionFindsTheMotion) {
  Errors unknown, at_rest;
  for (int phase = 0; phase < 20; ++phase) {
    const int start = 1000 + 47 * phase;
    for (const InitialMotion motion : {InitialMotion::kUnknown, InitialMotion::kAtRest}) {
      JointStateEstimator est;
      est.reset(motion);
      Errors& e = motion == InitialMotion::kUnknown ? unknown : at_rest;
      for (int k = start; k < start + 200; ++k) {
        const double t = k * 1e-3;
        const auto s = est.step(angle_to_ticks(knee_like(t)));
        if (k < start + 3) continue;  // three readings to find velocity and acceleration
        e.velocity = std::max(e.velocity, std::abs(s.velocity - knee_like_rate(t)));
        e.acceleration =
            std::max(e.acceleration, std::abs(s.acceleration - knee_like_acceleration(t)));
      }
    }
  }
  std::printf("restart on the moving joint, largest error from the 4th reading: unknown motion "
              "%.3f rad/s %.1f rad/s^2, at rest %.3f rad/s %.1f rad/s^2\n",
              unknown.velocity, unknown.acceleration, at_rest.velocity, at_rest.acceleration);
  const Errors steady = run_with_gap(1500, 1).before;  // the filter's own error on this motion
  EXPECT_LT(unknown.velocity, 0.5);
  EXPECT_LT(unknown.acceleration, 3.0 * steady.acceleration);
}

// No lock-out (joint_state_estimator.hpp): an isolated glitch is rejected, a broken encoder's
// jumping readings are never trusted, a step the readings keep is taken after
// reacquire_after_rejections (3) readings.
TEST(JointStateEstimator, AGlitchIsRejectedAndAStepTheReadingsKeepIsReacquired) {
  JointStateEstimator est;
  for (int k = 0; k < 500; ++k) est.step(5000);
  // A glitch (0.96 rad away), twice in a row: rejected, the filter stays.
  est.step(25000);
  est.step(5000);
  est.step(25000);
  est.step(25000);
  est.step(5000);
  EXPECT_EQ(est.rejected_readings(), 3u);
  EXPECT_EQ(est.reacquisitions(), 0u);
  EXPECT_NEAR(est.estimate().position, 5000 * kRadiansPerTick, 1e-3);
  // A broken encoder: readings that jump among themselves are never reacquired.
  for (int k = 0; k < 20; ++k) est.step(k % 2 == 0 ? 25000 : 45000);
  EXPECT_EQ(est.rejected_readings(), 23u);
  EXPECT_EQ(est.reacquisitions(), 0u);
  // The joint really is at 25000 from now on: the third agreeing reading restarts the filter.
  int readings = 0;
  while (est.reacquisitions() == 0 && readings < 10) {
    est.step(25000);
    ++readings;
  }
  EXPECT_EQ(readings, 3);
  for (int k = 0; k < 20; ++k) est.step(25000);
  EXPECT_NEAR(est.estimate().position, 25000 * kRadiansPerTick, 1e-4);
  EXPECT_NEAR(est.estimate().velocity, 0.0, 0.1);
}

// The stall case: the joint accelerated (300 rad/s^2, 40 ms) when its readings stopped, and
// during the 40-reading gap it braked to rest (the exo on held, then zero torque). The
// extrapolation is 0.48 rad off at the first reading: rejected. Without reacquisition every later
// reading was rejected too (measured before the fix: all 320) and the velocity estimate ramped at
// 300 rad/s^2 for good (24 rad/s at the first reading after the gap, beyond the controller's 22.5
// rad/s fault limit, 120 rad/s at the end); now the filter restarts on the readings.
TEST(JointStateEstimator, APredictionThatRanAwayThroughAGapIsReacquired) {
  auto angle = [](double t) {
    if (t < 1.0) return 0.2;
    if (t < 1.04) return 0.2 + 150.0 * (t - 1.0) * (t - 1.0);  // +300 rad/s^2: 0 -> 12 rad/s
    if (t < 1.08) {
      const double s = t - 1.04;
      return 0.2 + 0.24 + 12.0 * s - 150.0 * s * s;  // -300 rad/s^2: 12 -> 0 rad/s
    }
    return 0.2 + 0.24 + 0.24;
  };
  JointStateEstimator est;
  int k = 0;
  for (; k < 1040; ++k) est.step(angle_to_ticks(angle(k * 1e-3)));
  EXPECT_NEAR(est.estimate().velocity, 12.0, 1.0);
  for (; k < 1080; ++k) est.predict_only();
  double fastest_after = 0.0;
  for (; k < 1400; ++k) {
    const auto e = est.step(angle_to_ticks(angle(k * 1e-3)));
    if (k >= 1100) fastest_after = std::max(fastest_after, std::abs(e.velocity));
  }
  EXPECT_GE(est.rejected_readings(), 1u);
  EXPECT_EQ(est.reacquisitions(), 1u);
  EXPECT_LT(fastest_after, 0.5) << "the joint is at rest from 1.08 s";
  EXPECT_NEAR(est.estimate().position, 0.68, 1e-3);
}

// The 1 kHz path allocates nothing: steady state, a gap (settling), a glitch, a reacquisition and
// a restart with the motion unknown.
TEST(JointStateEstimator, StepsAllocateNothingThroughGapsRejectionsAndRestarts) {
  JointStateEstimator est;
  for (int k = 0; k < 100; ++k) est.step(angle_to_ticks(knee_like(k * 1e-3)));
  const exo::test::AllocationCounter counter;
  for (int k = 100; k < 200; ++k) est.step(angle_to_ticks(knee_like(k * 1e-3)));
  for (int k = 200; k < 240; ++k) est.predict_only();
  for (int k = 240; k < 400; ++k) est.step(angle_to_ticks(knee_like(k * 1e-3)));
  est.step(angle_to_ticks(knee_like(0.4) + 0.5));
  for (int k = 0; k < 5; ++k) est.step(angle_to_ticks(1.5));
  est.reset(InitialMotion::kUnknown);
  for (int k = 0; k < 50; ++k) est.step(angle_to_ticks(1.5));
  EXPECT_EQ(counter.count(), 0);
  EXPECT_EQ(est.reacquisitions(), 1u);
}
