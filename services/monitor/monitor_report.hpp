#pragma once
// What exo-monitor leaves in its output directory, built from a MonitorCore:
//   summary.json          the run's summary (schema below), written on exit
//   tracking.csv          per joint pilot/exo angle and interaction torque, every
//                         tracking_decimation samples (100 Hz)
//   status.csv            the 1 Hz status series (controller, learner, gateway, losses, nMSE)
//   tracking.png, interaction_torque.png, learner.png, timing.png, latency.png
//   cycle_rms.png         RMS tracking error and interaction torque per gait cycle, per joint
//   gains.png             alpha, P, D in force per joint (JointCommand.gains)
//   tracking_zoom.png     joint angles, interaction torque and the gait phases as a band: the
//                         whole run beside its last kZoomCycles gait cycles
//
// summary.json (NaN/unknown values are null):
//   duration_s, joints [names], controller_rate_hz, loop_period_mean_us, loop_jitter_us,
//   deadline_misses, deadline_miss_percent, policy_version_last, policy_source_last
//   ("learned" | "default_gains" | null), default_gains_reason, first_learned_policy_s,
//   policy_snapshots_received, policy_snapshot_version_last,
//   nmse / nmse_first_half / nmse_second_half / mse_rad2 / rms_interaction_torque_nm /
//   max_abs_command_torque_nm: {joint: value},
//   bus_load_percent (mean over gateway statuses), bus_load_percent_max, can_frames_rejected,
//   e2e_latency_us: {median, p99, p999, max, samples} (GatewayStatus histogram, 10 us bins; the
//   quantiles are bin centres), cycles_without_command_percent (of the cycles after the first
//   command), gateway_commands: {on_time, late, duplicated, stale, foreign, foreign_writers,
//   cycles, cycles_without_command, cycles_since_first_command},
//   realtime: {controller, gateway: {sched_fifo, priority, rt_thread_allocations (null unless
//   counting)} | null},
//   foreign_writers: {joint_command (gateway), policy_snapshot (controller): {rejected, writers}
//   | null}: samples of writers other than the bound one, never used,
//   security: {dds_security, participants_authenticated, participants_unauthenticated,
//   participants_rejected}: DDS-Security as the monitor's participant saw it (the demo adds mode),
//   messages_received / messages_lost / messages_reordered / monitor_dropped: {topic: count},
//   sim_truth_samples, sim_truth_repeated, joint_commands,
//   learner: {updates, transitions_received, transitions_rejected, policy_version, actor_loss,
//   critic_loss} | null,
//   estimator: {frames_received, frames_accepted, frames_rejected, rejected: {joint_count,
//   node_status, future_stamp, imu, encoder_reading}, repeated_frames, skipped_samples, restarts,
//   sensor_frames_lost, last_rejection, last_rejection_sample_index} | null (EstimatorStatus),
//   gait: {frames_received, frames_accepted, frames_rejected, rejected: {joint_count, node_status,
//   future_stamp, plantar_pressure}, repeated_frames, restarts, strides: {left, right},
//   sensor_frames_lost, last_rejection, last_rejection_sample_index} | null (GaitStatus): the last
//   status of each sensor_frame reader; imu and encoder_reading are values of accepted frames
//   left unused, the other reasons frames rejected whole.
// A "processes" key is left to the launcher (deploy/exo), which merges it in.
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "io/csv_writer.hpp"
#include "monitor_core.hpp"
#include "plot/figure.hpp"

namespace exo::monitor {

nlohmann::json summary_json(const MonitorCore& core, double duration_s);

// Figures of what the core has so far (never empty: a panel without data shows no lines).
plot::Figure tracking_figure(const MonitorCore& core);
plot::Figure interaction_torque_figure(const MonitorCore& core);
plot::Figure learner_figure(const MonitorCore& core);
plot::Figure timing_figure(const MonitorCore& core);
plot::Figure latency_figure(const MonitorCore& core);  // with deadline misses over time
plot::Figure cycle_rms_figure(const MonitorCore& core);
plot::Figure gains_figure(const MonitorCore& core);
inline constexpr std::size_t kZoomCycles = 3;
// Two columns: the whole run, and its last kZoomCycles cycles (the last 3 s without cycles).
std::vector<plot::Figure> tracking_zoom_figures(const MonitorCore& core);

// The CSV logs and PNG files of one run directory. Throws std::runtime_error naming the path
// when the directory cannot be created or a file cannot be written.
class MonitorRecorder {
 public:
  MonitorRecorder(const std::string& directory, const MonitorCore& core);

  // After MonitorCore::add_sim_truth returned true.
  void write_tracking_row(const MonitorCore& core);
  // After MonitorCore::sample_status.
  void write_status_row(const MonitorCore& core, const StatusPoint& point);
  void write_plots(const MonitorCore& core);  // atomic rewrites
  void write_summary(const MonitorCore& core, double duration_s);
  void flush();
  const std::string& directory() const { return directory_; }

 private:
  std::string directory_;
  std::size_t joints_;
  std::unique_ptr<io::CsvWriter> tracking_;
  std::unique_ptr<io::CsvWriter> status_;
};

}  // namespace exo::monitor
