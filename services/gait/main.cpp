// exo-gait: SensorFrame plantar pressures -> GaitPhase (per-leg stance/swing and gait-cycle
// progress). Event-driven: the classifier runs in the sensor_frame reader's callback
// (allocation-free, microseconds) and the GaitPhase goes out in the same call, stamped with the
// SensorFrame's sensing time and carrying its sample_index. The input checks' counters go out as
// GaitStatus every status_period_ms from the main thread (off the 1 kHz path, like the gateway's
// GatewayStatus), and are logged as they grow.
//
// With --joints 1 (the 1-DOF rig: no feet, no plantar sensors) there is nothing to classify: the
// service logs that and exits 0 without joining DDS, so a launcher may start it for either plant.
#include <algorithm>
#include <chrono>
#include <memory>
#include <thread>

#include "can/sensor_frame_status.hpp"
#include "dds/topics.hpp"
#include "gait_core.hpp"
#include "gait_main.hpp"
#include "rt/mailbox.hpp"
#include "rt/realtime.hpp"
#include "service/node.hpp"

namespace {

namespace topics = exo::dds::topics;

// What the main thread reports, handed over from the callback that steps the core.
struct GaitReport {
  exo::gait::GaitCoreCounters counters;
  exo::gait::LegPhase left = exo::gait::LegPhase::unknown, right = exo::gait::LegPhase::unknown;
  exo::gait::GaitPhaseCounters left_classifier, right_classifier;
};

exo::msg::LegPhase to_message(exo::gait::LegPhase phase) {
  switch (phase) {
    case exo::gait::LegPhase::stance: return exo::msg::PHASE_STANCE;
    case exo::gait::LegPhase::swing: return exo::msg::PHASE_SWING;
    case exo::gait::LegPhase::unknown: break;
  }
  return exo::msg::PHASE_UNKNOWN;
}

// The report as GaitStatus (counters since start-up; idl/status.idl).
void to_status(const GaitReport& report, std::uint64_t frames_lost, exo::msg::GaitStatus& out) {
  const auto& c = report.counters;
  out.frames_received(c.frames);
  out.frames_accepted(c.frames - c.rejected_frames());
  out.frames_rejected(c.rejected_frames());
  exo::can::fill_sensor_frame_rejections(c, out);
  out.plantar_pressure_invalid(c.pressure_invalid);
  out.repeated_frames(c.repeated_frames);
  out.restarts(c.restarts);
  out.left_strides(c.left_strides);
  out.right_strides(c.right_strides);
  out.sensor_frames_lost(frames_lost);
}

}  // namespace

int exo::services::gait_main(int argc, char** argv) {
  exo::service::ServiceOptions options(
      "exo-gait",
      "Gait phase classifier: plantar pressures -> per-leg stance/swing and gait-cycle progress. "
      "Reads sensor_frame, writes gait_phase.");
  std::size_t joints = 4;
  double load_on_fraction = exo::gait::GaitPhaseClassifierConfig{}.load_on_fraction;
  double load_off_fraction = exo::gait::GaitPhaseClassifierConfig{}.load_off_fraction;
  int status_period_ms = 1000;
  double plantar_timeout_ms = 1e3 * exo::gait::GaitPhaseClassifierConfig{}.max_unmeasured_s;
  options.add("joints", joints, "active joints: 4 (HUALEX) or 1 (1-DOF rig: nothing to classify, "
                                "exits 0)")
      ->check(CLI::IsMember({1, 4}));
  options.add("load_on_fraction", load_on_fraction,
              "foot load fraction (of its adapted range) that starts a stance")
      ->check(CLI::Range(0.0, 1.0));
  options.add("load_off_fraction", load_off_fraction,
              "foot load fraction that ends a stance (hysteresis: < load_on_fraction)")
      ->check(CLI::Range(0.0, 1.0));
  options
      .add("plantar_timeout_ms", plantar_timeout_ms,
           "a foot without a plantar value this long (its source stopped) is classified "
           "unknown, no load, until it reports again (logged, counted); 0: off")
      ->check(CLI::Range(0.0, 10000.0));
  options.add("status_period_ms", status_period_ms, "GaitStatus period")
      ->check(CLI::Range(10, 3600000));
  return exo::service::run_node(options, argc, argv, [&](exo::service::Node& node) {
    auto& log = node.log();
    if (joints != 1 && joints != 4) {
      throw exo::service::ConfigError("joints must be 1 or 4, got " + std::to_string(joints));
    }
    if (joints == 1) {
      log.info("joints=1 (1-DOF rig): no feet, nothing to classify; exiting");
      return exo::service::kExitOk;
    }
    exo::gait::GaitCoreConfig config;
    config.classifier.load_on_fraction = load_on_fraction;
    config.classifier.load_off_fraction = load_off_fraction;
    config.classifier.max_unmeasured_s = 1e-3 * plantar_timeout_ms;
    auto core = exo::service::validate_config(
        [&] { return std::make_unique<exo::gait::GaitCore>(config); });

    exo::dds::Writer writer(node.dds(), topics::kGaitPhase);
    exo::dds::Writer status_writer(node.dds(), topics::kGaitStatus);
    exo::rt::Mailbox<GaitReport> report;  // the callback steps the core; main reports
    exo::msg::GaitPhase phase;
    exo::dds::Reader reader(
        node.dds(), topics::kSensorFrame,
        [&](const exo::msg::SensorFrame& frame, const exo::dds::SampleMeta&) {
          exo::gait::PlantarSample sample;
          for (std::size_t i = 0; i < 4; ++i) sample.pressure[i] = frame.plantar_pressure()[i];
          sample.sample_index = frame.sample_index();
          sample.joint_count = frame.joint_count();
          for (std::size_t i = 0; i < 4; ++i) sample.node_status[i] = frame.node_status()[i];
          sample.stamp_ns = frame.header().stamp_ns();
          sample.received_ns = exo::rt::monotonic_ns();
          const auto& out = core->step(sample);
          if (core->rejected()) {  // input checks (gait_core.hpp): nothing out, counted
            report.write({core->counters(), out.left, out.right,
                          core->classifier().counters(exo::gait::Foot::left),
                          core->classifier().counters(exo::gait::Foot::right)});
            return;
          }
          phase.left(to_message(out.left));
          phase.right(to_message(out.right));
          phase.left_progress(out.left_progress);
          phase.right_progress(out.right_progress);
          phase.left_progress_valid(out.left_progress_valid);
          phase.right_progress_valid(out.right_progress_valid);
          phase.left_cycle_frequency_hz(out.left_cycle_frequency_hz);
          phase.right_cycle_frequency_hz(out.right_cycle_frequency_hz);
          phase.left_load_fraction(out.left_load_fraction);
          phase.right_load_fraction(out.right_load_fraction);
          phase.sample_index(out.sample_index);
          writer.publish(phase, frame.header().stamp_ns());
          report.write({core->counters(), out.left, out.right,
                        core->classifier().counters(exo::gait::Foot::left),
                        core->classifier().counters(exo::gait::Foot::right)});
        });

    // The 1 kHz path is the reader's callback on Fast DDS's receive thread, which inherited the
    // real-time policy run_node gave this thread; this one only reports: SCHED_OTHER from here.
    exo::rt::make_thread_normal();
    log.info("ready joints={} domain={} topic_prefix={}", joints, node.common().domain_id,
             node.common().topic_prefix);
    node.ready("classifying");
    GaitReport last;
    std::uint64_t logged_rejections = 0;
    // A rejection is logged when the counters grew (at most every 50 ms, with the totals).
    auto log_rejections = [&] {
      const auto& c = last.counters;
      if (c.rejected_frames() == logged_rejections) return;
      logged_rejections = c.rejected_frames();
      log.warn(
          "sensor_frame rejected: plantar_pressure={} joint_count={} node_status={} "
          "future_stamp={}",
          c.pressure_invalid, c.joint_count_mismatches, c.node_status_invalid, c.future_stamps);
    };
    // A foot whose plantar values stopped (gait_phase_classifier.hpp, "stale") is logged once per
    // episode: its phase is unknown until it reports again.
    std::array<std::uint64_t, 2> logged_stale{};
    auto log_stale = [&] {
      const std::array<const exo::gait::GaitPhaseCounters*, 2> feet{&last.left_classifier,
                                                                    &last.right_classifier};
      for (std::size_t f = 0; f < 2; ++f) {
        if (feet[f]->stale_episodes == logged_stale[f]) continue;
        logged_stale[f] = feet[f]->stale_episodes;
        log.warn(
            "{} foot: no plantar value for over {:.0f} ms (its source stopped?): phase unknown "
            "until it reports again ({} episodes)",
            f == 0 ? "left" : "right", 1e3 * core->classifier().config().max_unmeasured_s,
            logged_stale[f]);
      }
    };
    exo::msg::GaitStatus status;
    exo::service::PeriodicSchedule status_due(static_cast<std::uint64_t>(status_period_ms) *
                                              1'000'000ULL);
    const auto poll = std::chrono::milliseconds(std::min(50, status_period_ms));
    exo::service::PeriodicSchedule every_10s(10'000'000'000ULL);
    while (node.running()) {
      std::this_thread::sleep_for(poll);
      node.watchdog();
      report.take(last);
      log_rejections();
      log_stale();
      if (status_due.due()) {
        to_status(last, reader.counters().lost, status);
        status_writer.publish(status);
      }
      if (!every_10s.due()) continue;
      const auto& c = last.counters;
      log.info("frames={} repeated={} strides left={} right={} phase left={} right={}", c.frames,
               c.repeated_frames, c.left_strides, c.right_strides, exo::gait::to_string(last.left),
               exo::gait::to_string(last.right));
    }
    node.stopping();
    report.take(last);
    log_rejections();
    log_stale();
    const auto& c = last.counters;
    log.info(
        "stopped frames={} published={} repeated={} restarts={} rejected_frames={} "
        "plantar_unmeasured_frames={} strides left={} right={} rejected_knocks left={} right={} "
        "plantar_stale_episodes left={} right={} plantar_stale_samples left={} right={} "
        "sensor_frames_lost={}",
        c.frames, writer.counters().written, c.repeated_frames, c.restarts, c.rejected_frames(),
        c.pressure_unmeasured, c.left_strides, c.right_strides,
        last.left_classifier.rejected_knocks, last.right_classifier.rejected_knocks,
        last.left_classifier.stale_episodes, last.right_classifier.stale_episodes,
        last.left_classifier.stale_samples, last.right_classifier.stale_samples,
        reader.counters().lost);
    return exo::service::kExitOk;
  });
}
