// exo-estimator: SensorFrame -> JointState (ticks -> theta, theta_dot, theta_ddot per joint;
// IMU + hips -> walking speed). Event-driven: the core runs in the sensor_frame reader's
// callback (a few hundred flops, allocation-free), and the JointState goes out in the same call,
// so the estimator adds no queueing delay. The stamp is the SensorFrame's (sensing time).
// The input checks' counters go out as EstimatorStatus every status_period_ms from the main
// thread (off the 1 kHz path, like the gateway's GatewayStatus), and are logged as they grow.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <memory>
#include <thread>

#include "can/sensor_frame_status.hpp"
#include "dds/topics.hpp"
#include "estimator_core.hpp"
#include "estimator_main.hpp"
#include "rt/mailbox.hpp"
#include "rt/realtime.hpp"
#include "service/node.hpp"
#include "service/option_checks.hpp"

namespace {

namespace topics = exo::dds::topics;

// What the main thread reports, handed over from the callback that steps the core.
struct EstimatorReport {
  exo::estimator::EstimatorCounters counters;
  double walking_speed_mps = 0.0;
  std::uint64_t rejected_readings = 0;  // encoder readings, every joint
  std::uint64_t reacquisitions = 0;     // joint filters restarted on their readings, every joint
};

exo::estimator::SensorSample to_sample(const exo::msg::SensorFrame& frame) {
  exo::estimator::SensorSample s;
  s.joint_count = frame.joint_count();
  for (std::size_t j = 0; j < exo::estimator::kMaxJoints; ++j) {
    s.encoder_ticks[j] = frame.encoder_ticks()[j];
  }
  s.node_ok_mask = frame.node_ok_mask();
  for (std::size_t i = 0; i < 3; ++i) {
    s.imu_acceleration_mps2[i] = frame.imu_acceleration()[i];
    s.imu_angular_rate_radps[i] = frame.imu_angular_rate()[i];
  }
  s.sample_index = frame.sample_index();
  for (std::size_t j = 0; j < exo::estimator::kMaxJoints; ++j)
    s.node_status[j] = frame.node_status()[j];
  s.stamp_ns = frame.header().stamp_ns();
  return s;
}

void to_message(const exo::estimator::JointStateSample& s, exo::msg::JointState& msg) {
  msg.joint_count(s.joint_count);
  for (std::size_t j = 0; j < exo::estimator::kMaxJoints; ++j) {
    msg.position()[j] = s.position_rad[j];
    msg.velocity()[j] = s.velocity_radps[j];
    msg.acceleration()[j] = s.acceleration_radps2[j];
  }
  msg.walking_speed(s.walking_speed_mps);
  msg.sample_index(s.sample_index);
}

// The report as EstimatorStatus (counters since start-up; idl/status.idl).
void to_status(const EstimatorReport& report, std::uint64_t frames_lost,
               exo::msg::EstimatorStatus& out) {
  const auto& c = report.counters;
  out.frames_received(c.frames);
  out.frames_accepted(c.frames - c.rejected_frames());
  out.frames_rejected(c.rejected_frames());
  exo::can::fill_sensor_frame_rejections(c, out);
  out.imu_rejected(c.imu_rejected);
  out.encoder_readings_rejected(report.rejected_readings);
  out.repeated_frames(c.repeated_frames);
  out.skipped_samples(c.skipped_samples);
  out.restarts(c.restarts);
  out.sensor_frames_lost(frames_lost);
}

}  // namespace

int exo::services::estimator_main(int argc, char** argv) {
  exo::service::ServiceOptions options(
      "exo-estimator",
      "Joint state estimator: encoder ticks -> (theta, theta_dot, theta_ddot) per joint, IMU -> "
      "walking speed. Reads sensor_frame, writes joint_state.");
  std::size_t joints = 4;
  double jerk_density = exo::estimation::JointStateEstimatorConfig{}.jerk_density;
  double leg_length_m = exo::estimator::WalkingSpeedConfig{}.leg_length_m;
  int status_period_ms = 1000;
  int encoder_bits = 0;
  options.add("joints", joints, "active joints: 4 (HUALEX) or 1 (1-DOF rig; walking speed 0)")
      ->check(CLI::IsMember({1, 4}));
  options.add("jerk_density", jerk_density,
              "white-jerk spectral density of the joint filters, rad^2/s^5 (bandwidth vs noise)")
      ->check(exo::service::positive());
  options
      .add("encoder_bits", encoder_bits,
           "the joints' encoders, bits per revolution, 10..19 (sensor_frame carries the feedback "
           "frame's 19-bit ticks; the filter's noise model needs the true resolution); 0: the "
           "plant's, 17 with --joints 1, 19 with 4. exo-sim-nodes --encoder-bits must agree")
      ->check(CLI::Range(0, 19));
  options.add("leg_length_m", leg_length_m, "hip-to-floor leg length for the cadence speed, m")
      ->check(exo::service::positive());
  options.add("status_period_ms", status_period_ms, "EstimatorStatus period")
      ->check(CLI::Range(10, 3600000));
  return exo::service::run_node(options, argc, argv, [&](exo::service::Node& node) {
    exo::estimator::EstimatorConfig config;
    config.joint_count = joints;
    config.joint.jerk_density = jerk_density;
    config.encoder_bits = encoder_bits;
    config.walking_speed.leg_length_m = leg_length_m;
    auto core = exo::service::validate_config(
        [&] { return std::make_unique<exo::estimator::EstimatorCore>(config); });

    exo::dds::Writer writer(node.dds(), topics::kJointState);
    exo::dds::Writer status_writer(node.dds(), topics::kEstimatorStatus);
    exo::rt::Mailbox<EstimatorReport> report;  // the callback steps the core; main reports
    exo::msg::JointState state;
    exo::dds::Reader reader(
        node.dds(), topics::kSensorFrame,
        [&](const exo::msg::SensorFrame& frame, const exo::dds::SampleMeta&) {
          exo::estimator::SensorSample sample = to_sample(frame);
          sample.received_ns = exo::rt::monotonic_ns();
          to_message(core->step(sample), state);
          // A rejected frame (input checks, estimator_core.hpp): nothing out.
          if (!core->rejected()) writer.publish(state, frame.header().stamp_ns());
          std::uint64_t readings = 0, reacquisitions = 0;
          for (std::size_t j = 0; j < joints; ++j) {
            readings += core->rejected_readings(j);
            reacquisitions += core->reacquisitions(j);
          }
          report.write(
              {core->counters(), core->output().walking_speed_mps, readings, reacquisitions});
        });

    // The 1 kHz path is the reader's callback on Fast DDS's receive thread, which inherited the
    // real-time policy run_node gave this thread; this one only reports: SCHED_OTHER from here.
    exo::rt::make_thread_normal();
    auto& log = node.log();
    log.info("ready joints={} encoder_bits={} jerk_density={} domain={} topic_prefix={}", joints,
             core->config().encoder_bits, jerk_density, node.common().domain_id,
             node.common().topic_prefix);
    node.ready("estimating");
    EstimatorReport last;
    std::uint64_t logged_rejections = 0;
    // A rejection is logged when the counters grew (at most every 50 ms, with the totals).
    auto log_rejections = [&] {
      const auto& c = last.counters;
      const std::uint64_t readings = last.rejected_readings;
      const std::uint64_t total = c.rejected_frames() + c.imu_rejected + readings;
      if (total == logged_rejections) return;
      logged_rejections = total;
      log.warn(
          "sensor_frame input rejected: frames joint_count={} node_status={} future_stamp={}; "
          "imu_values={} encoder_readings={} (joint filters restarted on agreeing readings: {})",
          c.joint_count_mismatches, c.node_status_invalid, c.future_stamps, c.imu_rejected,
          readings, last.reacquisitions);
    };
    exo::msg::EstimatorStatus status;
    exo::service::PeriodicSchedule status_due(static_cast<std::uint64_t>(status_period_ms) *
                                              1'000'000ULL);
    const auto poll = std::chrono::milliseconds(std::min(50, status_period_ms));
    exo::service::PeriodicSchedule every_10s(10'000'000'000ULL);
    while (node.running()) {
      std::this_thread::sleep_for(poll);
      node.watchdog();
      report.take(last);
      log_rejections();
      if (status_due.due()) {
        to_status(last, reader.counters().lost, status);
        status_writer.publish(status);
      }
      if (!every_10s.due()) continue;
      const auto& c = last.counters;
      log.info("frames={} skipped_samples={} repeated={} node_not_ok=[{},{},{},{}] lost_in={} "
               "speed_mps={:.2f}",
               c.frames, c.skipped_samples, c.repeated_frames, c.node_not_ok_samples[0],
               c.node_not_ok_samples[1], c.node_not_ok_samples[2], c.node_not_ok_samples[3],
               reader.counters().lost, last.walking_speed_mps);
    }
    node.stopping();
    report.take(last);
    log_rejections();
    const auto& c = last.counters;
    log.info(
        "stopped frames={} published={} skipped_samples={} long_gaps={} repeated={} "
        "restarts={} rejected_frames={} joint_count_mismatches={} node_status_invalid={} "
        "future_stamps={} imu_rejected={} sensor_frames_lost={} encoder_readings_rejected={} "
        "filter_reacquisitions={}",
        c.frames, writer.counters().written, c.skipped_samples, c.long_gaps, c.repeated_frames,
        c.restarts, c.rejected_frames(), c.joint_count_mismatches, c.node_status_invalid,
        c.future_stamps, c.imu_rejected, reader.counters().lost, last.rejected_readings,
        last.reacquisitions);
    return exo::service::kExitOk;
  });
}
