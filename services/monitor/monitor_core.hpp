#pragma once
// Core of exo-monitor: everything it computes, from plain samples (no DDS, no clock, no threads;
// the shell passes the monitor's own elapsed time where a time is needed).
//
// Tracking (DESIGN.md "Metrics"): per joint, e = pilot - exo from SimTruth, MSE in rad^2,
// nMSE = MSE / var(pilot), RMS interaction torque; over the whole run and over its two halves.
// The halves are halves of the sample-index range seen, [first, mid) and [mid, last], with
// mid = first + (last - first + 1) / 2; statistics are kept in blocks of half_block_samples
// (mergeable moments), so memory grows by one block per 0.1 s and the split is exact to a block
// (a block straddling mid counts in the first half). Only SimTruth samples whose index advances
// are used (a repeated or late sample is counted, not scored twice).
//
// Controller timing from ControllerStatus (1 Hz): rate = 1e6 / loop_period_mean_us; deadline
// misses are the controller's cumulative counter, so the miss percentage is
// sum(increments) / sum(elapsed periods) between consecutive statuses, elapsed periods from the
// status stamps (CLOCK_MONOTONIC of the controller) times the reported rate. A counter that goes
// down means the controller restarted; its new value counts as the increment.
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "metrics/tracking_metrics.hpp"

#include "metrics/latency_histogram.hpp"

namespace exo::monitor {

inline constexpr std::size_t kMaxJoints = 4;

// The topics of the services spec, in the order they are reported.
const std::vector<std::string>& monitored_topics();

// 4 joints: left_hip, left_knee, right_hip, right_knee; 1 joint (the 1-DOF rig): rig_joint.
// Throws std::invalid_argument for other counts.
std::vector<std::string> joint_names(std::size_t joint_count);

struct MonitorConfig {
  std::size_t joint_count = 4;            // 4 (HUALEX) or 1 (1-DOF rig)
  std::uint64_t tracking_decimation = 10;  // one tracking row / plot point per 10 samples: 100 Hz
  std::uint64_t half_block_samples = 100;
  std::size_t max_plot_points = 100000;    // per series; beyond it the series is thinned 2:1
  double sample_period_s = 0.001;
  // Gait cycles without GaitPhase (the 1-DOF rig): fixed windows of this many samples.
  std::uint64_t fallback_cycle_samples = 1000;
  std::size_t recent_points = 500;  // the live page's window: 5 s at 100 Hz
  double alive_timeout_s = 2.5;     // a service is live when its topic grew this recently
};

struct SimTruthSample {
  std::uint32_t joint_count = 0;
  std::array<double, kMaxJoints> pilot_position_rad{};
  std::array<double, kMaxJoints> exo_position_rad{};
  std::array<double, kMaxJoints> interaction_torque_nm{};
  std::uint64_t sample_index = 0;
};

// The coupled multi-controller coefficients of one joint (JointCommand.gains).
struct JointGains {
  double alpha = std::numeric_limits<double>::quiet_NaN();  // sensitivity amplification, >= 1
  double p = std::numeric_limits<double>::quiet_NaN();      // N m/rad
  double d = std::numeric_limits<double>::quiet_NaN();      // N m s/rad
};

struct JointCommandSample {
  std::uint32_t joint_count = 0;
  std::array<double, kMaxJoints> torque_nm{};
  std::array<JointGains, kMaxJoints> gains{};
  std::uint64_t sample_index = 0;
};

// Per-leg gait phase (GaitPhase); the values of msg::LegPhase.
enum class LegPhase : std::uint8_t { kUnknown = 0, kStance = 1, kSwing = 2 };

struct GaitPhaseSample {
  LegPhase left = LegPhase::kUnknown;
  LegPhase right = LegPhase::kUnknown;
  std::uint64_t sample_index = 0;
};

// Tracking over one gait cycle: from a left heel strike (the left leg entering stance) to the
// next; without gait phases (the 1-DOF rig) over fixed windows of fallback_cycle_samples.
struct CycleRms {
  double start_s = 0.0;  // sample time of the cycle's first sample
  double end_s = 0.0;    // of its end (the next cycle's start)
  std::array<double, kMaxJoints> tracking_error_rad{};      // RMS of pilot - exo
  std::array<double, kMaxJoints> interaction_torque_nm{};  // RMS
};

// One row of the recent window of the live page (decimated like tracking.csv).
struct RecentPoint {
  double time_s = 0.0;  // sample time
  std::array<double, kMaxJoints> tracking_error_rad{};
  std::array<double, kMaxJoints> interaction_torque_nm{};
};

struct ControllerStatusSample {
  double time_s = 0.0;  // monitor's elapsed time at arrival
  std::uint64_t stamp_ns = 0;
  bool learned_policy = false;
  std::uint64_t policy_version = 0;
  std::uint64_t deadline_misses = 0;  // cumulative
  double loop_period_mean_us = 0.0;
  double loop_jitter_us = 0.0;
  std::string reason;
  bool realtime = false;             // the 1 kHz thread runs SCHED_FIFO
  std::int32_t rt_priority = 0;
  bool allocation_counting = false;  // rt_thread_allocations is live
  std::uint64_t rt_thread_allocations = 0;
  std::uint64_t policy_snapshots_foreign = 0;  // from a writer other than the bound learner
  std::uint32_t policy_foreign_writers = 0;
};

struct LearnerStatusSample {
  double time_s = 0.0;
  std::uint64_t transitions_received = 0;
  std::uint64_t updates = 0;
  std::uint64_t policy_version = 0;
  double actor_loss = 0.0;
  double critic_loss = 0.0;
  std::uint64_t transitions_rejected = 0;
};

struct GatewayStatusSample {
  double time_s = 0.0;
  std::uint64_t frames_received = 0;
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_rejected = 0;
  double bus_load_percent = 0.0;
  std::uint32_t node_ok_mask = 0;
  // Command pairing and e2e latency, cumulative (GatewayStatus).
  std::uint64_t cycles_published = 0;
  std::uint64_t commands_on_time = 0;
  std::uint64_t commands_late = 0;
  std::uint64_t commands_duplicated = 0;
  std::uint64_t commands_stale = 0;
  std::uint64_t cycles_without_command = 0;
  std::uint64_t cycles_since_first_command = 0;
  metrics::LatencyHistogram latency_histogram{};
  double latency_max_us = 0.0;
  std::uint64_t commands_foreign = 0;
  std::uint32_t foreign_writers = 0;
  bool realtime = false;
  std::int32_t rt_priority = 0;
  bool allocation_counting = false;
  std::uint64_t rt_thread_allocations = 0;
};

// EstimatorStatus and GaitStatus: the input checks of the two sensor_frame readers, cumulative
// since the service started. What both readers check (can/sensor_frame_checks.hpp) is the base;
// last_rejection: the reason's name ("none", "joint_count", "node_status", "future_stamp",
// "plantar_pressure", "imu", "encoder_reading").
struct SensorFrameChecksSample {
  double time_s = 0.0;
  std::uint64_t frames_received = 0;
  std::uint64_t frames_accepted = 0;
  std::uint64_t frames_rejected = 0;  // whole frames, for any of the reader's reasons
  std::uint64_t joint_count_mismatches = 0;
  std::uint64_t node_status_invalid = 0;
  std::uint64_t future_stamps = 0;
  std::uint64_t repeated_frames = 0;
  std::uint64_t restarts = 0;
  std::uint64_t sensor_frames_lost = 0;
  std::string last_rejection = "none";
  std::uint64_t last_rejection_sample_index = 0;
};

// frames_rejected: joint_count + node_status + future_stamp.
struct EstimatorStatusSample : SensorFrameChecksSample {
  std::uint64_t imu_rejected = 0;               // IMU values of accepted frames
  std::uint64_t encoder_readings_rejected = 0;  // joint readings of accepted frames
  std::uint64_t skipped_samples = 0;
};

// frames_rejected: joint_count + node_status + future_stamp + plantar.
struct GaitStatusSample : SensorFrameChecksSample {
  std::uint64_t plantar_pressure_invalid = 0;
  std::uint64_t left_strides = 0;
  std::uint64_t right_strides = 0;
};

struct PolicySnapshotSample {
  double time_s = 0.0;
  std::uint64_t version = 0;
  std::size_t blob_bytes = 0;
};

// From the DDS Reader of a topic (gaps and reordering from header sequence numbers).
struct TopicCounters {
  std::uint64_t received = 0;
  std::uint64_t lost = 0;
  std::uint64_t reordered = 0;
  std::uint64_t monitor_dropped = 0;  // the monitor's own queue was full (it fell behind)
};

// One point of the 1 Hz status series (NaN where nothing was received yet).
struct StatusPoint {
  double time_s = 0.0;
  double controller_rate_hz = std::numeric_limits<double>::quiet_NaN();
  double loop_period_mean_us = std::numeric_limits<double>::quiet_NaN();
  double loop_jitter_us = std::numeric_limits<double>::quiet_NaN();
  double deadline_miss_percent = std::numeric_limits<double>::quiet_NaN();
  double deadline_misses = std::numeric_limits<double>::quiet_NaN();  // cumulative count
  double controller_policy_version = std::numeric_limits<double>::quiet_NaN();
  double snapshot_policy_version = std::numeric_limits<double>::quiet_NaN();
  double actor_loss = std::numeric_limits<double>::quiet_NaN();
  double critic_loss = std::numeric_limits<double>::quiet_NaN();
  double learner_updates = std::numeric_limits<double>::quiet_NaN();
  double bus_load_percent = std::numeric_limits<double>::quiet_NaN();
  double frames_rejected = std::numeric_limits<double>::quiet_NaN();
  // Since the previous status point (GatewayStatus differences).
  double e2e_latency_median_us = std::numeric_limits<double>::quiet_NaN();
  double e2e_latency_p99_us = std::numeric_limits<double>::quiet_NaN();
  double cycles_without_command_percent = std::numeric_limits<double>::quiet_NaN();
  double messages_lost = 0.0;  // all topics
  std::array<double, kMaxJoints> nmse{};  // running, whole run so far
};

// Plot series thinned 2:1 whenever it reaches its capacity, so hours of data stay bounded while
// the whole run remains visible.
class DecimatedSeries {
 public:
  explicit DecimatedSeries(std::size_t capacity = 100000) : capacity_(capacity) {}
  void add(double x, double y);
  const std::vector<double>& x() const { return x_; }
  const std::vector<double>& y() const { return y_; }

 private:
  std::size_t capacity_;
  std::uint64_t stride_ = 1;  // keep one offered point in stride_
  std::uint64_t offered_ = 0;
  std::vector<double> x_, y_;
};

// Mergeable first and second moments of one joint's tracking over a block of samples.
struct TrackingMoments {
  std::uint64_t samples = 0;
  double sum_sq_error = 0.0;
  double pilot_mean = 0.0;
  double pilot_m2 = 0.0;  // sum of squared deviations from the mean
  double sum_sq_interaction = 0.0;

  void add(double pilot, double exo, double interaction);
  void merge(const TrackingMoments& other);  // Chan et al. parallel variance
  double mse() const;
  double nmse() const;  // NaN when empty or the pilot did not move
  double rms_interaction() const;
};

class MonitorCore {
 public:
  explicit MonitorCore(const MonitorConfig& config);

  // Returns true when the sample is a decimated tracking row (see last_truth()).
  bool add_sim_truth(const SimTruthSample& sample);
  void add_joint_command(const JointCommandSample& sample);
  void add_gait_phase(const GaitPhaseSample& sample);
  void add_controller_status(const ControllerStatusSample& status);
  void add_learner_status(const LearnerStatusSample& status);
  void add_gateway_status(const GatewayStatusSample& status);
  void add_estimator_status(const EstimatorStatusSample& status) { last_estimator_ = status; }
  void add_gait_status(const GaitStatusSample& status) { last_gait_ = status; }
  void add_policy_snapshot(const PolicySnapshotSample& snapshot);
  void set_topic_counters(const std::string& topic, const TopicCounters& counters);
  // The same, and notes time_s as the topic's last sign of life when its received count grew.
  void set_topic_counters(const std::string& topic, const TopicCounters& counters, double time_s);
  // DDS-Security as the monitor's participant saw it (dds::DiscoveryRecorder).
  struct SecurityObservation {
    bool enabled = false;
    std::uint64_t participants_authenticated = 0;
    std::uint64_t participants_unauthenticated = 0;  // announced without credentials: refused
    std::uint64_t participants_rejected = 0;         // failed authentication / access control
  };
  void set_security(const SecurityObservation& security) { security_ = security; }
  const SecurityObservation& security() const { return security_; }

  // Appends a point to the 1 Hz status series (the shell calls it once per second).
  const StatusPoint& sample_status(double time_s);

  // --- Results -------------------------------------------------------------------------------
  const MonitorConfig& config() const { return config_; }
  const std::vector<std::string>& joints() const { return joint_names_; }
  const SimTruthSample& last_truth() const { return last_truth_; }
  std::uint64_t truth_samples() const { return truth_samples_; }
  std::uint64_t truth_repeated() const { return truth_repeated_; }
  std::uint64_t truth_joint_count_mismatches() const { return truth_joint_count_mismatches_; }

  metrics::TrackingSummary tracking(std::size_t joint) const { return tracking_[joint].summary(); }
  TrackingMoments first_half(std::size_t joint) const;
  TrackingMoments second_half(std::size_t joint) const;
  double max_abs_command_torque_nm(std::size_t joint) const { return max_command_torque_[joint]; }
  std::uint64_t commands() const { return commands_; }

  // NaN until a ControllerStatus with a positive period arrived.
  double controller_rate_hz() const;        // mean of 1e6 / period over the statuses
  double deadline_miss_percent() const;     // NaN until two statuses span some time
  const std::optional<ControllerStatusSample>& last_controller_status() const {
    return last_controller_;
  }
  std::uint64_t controller_statuses() const { return controller_statuses_; }
  const std::optional<LearnerStatusSample>& last_learner_status() const { return last_learner_; }
  const std::optional<GatewayStatusSample>& last_gateway_status() const { return last_gateway_; }
  const std::optional<EstimatorStatusSample>& last_estimator_status() const {
    return last_estimator_;
  }
  const std::optional<GaitStatusSample>& last_gait_status() const { return last_gait_; }
  double mean_bus_load_percent() const;  // over the gateway statuses; NaN without any
  double max_bus_load_percent() const { return max_bus_load_; }
  // Whole run, from the last GatewayStatus: NaN without one (or before the first command).
  double e2e_latency_quantile_us(double q) const;
  double cycles_without_command_percent() const;
  std::optional<std::uint64_t> last_snapshot_version() const { return last_snapshot_version_; }
  std::uint64_t snapshots() const { return snapshots_; }
  // The policy in force at the end: the controller's version if it reported, else the newest
  // snapshot's; nullopt when neither arrived.
  std::optional<std::uint64_t> policy_version_last() const;
  std::optional<double> first_learned_policy_time_s() const { return first_learned_time_s_; }

  const std::map<std::string, TopicCounters>& topic_counters() const { return topics_; }
  // Seconds since the topic's received count last grew (set_topic_counters with a time); NaN
  // when it never received anything.
  double topic_age_s(const std::string& topic, double time_s) const;

  // Gains in force per joint (decimated like the tracking series) and the newest.
  const DecimatedSeries& alpha_series(std::size_t joint) const { return alpha_plot_[joint]; }
  const DecimatedSeries& p_series(std::size_t joint) const { return p_plot_[joint]; }
  const DecimatedSeries& d_series(std::size_t joint) const { return d_plot_[joint]; }
  const JointGains& last_gains(std::size_t joint) const { return last_gains_[joint]; }
  // Deadline misses per second of the controller's clock between consecutive ControllerStatus
  // (x: the monitor's time at the newer one).
  const DecimatedSeries& deadline_miss_rate_series() const { return miss_rate_plot_; }
  // Gait phase bands (x: sample time, y: the LegPhase value; decimated) and heel strikes.
  const DecimatedSeries& left_phase_series() const { return left_phase_plot_; }
  const DecimatedSeries& right_phase_series() const { return right_phase_plot_; }
  std::uint64_t gait_phases() const { return gait_phases_; }
  const std::vector<std::uint64_t>& left_heel_strikes() const { return heel_strikes_; }
  // Completed cycles (the running one is left out), oldest first.
  std::vector<CycleRms> cycle_rms() const;
  bool cycles_from_gait() const { return !heel_strikes_.empty(); }
  // The newest config.recent_points tracking rows, oldest first.
  const std::vector<RecentPoint>& recent() const { return recent_; }
  std::uint64_t total_messages_lost() const;

  const std::vector<StatusPoint>& status_series() const { return status_series_; }
  // Decimated tracking series for plots (x = sample_index x sample period, s).
  const DecimatedSeries& pilot_series(std::size_t joint) const { return pilot_plot_[joint]; }
  const DecimatedSeries& exo_series(std::size_t joint) const { return exo_plot_[joint]; }
  const DecimatedSeries& interaction_series(std::size_t joint) const {
    return interaction_plot_[joint];
  }

  // One line for humans, e.g.
  //   t=12s ctrl 1000.1Hz jit 3.2us miss 0.02% nMSE lh 0.004 lk 0.010 rh 0.004 rk 0.011
  //   tau_rms lh 0.0156 lk 0.0312 rh 0.0149 rk 0.0301 N m policy v37 learned bus 57% lost 0
  std::string live_line(double time_s) const;

 private:
  TrackingMoments half(std::size_t joint, bool first) const;

  MonitorConfig config_;
  std::vector<std::string> joint_names_;
  SecurityObservation security_;
  // Tracking.
  bool truth_started_ = false;
  std::uint64_t first_index_ = 0;
  std::uint64_t last_index_ = 0;
  std::uint64_t truth_samples_ = 0;
  std::uint64_t truth_repeated_ = 0;
  std::uint64_t truth_joint_count_mismatches_ = 0;
  SimTruthSample last_truth_{};
  std::array<metrics::TrackingMetrics, kMaxJoints> tracking_{};
  std::vector<std::array<TrackingMoments, kMaxJoints>> blocks_;
  std::array<DecimatedSeries, kMaxJoints> pilot_plot_, exo_plot_, interaction_plot_;
  std::vector<RecentPoint> recent_;  // at most recent_points, oldest first
  // Commands.
  std::uint64_t commands_ = 0;
  std::array<DecimatedSeries, kMaxJoints> alpha_plot_, p_plot_, d_plot_;
  std::array<JointGains, kMaxJoints> last_gains_{};
  // Gait.
  std::uint64_t gait_phases_ = 0;
  LegPhase last_left_phase_ = LegPhase::kUnknown;
  std::vector<std::uint64_t> heel_strikes_;
  DecimatedSeries left_phase_plot_, right_phase_plot_;
  std::map<std::string, double> topic_alive_s_;
  std::array<double, kMaxJoints> max_command_torque_{};
  // Controller.
  std::optional<ControllerStatusSample> last_controller_;
  std::uint64_t controller_statuses_ = 0;
  double rate_sum_hz_ = 0.0;
  std::uint64_t rate_count_ = 0;
  double miss_increments_ = 0.0;
  double elapsed_periods_ = 0.0;
  std::optional<double> first_learned_time_s_;
  DecimatedSeries miss_rate_plot_;
  // Learner, gateway, snapshots.
  std::optional<LearnerStatusSample> last_learner_;
  std::optional<GatewayStatusSample> last_gateway_;
  std::optional<GatewayStatusSample> gateway_at_last_point_;  // for the per-interval figures
  std::optional<EstimatorStatusSample> last_estimator_;
  std::optional<GaitStatusSample> last_gait_;
  double bus_load_sum_ = 0.0;
  std::uint64_t bus_load_count_ = 0;
  double max_bus_load_ = std::numeric_limits<double>::quiet_NaN();
  std::optional<std::uint64_t> last_snapshot_version_;
  std::uint64_t snapshots_ = 0;
  // Topics and the status series.
  std::map<std::string, TopicCounters> topics_;
  std::vector<StatusPoint> status_series_;
};

}  // namespace exo::monitor
