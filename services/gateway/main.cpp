// exo-gateway: CAN <-> DDS for the node controllers. A thin shell around GatewayCore: it owns the
// bus, the clock, the DDS endpoints and the optional candump recorder.
#include <time.h>

#include <chrono>
#include <cstdio>
#include <exception>
#include <memory>
#include <optional>
#include <string>

#include "can/can_bus.hpp"
#include "dds/topics.hpp"
#include "frame_recorder.hpp"
#include "gateway_core.hpp"
#include "gateway_main.hpp"
#include "service/node.hpp"

namespace {

using exo::gateway::GatewayCore;
using exo::service::monotonic_ns;
namespace topics = exo::dds::topics;

struct GatewaySettings {
  std::string can_bus = "udp://239.0.0.1:47000";
  std::size_t joints = 4;
  double node_timeout_ms = 10.0;
  double command_timeout_ms = 20.0;
  double cycle_timeout_ms = 1.5;
  std::string record;
  double status_period_ms = 1000.0;
};

std::int64_t realtime_minus_monotonic_ns() {
  timespec realtime{}, monotonic{};
  clock_gettime(CLOCK_REALTIME, &realtime);
  clock_gettime(CLOCK_MONOTONIC, &monotonic);
  return (static_cast<std::int64_t>(realtime.tv_sec) - monotonic.tv_sec) * 1'000'000'000LL +
         (static_cast<std::int64_t>(realtime.tv_nsec) - monotonic.tv_nsec);
}

std::uint64_t ms_to_ns(double ms) { return static_cast<std::uint64_t>(ms * 1e6 + 0.5); }

void to_message(const exo::gateway::SensorSample& in, exo::msg::SensorFrame& out) {
  out.joint_count(in.joint_count);
  out.encoder_ticks(in.encoder_ticks);
  out.plantar_pressure(in.plantar_pressure);
  out.imu_acceleration(in.imu_acceleration_mps2);
  out.imu_angular_rate(in.imu_angular_rate_radps);
  out.node_ok_mask(in.node_ok_mask);
  out.node_status(in.node_status);
  out.sample_index(in.sample_index);
}

// Command pairing and e2e latency (cumulative since start-up) into the status message.
void fill_pairing(const exo::gateway::GatewayStatistics& stats, exo::msg::GatewayStatus& out) {
  out.cycles_published(stats.cycles_published);
  out.commands_on_time(stats.commands_on_time);
  out.commands_late(stats.commands_late);
  out.commands_duplicated(stats.commands_duplicated);
  out.commands_stale(stats.commands_stale);
  out.cycles_without_command(stats.cycles_without_command);
  out.cycles_since_first_command(stats.cycles_since_first_command);
  static_assert(std::tuple_size<decltype(stats.latency_histogram)>::value ==
                    std::tuple_size<std::decay_t<decltype(out.e2e_latency_histogram())>>::value,
                "GatewayStatus.e2e_latency_histogram must have metrics::kLatencyBins bins");
  out.e2e_latency_bin_us(static_cast<double>(exo::metrics::kLatencyBinWidth_ns) * 1e-3);
  out.e2e_latency_histogram(stats.latency_histogram);
  out.e2e_latency_max_us(static_cast<double>(stats.latency_max_ns) * 1e-3);
}

void log_event(spdlog::logger& log, const exo::gateway::GatewayEvent& event) {
  using Kind = exo::gateway::GatewayEvent::Kind;
  switch (event.kind) {
    case Kind::kNodeOnline:
    case Kind::kCommandResumed:
      log.info("{} node={}", exo::gateway::to_string(event.kind), event.node);
      break;
    case Kind::kNodeStatusChanged:
      log.info("{} node={} status={}", exo::gateway::to_string(event.kind), event.node,
               static_cast<int>(event.value));
      break;
    case Kind::kNodeTimeout:
    case Kind::kCommandTimeout:
      log.warn("{} node={} silent_ms={:.1f}", exo::gateway::to_string(event.kind), event.node,
               event.value);
      break;
    case Kind::kCommandRejected:
      log.error("{} joint={} torque_Nm={}", exo::gateway::to_string(event.kind), event.node,
                event.value);
      break;
    case Kind::kForeignCommand:
      log.warn("{}", exo::gateway::to_string(event.kind));
      break;
  }
}

}  // namespace

int exo::services::gateway_main(int argc, char** argv) {
  exo::service::ServiceOptions options(
      "exo-gateway", "CAN <-> DDS gateway of the node controllers: SensorFrame out, JointCommand in");
  GatewaySettings settings;
  options.add("can_bus", settings.can_bus, "CAN bus URI: udp://GROUP[:PORT] or socketcan://IFACE");
  options.add("joints", settings.joints, "node controllers on the bus: 1 (1-DOF rig) or 4 (HUALEX)");
  options.add("node_timeout_ms", settings.node_timeout_ms,
              "a node silent this long is marked not ok");
  options.add("command_timeout_ms", settings.command_timeout_ms,
              "controller silent this long (after its first command): send enable=false");
  options.add("cycle_timeout_ms", settings.cycle_timeout_ms,
              "publish an incomplete sample cycle after this long");
  options.add("record", settings.record, "write every frame seen to this candump -l log file");
  options.add("status_period_ms", settings.status_period_ms, "GatewayStatus period");
  return exo::service::run_node(options, argc, argv, [&](exo::service::Node& node) {
    auto& log = node.log();
    exo::gateway::GatewayConfig config;
    const exo::can::CanBusUri bus_uri = exo::service::validate_config([&] {
      config.joint_count = settings.joints;
      if (!(settings.node_timeout_ms > 0) || !(settings.command_timeout_ms > 0) ||
          !(settings.cycle_timeout_ms > 0) || !(settings.status_period_ms >= 10)) {
        throw std::invalid_argument(
            "node_timeout_ms, command_timeout_ms, cycle_timeout_ms must be > 0 and "
            "status_period_ms >= 10");
      }
      config.node_timeout_ns = ms_to_ns(settings.node_timeout_ms);
      config.command_timeout_ns = ms_to_ns(settings.command_timeout_ms);
      config.cycle_timeout_ns = ms_to_ns(settings.cycle_timeout_ms);
      config.validate();
      exo::can::CanBusUri uri = exo::can::parse_can_bus_uri(settings.can_bus);
      uri.receive_own_frames = false;  // our own commands go to the core as sent frames
      return uri;
    });

    GatewayCore core(config);
    std::unique_ptr<exo::can::CanBus> bus = exo::can::open_can_bus(bus_uri);
    std::unique_ptr<exo::gateway::FrameRecorder> recorder;
    if (!settings.record.empty()) {
      const std::string interface =
          bus_uri.scheme == exo::can::CanBusUri::Scheme::kSocketCan ? bus_uri.interface : "can0";
      recorder = std::make_unique<exo::gateway::FrameRecorder>(settings.record, interface,
                                                               realtime_minus_monotonic_ns());
      log.info("recording every frame to {} (interface name {})", settings.record, interface);
    }

    exo::dds::DdsContext& context = node.dds();
    {
      exo::dds::Writer sensor_writer(context, topics::kSensorFrame);
      exo::dds::Writer status_writer(context, topics::kGatewayStatus);
      exo::dds::Reader command_reader(context, topics::kJointCommand);

      auto& notifier = node.notifier();
      log.info("started bus={} joints={} node_timeout_ms={} command_timeout_ms={} domain={} "
                "prefix={}",
                bus->name(), config.joint_count, settings.node_timeout_ms,
                settings.command_timeout_ms, node.common().domain_id,
                node.common().topic_prefix);
      notifier.ready("gateway running on " + bus->name());

      exo::msg::SensorFrame sensor_message;
      exo::msg::GatewayStatus status_message;
      exo::msg::JointCommand command_message;
      exo::gateway::SensorSample sample;
      exo::gateway::GatewayEvent event;
      exo::gateway::CommandRequest request;
      can_frame frame{};
      const std::uint64_t status_period_ns = ms_to_ns(settings.status_period_ms);
      std::uint64_t next_status_ns = monotonic_ns() + status_period_ns;
      std::uint64_t send_failures = 0;
      // The longest the loop sleeps on the bus: commands are polled at least this often.
      constexpr std::uint64_t kMaxWait_ns = 200'000;

      while (node.running()) {
        std::uint64_t now = monotonic_ns();
        std::uint64_t wait_ns = kMaxWait_ns;
        if (const std::uint64_t deadline = core.cycle_deadline_ns(); deadline != 0) {
          wait_ns = deadline > now ? std::min(wait_ns, deadline - now) : 0;
        }
        if (bus->receive(frame, std::chrono::nanoseconds(wait_ns))) {
          now = monotonic_ns();
          core.on_frame_received(frame, now);
          if (recorder) recorder->record(frame, now);
          // Drain what else is queued without waiting.
          while (bus->receive(frame, std::chrono::nanoseconds(0))) {
            now = monotonic_ns();
            core.on_frame_received(frame, now);
            if (recorder) recorder->record(frame, now);
          }
        }
        now = monotonic_ns();
        while (command_reader.take_next(command_message)) {
          request.joint_count = command_message.joint_count();
          request.torque_Nm = command_message.torque();
          request.enable = command_message.enable();
          request.sample_index = command_message.sample_index();
          core.on_command(request, now);
        }
        core.poll(now);

        while (core.take_frame_to_send(frame)) {
          now = monotonic_ns();
          if (bus->send(frame)) {
            core.on_frame_sent(frame, now);
            if (recorder) recorder->record(frame, now);
          } else {
            ++send_failures;
          }
        }
        while (core.take_sample(sample)) {
          to_message(sample, sensor_message);
          sensor_writer.publish(sensor_message, sample.stamp_ns);
        }
        while (core.take_event(event)) log_event(log, event);

        if (now >= next_status_ns) {
          next_status_ns += status_period_ns;
          if (next_status_ns <= now) next_status_ns = now + status_period_ns;
          const exo::gateway::GatewayStatistics stats = core.statistics();
          status_message.frames_received(stats.frames_received);
          status_message.frames_sent(stats.frames_sent);
          status_message.frames_rejected(stats.frames_rejected);
          status_message.bus_load_percent(stats.bus_load_percent);
          status_message.node_ok_mask(stats.node_ok_mask);
          fill_pairing(stats, status_message);
          status_writer.publish(status_message);
          notifier.watchdog();
          log.debug("status frames_received={} frames_sent={} rejected={} bus_load_percent={:.1f} "
                     "node_ok_mask={:#x} cycles={}",
                     stats.frames_received, stats.frames_sent, stats.frames_rejected,
                     stats.bus_load_percent, stats.node_ok_mask, stats.cycles_published);
        }
      }

      notifier.stopping();
      const exo::gateway::GatewayStatistics stats = core.statistics();
      std::string rejections;
      for (std::size_t reason = 1; reason < exo::can::kRejectionCount; ++reason) {
        if (stats.rejected_by_reason[reason] == 0) continue;
        rejections += std::string(rejections.empty() ? "" : ", ") +
                      exo::can::to_string(static_cast<exo::can::Rejection>(reason)) + ": " +
                      std::to_string(stats.rejected_by_reason[reason]);
      }
      if (recorder) recorder->stop();
      const auto quantile_us = [&](double q) {
        return exo::metrics::latency_quantile_ns(stats.latency_histogram, q, stats.latency_max_ns) *
               1e-3;
      };
      log.info("e2e latency_us median={:.0f} p99={:.0f} p999={:.0f} max={:.0f} commands on_time={} "
               "late={} duplicated={} stale={} cycles_without_command={} of {}",
               quantile_us(0.5), quantile_us(0.99), quantile_us(0.999),
               static_cast<double>(stats.latency_max_ns) * 1e-3, stats.commands_on_time,
               stats.commands_late, stats.commands_duplicated, stats.commands_stale,
               stats.cycles_without_command, stats.cycles_since_first_command);
      log.info("summary frames_received={} frames_sent={} frames_rejected={} ({}) cycles={} "
                "incomplete_cycles={} node_timeouts={} commands={} invalid_torques={} "
                "command_timeouts={} disable_frames={} send_failures={} recorded={} "
                "record_dropped={} last_sample_index={}",
                stats.frames_received, stats.frames_sent, stats.frames_rejected,
                rejections.empty() ? "none" : rejections, stats.cycles_published,
                stats.cycles_incomplete, stats.node_timeouts, stats.commands_sent,
                stats.joints_disabled_invalid_torque, stats.command_timeouts,
                stats.disable_frames_sent, send_failures,
                recorder ? recorder->frames_written() : 0,
                recorder ? recorder->frames_dropped() : 0, sensor_message.sample_index());
    }  // endpoints destroyed before the context
    return exo::service::kExitOk;
  });
}
