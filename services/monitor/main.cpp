// exo-monitor: subscribes to every topic of the cluster, computes the run's metrics
// (MonitorCore), prints a live summary line every second on stdout, writes CSV logs and PNG plots
// into --out periodically and summary.json on exit. With --http it also serves a live page
// (live_page.hpp) from threads of its own; the main thread hands it a JSON snapshot twice a second.
//
// It must never slow the 1 kHz producers: it only reads, with the topics' best-effort profiles
// (the reliable batch/policy profiles are KEEP_LAST, so a slow monitor costs a writer nothing).
// The DDS listener threads only copy a few numbers into bounded queues (a full queue drops and
// counts, rt::BoundedQueue); metrics, files and plots are done by the main thread.
#include <chrono>
#include <cstdio>
#include <exception>
#include <memory>
#include <thread>
#include <vector>

#include "dds/topics.hpp"
#include "io/csv_writer.hpp"
#include "live_page.hpp"
#include "monitor_core.hpp"
#include "monitor_report.hpp"
#include "rt/bounded_queue.hpp"
#include "service/node.hpp"
#include "service/option_checks.hpp"

namespace {

using namespace exo;

namespace topics = dds::topics;

// Bounded hand-over from a DDS listener thread to the main thread; preallocated, so the
// listener never allocates. Full: the sample is dropped and counted.
template <class T>
using SampleQueue = rt::BoundedQueue<T>;

constexpr std::size_t kQueueCapacity = 8192;  // 8 s of a 1 kHz stream

monitor::TopicCounters counters_of(const dds::ReaderCounters& c, std::uint64_t dropped) {
  return {c.received, c.lost, c.reordered, dropped};
}

const char* to_string(msg::SensorFrameRejection reason) {
  switch (reason) {
    case msg::SENSOR_FRAME_REJECTION_NONE: return "none";
    case msg::SENSOR_FRAME_REJECTION_JOINT_COUNT: return "joint_count";
    case msg::SENSOR_FRAME_REJECTION_NODE_STATUS: return "node_status";
    case msg::SENSOR_FRAME_REJECTION_FUTURE_STAMP: return "future_stamp";
    case msg::SENSOR_FRAME_REJECTION_PLANTAR_PRESSURE: return "plantar_pressure";
    case msg::SENSOR_FRAME_REJECTION_IMU: return "imu";
    case msg::SENSOR_FRAME_REJECTION_ENCODER_READING: return "encoder_reading";
  }
  return "unknown";  // a newer peer's reason
}

// What EstimatorStatus and GaitStatus both carry (monitor::SensorFrameChecksSample).
template <class Status>
void to_checks_sample(const Status& in, double now, monitor::SensorFrameChecksSample& s) {
  s.time_s = now;
  s.frames_received = in.frames_received();
  s.frames_accepted = in.frames_accepted();
  s.frames_rejected = in.frames_rejected();
  s.joint_count_mismatches = in.joint_count_mismatches();
  s.node_status_invalid = in.node_status_invalid();
  s.future_stamps = in.future_stamps();
  s.repeated_frames = in.repeated_frames();
  s.restarts = in.restarts();
  s.sensor_frames_lost = in.sensor_frames_lost();
  s.last_rejection = to_string(in.last_rejection());
  s.last_rejection_sample_index = in.last_rejection_sample_index();
}

monitor::EstimatorStatusSample to_sample(const msg::EstimatorStatus& in, double now) {
  monitor::EstimatorStatusSample s;
  to_checks_sample(in, now, s);
  s.imu_rejected = in.imu_rejected();
  s.encoder_readings_rejected = in.encoder_readings_rejected();
  s.skipped_samples = in.skipped_samples();
  return s;
}

monitor::GaitStatusSample to_sample(const msg::GaitStatus& in, double now) {
  monitor::GaitStatusSample s;
  to_checks_sample(in, now, s);
  s.plantar_pressure_invalid = in.plantar_pressure_invalid();
  s.left_strides = in.left_strides();
  s.right_strides = in.right_strides();
  return s;
}

monitor::GatewayStatusSample to_sample(const msg::GatewayStatus& in, double now) {
  static_assert(std::tuple_size<std::decay_t<decltype(in.e2e_latency_histogram())>>::value ==
                    metrics::kLatencyBins,
                "GatewayStatus.e2e_latency_histogram must have metrics::kLatencyBins bins");
  monitor::GatewayStatusSample s;
  s.time_s = now;
  s.frames_received = in.frames_received();
  s.frames_sent = in.frames_sent();
  s.frames_rejected = in.frames_rejected();
  s.bus_load_percent = in.bus_load_percent();
  s.node_ok_mask = in.node_ok_mask();
  s.cycles_published = in.cycles_published();
  s.commands_on_time = in.commands_on_time();
  s.commands_late = in.commands_late();
  s.commands_duplicated = in.commands_duplicated();
  s.commands_stale = in.commands_stale();
  s.cycles_without_command = in.cycles_without_command();
  s.cycles_since_first_command = in.cycles_since_first_command();
  s.latency_histogram = in.e2e_latency_histogram();
  s.latency_max_us = in.e2e_latency_max_us();
  s.commands_foreign = in.commands_foreign();
  s.foreign_writers = in.foreign_writers();
  s.realtime = in.realtime();
  s.rt_priority = in.rt_priority();
  s.allocation_counting = in.allocation_counting();
  s.rt_thread_allocations = in.rt_thread_allocations();
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  service::ServiceOptions options(
      "exo-monitor",
      "Cluster monitor: tracking nMSE against simulator truth, interaction torque, loop timing, "
      "deadline misses, message gaps, CAN bus load, learner losses. Live line on stdout; CSV, "
      "PNG and summary.json in --out.");
  std::size_t joints = 4;
  std::string out_dir = "out";
  double plot_period_s = 10.0;
  std::uint64_t tracking_decimation = 10;
  double duration_s = 0.0;
  bool live = true;
  std::string http;
  double http_linger_s = 0.0;
  options.add("joints", joints, "4 (HUALEX: left_hip left_knee right_hip right_knee) or 1 "
                                "(1-DOF rig: rig_joint)")
      ->check(CLI::IsMember({1, 4}));
  options.add("out", out_dir, "output directory (created): CSV, PNG, summary.json");
  options.add("plot_period_s", plot_period_s, "rewrite the PNG plots every this many seconds")
      ->check(service::positive());
  options.add("tracking_decimation", tracking_decimation,
              "one tracking.csv row / plot point per this many samples (10: 100 Hz)")
      ->check(CLI::Range(1, 1000000));
  options.add("duration_s", duration_s, "stop by itself after this many seconds (0: on signal)")
      ->check(service::non_negative());
  options.add("live", live, "print the live summary line every second on stdout");
  options.add("http", http,
              "serve the live page at PORT (127.0.0.1) or ADDRESS:PORT (IPv4; 0.0.0.0: every "
              "interface); \"\": off")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            if (text.empty()) return {};
            try {
              monitor::parse_http_endpoint(text);
            } catch (const std::invalid_argument& e) {
              return e.what();
            }
            return {};
          },
          "PORT|ADDRESS:PORT"));
  options.add("http_linger_s", http_linger_s,
              "with http: keep serving the final page (= summary.json) this many seconds after the "
              "run ends")
      ->check(service::non_negative());
  return service::run_node(options, argc, argv, [&](service::Node& node) {
    auto& log = node.log();
    std::unique_ptr<monitor::MonitorCore> core;
    std::unique_ptr<monitor::MonitorRecorder> recorder;
    std::unique_ptr<monitor::LivePageServer> page;
    service::validate_config([&] {
      if (!(plot_period_s > 0.0)) throw std::invalid_argument("plot_period_s must be > 0");
      if (!(duration_s >= 0.0)) throw std::invalid_argument("duration_s must be >= 0");
      monitor::MonitorConfig config;
      config.joint_count = joints;
      config.tracking_decimation = tracking_decimation;
      core = std::make_unique<monitor::MonitorCore>(config);
      recorder = std::make_unique<monitor::MonitorRecorder>(out_dir, *core);
      // Bound before DDS starts: a port in use is a configuration error like a bad value.
      if (!http.empty()) {
        page = std::make_unique<monitor::LivePageServer>(monitor::parse_http_endpoint(http));
      }
    });

    const auto start = std::chrono::steady_clock::now();
    const auto elapsed_s = [&] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };
    dds::DdsContext& context = node.dds();
    SampleQueue<monitor::SimTruthSample> truth_queue(kQueueCapacity);
    SampleQueue<monitor::JointCommandSample> command_queue(kQueueCapacity);
    SampleQueue<monitor::GaitPhaseSample> gait_queue(kQueueCapacity);

    // 1 kHz streams: callbacks (a depth-1 history polled would count overwritten samples as lost).
    dds::Reader truth_reader(
        context, topics::kSimTruth.with_profile(dds::qos::kStream1kHzLog), [&](const msg::SimTruth& m, const dds::SampleMeta&) {
          monitor::SimTruthSample s;
          s.joint_count = m.joint_count();
          for (std::size_t j = 0; j < monitor::kMaxJoints; ++j) {
            s.pilot_position_rad[j] = m.pilot_position()[j];
            s.exo_position_rad[j] = m.exo_position()[j];
            s.interaction_torque_nm[j] = m.interaction_torque()[j];
          }
          s.sample_index = m.sample_index();
          truth_queue.push(s);
        });
    dds::Reader command_reader(
        context, topics::kJointCommand.with_profile(dds::qos::kStream1kHzLog),
        [&](const msg::JointCommand& m, const dds::SampleMeta&) {
          monitor::JointCommandSample s;
          s.joint_count = m.joint_count();
          for (std::size_t j = 0; j < monitor::kMaxJoints; ++j) {
            s.torque_nm[j] = m.torque()[j];
            s.gains[j] = {m.gains()[j].alpha(), m.gains()[j].p(), m.gains()[j].d()};
          }
          s.sample_index = m.sample_index();
          command_queue.push(s);
        });
    // Counted only (received/lost/reordered by the Reader from header sequence numbers).
    dds::Reader sensor_reader(context, topics::kSensorFrame, [](const msg::SensorFrame&, const dds::SampleMeta&) {});
    dds::Reader state_reader(context, topics::kJointState, [](const msg::JointState&, const dds::SampleMeta&) {});
    dds::Reader gait_reader(context, topics::kGaitPhase, [&](const msg::GaitPhase& m, const dds::SampleMeta&) {
      const auto phase = [](msg::LegPhase p) {
        return p == msg::PHASE_STANCE ? monitor::LegPhase::kStance
               : p == msg::PHASE_SWING ? monitor::LegPhase::kSwing
                                       : monitor::LegPhase::kUnknown;
      };
      gait_queue.push({phase(m.left()), phase(m.right()), m.sample_index()});
    });
    dds::Reader batch_reader(context, topics::kTransitionBatch, [](const msg::TransitionBatch&, const dds::SampleMeta&) {});
    // 1 Hz status and the policy: polled by the main thread.
    dds::Reader controller_reader(context, topics::kControllerStatus);
    dds::Reader learner_reader(context, topics::kLearnerStatus);
    dds::Reader gateway_reader(context, topics::kGatewayStatus);
    dds::Reader estimator_status_reader(context, topics::kEstimatorStatus);
    dds::Reader gait_status_reader(context, topics::kGaitStatus);
    dds::Reader policy_reader(context, topics::kPolicySnapshot);

    std::vector<monitor::SimTruthSample> truths;
    std::vector<monitor::JointCommandSample> commands;
    std::vector<monitor::GaitPhaseSample> phases;
    truths.reserve(kQueueCapacity);
    commands.reserve(kQueueCapacity);
    phases.reserve(kQueueCapacity);
    msg::ControllerStatus controller_status;
    msg::LearnerStatus learner_status;
    msg::GatewayStatus gateway_status;
    msg::EstimatorStatus estimator_status;
    msg::GaitStatus gait_status;
    msg::PolicySnapshot policy;

    const auto process = [&] {
      truth_queue.drain(truths);
      for (const auto& s : truths) {
        if (core->add_sim_truth(s)) recorder->write_tracking_row(*core);
      }
      truths.clear();
      command_queue.drain(commands);
      for (const auto& s : commands) core->add_joint_command(s);
      commands.clear();
      gait_queue.drain(phases);
      for (const auto& s : phases) core->add_gait_phase(s);
      phases.clear();
      const double now = elapsed_s();
      while (controller_reader.take_next(controller_status)) {
        monitor::ControllerStatusSample s;
        s.time_s = now;
        s.stamp_ns = controller_status.header().stamp_ns();
        s.learned_policy = controller_status.policy_source() == msg::POLICY_LEARNED;
        s.policy_version = controller_status.policy_version();
        s.deadline_misses = controller_status.deadline_misses();
        s.loop_period_mean_us = controller_status.loop_period_mean_us();
        s.loop_jitter_us = controller_status.loop_jitter_us();
        s.reason = controller_status.reason();
        s.realtime = controller_status.realtime();
        s.rt_priority = controller_status.rt_priority();
        s.allocation_counting = controller_status.allocation_counting();
        s.rt_thread_allocations = controller_status.rt_thread_allocations();
        s.policy_snapshots_foreign = controller_status.policy_snapshots_foreign();
        s.policy_foreign_writers = controller_status.policy_foreign_writers();
        core->add_controller_status(s);
      }
      while (learner_reader.take_next(learner_status)) {
        core->add_learner_status({now, learner_status.transitions_received(),
                                  learner_status.updates(), learner_status.policy_version(),
                                  learner_status.actor_loss(), learner_status.critic_loss(),
                                  learner_status.transitions_rejected()});
      }
      while (gateway_reader.take_next(gateway_status)) core->add_gateway_status(to_sample(gateway_status, now));
      while (estimator_status_reader.take_next(estimator_status)) {
        core->add_estimator_status(to_sample(estimator_status, now));
      }
      while (gait_status_reader.take_next(gait_status)) {
        core->add_gait_status(to_sample(gait_status, now));
      }
      while (policy_reader.take_next(policy)) {
        core->add_policy_snapshot({now, policy.version(), policy.blob().size()});
      }
    };
    const auto update_counters = [&](double now) {
      const auto set = [&](const char* topic, const dds::ReaderCounters& c, std::uint64_t dropped) {
        core->set_topic_counters(topic, counters_of(c, dropped), now);
      };
      set("sim_truth", truth_reader.counters(), truth_queue.dropped());
      set("joint_command", command_reader.counters(), command_queue.dropped());
      set("sensor_frame", sensor_reader.counters(), 0);
      set("joint_state", state_reader.counters(), 0);
      set("gait_phase", gait_reader.counters(), gait_queue.dropped());
      set("transition_batch", batch_reader.counters(), 0);
      set("controller_status", controller_reader.counters(), 0);
      set("learner_status", learner_reader.counters(), 0);
      set("gateway_status", gateway_reader.counters(), 0);
      set("estimator_status", estimator_status_reader.counters(), 0);
      set("gait_status", gait_status_reader.counters(), 0);
      set("policy_snapshot", policy_reader.counters(), 0);
      const auto security = context.discovery().security_counters();
      core->set_security({context.config().security.enabled, security.authenticated,
                          security.unauthenticated, security.rejected});
    };
    const auto plots = [&] {
      try {
        recorder->write_plots(*core);
      } catch (const std::exception& e) {
        log.warn("plots not written: {}", e.what());
      }
    };

    log.info("ready joints={} out={} domain={} topic_prefix={}", joints, out_dir,
             node.common().domain_id, node.common().topic_prefix);
    if (page) log.info("live page at {}", page->endpoint().url());
    // The page's snapshot: built on this thread, handed over as one string (LivePageServer).
    const auto publish_page = [&](double now) {
      if (page) page->publish(monitor::live_json(*core, now).dump());
    };
    node.ready("monitoring");
    double next_status_s = 1.0;
    double next_plot_s = plot_period_s;
    double next_page_s = 0.5;
    while (node.running()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      node.watchdog();
      process();
      const double now = elapsed_s();
      if (now >= next_status_s) {
        next_status_s += 1.0;
        update_counters(now);
        recorder->write_status_row(*core, core->sample_status(now));
        recorder->flush();
        if (live) {
          std::printf("%s\n", core->live_line(now).c_str());
          std::fflush(stdout);
        }
      }
      if (page && now >= next_page_s) {
        next_page_s += 0.5;
        update_counters(now);
        publish_page(now);
      }
      if (now >= next_plot_s) {
        next_plot_s += plot_period_s;
        plots();
      }
      if (duration_s > 0.0 && now >= duration_s) break;
    }
    node.stopping();
    process();
    const double duration = elapsed_s();
    update_counters(duration);
    recorder->write_status_row(*core, core->sample_status(duration));
    recorder->flush();
    plots();
    recorder->write_summary(*core, duration);
    if (page) {
      nlohmann::json final_page = monitor::live_json(*core, duration);
      final_page["live"]["final"] = true;  // what summary.json holds, number for number
      page->publish(final_page.dump());
      if (http_linger_s > 0.0) {
        log.info("serving the final page at {} for {:.1f} s", page->endpoint().url(), http_linger_s);
        std::this_thread::sleep_for(std::chrono::duration<double>(http_linger_s));
      }
    }
    log.info("stopped duration_s={:.1f} sim_truth_samples={} messages_lost={} summary={}/summary.json",
             duration, core->truth_samples(), core->total_messages_lost(), out_dir);
    return service::kExitOk;
  });
}
