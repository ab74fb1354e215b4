// exo-gait: SensorFrame plantar pressures -> GaitPhase (per-leg stance/swing and gait-cycle
// progress). Event-driven: the classifier runs in the sensor_frame reader's callback
// (allocation-free, microseconds) and the GaitPhase goes out in the same call, stamped with the
// SensorFrame's sensing time and carrying its sample_index.
//
// With --joints 1 (the 1-DOF rig: no feet, no plantar sensors) there is nothing to classify: the
// service logs that and exits 0 without joining DDS, so a launcher may start it for either plant.
#include <chrono>
#include <cstdio>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>

#include "dds/context.hpp"
#include "dds/reader.hpp"
#include "dds/writer.hpp"
#include "exo_msgs/sensorsPubSubTypes.h"
#include "gait_core.hpp"
#include "service/service_options.hpp"
#include "service/run_service.hpp"
#include "service/service_runtime.hpp"

namespace {

using SensorFrameReader = exo::dds::Reader<exo::msg::SensorFrame, exo::msg::SensorFramePubSubType>;
using GaitPhaseWriter = exo::dds::Writer<exo::msg::GaitPhase, exo::msg::GaitPhasePubSubType>;

exo::msg::LegPhase to_message(exo::gait::LegPhase phase) {
  switch (phase) {
    case exo::gait::LegPhase::stance: return exo::msg::PHASE_STANCE;
    case exo::gait::LegPhase::swing: return exo::msg::PHASE_SWING;
    case exo::gait::LegPhase::unknown: break;
  }
  return exo::msg::PHASE_UNKNOWN;
}

}  // namespace

int main(int argc, char** argv) {
  exo::service::ServiceOptions options(
      "exo-gait",
      "Gait phase classifier: plantar pressures -> per-leg stance/swing and gait-cycle progress. "
      "Reads sensor_frame, writes gait_phase.");
  std::size_t joints = 4;
  double load_on_fraction = exo::gait::GaitPhaseClassifierConfig{}.load_on_fraction;
  double load_off_fraction = exo::gait::GaitPhaseClassifierConfig{}.load_off_fraction;
  options.add("joints", joints, "active joints: 4 (HUALEX) or 1 (1-DOF rig: nothing to classify, "
                                "exits 0)");
  options.add("load_on_fraction", load_on_fraction,
              "foot load fraction (of its adapted range) that starts a stance");
  options.add("load_off_fraction", load_off_fraction,
              "foot load fraction that ends a stance (hysteresis: < load_on_fraction)");
  if (!options.parse(argc, argv)) return options.exit_code();
  if (joints != 1 && joints != 4) {
    std::fprintf(stderr, "exo-gait: bad configuration: joints must be 1 or 4, got %zu\n", joints);
    return exo::service::kExitConfig;
  }

  auto log = exo::service::make_logger("exo-gait", options.common().log_level);
  if (joints == 1) {
    log->info("joints=1 (1-DOF rig): no feet, nothing to classify; exiting");
    log->flush();
    return exo::service::kExitOk;
  }

  exo::gait::GaitCoreConfig config;
  config.classifier.load_on_fraction = load_on_fraction;
  config.classifier.load_off_fraction = load_off_fraction;
  std::unique_ptr<exo::gait::GaitCore> core;
  try {
    core = std::make_unique<exo::gait::GaitCore>(config);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "exo-gait: bad configuration: %s\n", e.what());
    return exo::service::kExitConfig;
  }

  exo::service::install_shutdown_handlers();
  return exo::service::run_service(*log, [&] {
    exo::dds::DdsContext context(options.common().dds_config("exo-gait"));
    GaitPhaseWriter writer(context, "gait_phase", "stream_1khz");
    std::mutex core_mutex;  // the callback steps the core; the main loop reads its counters
    exo::msg::GaitPhase phase;
    SensorFrameReader reader(
        context, "sensor_frame", "stream_1khz",
        [&](const exo::msg::SensorFrame& frame, const exo::dds::SampleMeta&) {
          exo::gait::PlantarSample sample;
          for (std::size_t i = 0; i < 4; ++i) sample.pressure[i] = frame.plantar_pressure()[i];
          sample.sample_index = frame.sample_index();
          std::lock_guard<std::mutex> lock(core_mutex);
          const auto& out = core->step(sample);
          phase.left(to_message(out.left));
          phase.right(to_message(out.right));
          phase.left_progress(out.left_progress);
          phase.right_progress(out.right_progress);
          phase.left_progress_valid(out.left_progress_valid);
          phase.right_progress_valid(out.right_progress_valid);
          phase.left_cycle_frequency_hz(out.left_cycle_frequency_hz);
          phase.right_cycle_frequency_hz(out.right_cycle_frequency_hz);
          phase.sample_index(out.sample_index);
          writer.publish(phase, frame.header().stamp_ns());
        });

    exo::service::SystemdNotifier notifier(options.common().notify_systemd);
    log->info("ready joints={} domain={} topic_prefix={}", joints, options.common().domain_id,
              options.common().topic_prefix);
    notifier.ready("classifying");
    auto next_report = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (!exo::service::shutdown_requested()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      notifier.watchdog();
      if (std::chrono::steady_clock::now() < next_report) continue;
      next_report += std::chrono::seconds(10);
      std::lock_guard<std::mutex> lock(core_mutex);
      const auto& c = core->counters();
      log->info("frames={} repeated={} strides left={} right={} phase left={} right={}", c.frames,
                c.repeated_frames, c.left_strides, c.right_strides,
                exo::gait::to_string(core->output().left),
                exo::gait::to_string(core->output().right));
    }
    notifier.stopping();
    std::lock_guard<std::mutex> lock(core_mutex);
    const auto& c = core->counters();
    const auto& left = core->classifier().counters(exo::gait::Foot::left);
    const auto& right = core->classifier().counters(exo::gait::Foot::right);
    log->info("stopped frames={} published={} repeated={} restarts={} strides left={} right={} "
              "rejected_knocks left={} right={} sensor_frames_lost={}",
              c.frames, writer.counters().written, c.repeated_frames, c.restarts, c.left_strides,
              c.right_strides, left.rejected_knocks, right.rejected_knocks, reader.counters().lost);
    return exo::service::kExitOk;
  });
}
