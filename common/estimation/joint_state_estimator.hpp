#pragma once
// Ticks -> (theta, theta_dot, theta_ddot) for one joint.
//
// Why a Kalman filter on a constant-acceleration (white-jerk) model: SAC feeds the estimated
// acceleration back positively, (1 - 1/alpha) J^ th'', so estimator lag acts like negative inertia
// with a phase delay and destabilises the loop (the pilot-cuff mode sits near 40 rad/s with
// alpha = 4). Differencing a 17-bit encoder twice at 1 kHz gives +-48 rad/s^2 of quantisation
// noise; low-pass filtering that adds the lag SAC cannot tolerate. The steady-state Kalman gain of
// a third-order model is the optimal trade of the two for a stated jerk intensity, and it is a
// fixed 3x1 gain at run time (no allocation, a few flops). The jerk intensity sets the bandwidth;
// its default was chosen with the SAC closed loop (see test/estimation for measured lag/noise).
//
// Missed readings (a lost or late frame, a gap in the sample clock, a rejected reading). The
// steady-state gain is optimal only for an innovation that built up over ONE period. After k
// periods of prediction the innovation is the whole extrapolation error of k periods (the jerk
// integrated three times, ~ j (k dt)^3 / 6), and the fixed gain read it as one period's surprise:
// with K = (0.83, 701 s^-1, 2.9e5 s^-2), on a knee-like 1 Hz motion (test/estimation) a 30-period
// gap left errors of 7.4 rad/s and 3.4e3 rad/s^2 after it, a 50-period gap 27 rad/s and 1.2e4
// rad/s^2 (the filter's own: 0.03 rad/s, 17 rad/s^2), and SAC feeds (1 - 1/alpha) M^ qdd of that
// to the actuators (test/cluster_cores: demands of up to 1.2e5 N m after a 50 ms gateway stall,
// cut by the supervisor's torque and rate limits). So from the first missed reading on, the filter
// propagates its covariance (3x3, fixed size: no allocation) and takes the time-varying Kalman
// gain from it: after a k-period gap the acceleration gain is ~ 3.3 / (k dt)^2 instead of K3, the
// correction goes mostly into position and the derivatives follow over the next few periods.
// Once that gain is back within 1e-6 (relative) of the steady-state one the filter returns to
// the fixed gain exactly (settling() tells), so a run without missed readings is unchanged.
//
// No lock-out. A reading farther than max_step_rad from the prediction is rejected (a glitch),
// and the filter predicts. After a gap the prediction itself can be that far off (the exo moved
// on zero or held torque while the gateway was stalled); every later reading was then compared
// with an extrapolation that ran away with the last acceleration estimate, so the joint never
// got a reading again and its velocity estimate ramped until the controller latched a velocity
// fault for the rest of the run (the cluster's stall fault, README "HUALEX learning on the
// cluster"). So reacquire_after_rejections rejected readings in a row that agree with each
// other (each within max_step_rad of the one before: the encoder is continuous, the prediction
// is what is wrong) restart the filter on the newest one, its velocity the difference of the
// last two, its acceleration unknown (counted in reacquisitions()). Readings that jump among
// themselves (a broken encoder) never do: the
// filter keeps predicting and the supervisor's range and velocity checks take over.
#include <cstdint>

#include <Eigen/Core>

#include "estimation/absolute_encoder.hpp"

namespace exo::estimation {

struct JointStateEstimatorConfig {
  double sample_period_s = 0.001;
  // Spectral density of the white jerk driving the model, rad^2/s^5. Larger: faster, noisier.
  // Measured on the rig (1 Hz, 0.5 rad sine; SAC closed loop, 10 s):
  //   q      velocity rms err  acceleration rms err  acceleration lag  SAC stable up to alpha
  //   1e3    0.004 rad/s       0.9 rad/s^2           4.4 ms            8
  //   1e4    0.007             2.2                   2.9               12
  //   1e5    0.012             6.0                   1.9               16
  //   1e6    0.021             15.6                  1.2               16
  // 1e5 keeps the learner's alpha range (<= 10) well inside the stable region at 1.4 N m of
  // acceleration-noise torque (J^ x 6 rad/s^2 x 0.75).
  double jerk_density = 1.0e5;
  // Reject a reading that implies a jump larger than this in one sample (rad); counted.
  double max_step_rad = 0.2;
  // reset(InitialMotion::kUnknown): the prior standard deviations of velocity and acceleration at
  // the next reading (a restart while the joint may move; walking: |v| < ~7 rad/s, |a| < ~100
  // rad/s^2 at the knee).
  double restart_velocity_std_radps = 10.0;
  double restart_acceleration_std_radps2 = 100.0;
  // Rejected readings in a row, each within max_step_rad of the previous one, that restart the
  // filter on the newest ("No lock-out"); >= 2.
  int reacquire_after_rejections = 3;
  // The encoder's resolution, bits per revolution (absolute_encoder.hpp): the readings' range and
  // the quantisation noise the gain is computed for: 17 on the rig (the default), 19 on HUALEX
  // (the feedback frame's 19-bit ticks are read back at this resolution: absolute_encoder.hpp). A
  // finer one lowers the noise, so the same jerk density gives a faster filter.
  int32_t encoder_bits = kEncoderBits;
};

// What the next reading after reset() assumes about the joint's motion.
enum class InitialMotion : std::uint8_t {
  kAtRest,   // velocity and acceleration 0, the steady-state gain (start-up: the nodes boot still)
  kUnknown,  // velocity and acceleration unknown (the restart priors above): time-varying gain
};

struct JointStateEstimate {
  double position = 0.0;      // rad
  double velocity = 0.0;      // rad/s
  double acceleration = 0.0;  // rad/s^2
};

class JointStateEstimator {
 public:
  explicit JointStateEstimator(const JointStateEstimatorConfig& config = {});

  // Feeds one encoder reading (0 .. 2^encoder_bits - 1). The first reading initialises the state
  // (at rest unless reset(InitialMotion::kUnknown) said otherwise). Out-of-range readings and
  // implausible jumps are rejected (counted); the filter then predicts, as for a missed reading.
  JointStateEstimate step(int32_t ticks);
  // A sample period without a reading (lost frame): predict only (the covariance grows: see
  // "Missed readings").
  JointStateEstimate predict_only();

  // The next reading initialises the filter again.
  void reset(InitialMotion motion = InitialMotion::kAtRest);
  const JointStateEstimate& estimate() const { return estimate_; }
  const Eigen::Vector3d& steady_state_gain() const { return gain_; }
  // The gain the last accepted reading was weighted with (the steady-state one unless settling).
  const Eigen::Vector3d& last_gain() const { return last_gain_; }
  // True from a missed or rejected reading (or an uncertain restart) until the time-varying gain
  // is back at the steady-state one.
  bool settling() const { return settling_; }
  uint64_t rejected_readings() const { return rejected_; }
  uint64_t missed_readings() const { return missed_; }
  uint64_t reacquisitions() const { return reacquisitions_; }

 private:
  // One period of the model; the covariance too while settling.
  void predict();
  // A period without a usable reading, after predict(): from here the covariance is propagated.
  void start_settling_after_predict();
  // The state at this reading: at rest (steady-state gain), or unknown (the restart priors,
  // settling) around `velocity` (rad/s) with variance `velocity_variance` if that is > 0.
  void initialise_at(int64_t unwrapped_ticks, int32_t ticks, InitialMotion motion,
                     double velocity = 0.0, double velocity_variance = 0.0);
  void publish();

  JointStateEstimatorConfig config_;
  int32_t ticks_per_revolution_ = 0;
  double radians_per_tick_ = 0.0;
  Eigen::Matrix3d transition_;
  Eigen::Matrix3d process_;
  double measurement_variance_ = 0.0;
  Eigen::Vector3d gain_;
  // The steady state's covariance before a reading (predicted), the fixed point of the Riccati
  // recursion: where settling starts when a reading is missed.
  Eigen::Matrix3d steady_predicted_covariance_;
  Eigen::Matrix3d covariance_ = Eigen::Matrix3d::Zero();  // of state_, while settling
  Eigen::Vector3d last_gain_ = Eigen::Vector3d::Zero();
  bool settling_ = false;
  InitialMotion initial_motion_ = InitialMotion::kAtRest;
  Eigen::Vector3d state_ = Eigen::Vector3d::Zero();  // unwrapped angle, velocity, acceleration
  bool initialised_ = false;
  int32_t last_ticks_ = 0;
  int64_t unwrapped_ticks_ = 0;
  JointStateEstimate estimate_;
  uint64_t rejected_ = 0;
  uint64_t missed_ = 0;
  // The run of rejected readings that agree with each other ("No lock-out").
  int rejected_in_a_row_ = 0;
  int32_t last_rejected_ticks_ = 0;
  uint64_t reacquisitions_ = 0;
};

}  // namespace exo::estimation
