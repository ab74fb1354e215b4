// exo-gateway: CAN <-> DDS for the node controllers. A thin shell around GatewayCore: it owns the
// bus, the clock, the DDS endpoints and the optional candump recorder.
//
// Real time (--rt, service/realtime_setup.hpp): the bus loop is the main thread, SCHED_FIFO at
// --rt-priority (default 70) when permitted. It neither logs nor calls into systemd: the core's
// events go through an RtEventLog ring, the debug status line through a mailbox and its liveness
// through a LoopHeartbeat to the logger thread (SCHED_OTHER), which logs and feeds the watchdog.
// --count-allocations counts the bus thread's heap allocations once it has forwarded 1000
// commands (1 s of the closed loop: the first reads, writes and takes are behind it), reported in
// gateway_status and the summary line.
#include <sched.h>
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "can/can_bus.hpp"
#include "can/protocol.hpp"
#include "dds/topics.hpp"
#include "hualex/assets.hpp"
#include "hualex/hydraulic_actuator.hpp"
#include "hualex/urdf_loader.hpp"
#include "rig/one_dof_plant.hpp"
#include "frame_recorder.hpp"
#include "gateway_core.hpp"
#include "gateway_main.hpp"
#include "rt/allocation_counter.hpp"
#include "rt/mailbox.hpp"
#include "rt/realtime.hpp"
#include "rt/spsc_ring.hpp"
#include "service/loop_heartbeat.hpp"
#include "service/node.hpp"
#include "service/option_checks.hpp"
#include "service/rt_event_log.hpp"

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
  bool count_allocations = false;
  // One value (every joint) or one per joint; 0: the plant's (plant_torque_limits_nm).
  std::vector<double> torque_limit_nm{0.0};
  std::string deploy_dir;
};

// The plant's actuator limits, per joint: the 1-DOF rig's actuator saturation (rig::OneDofParameters,
// as exo-controller's rig default) or, on HUALEX, the peak torque of each joint's hydraulic
// actuator over the URDF's joint range (hualex::joint_peak_torques_nm, as
// controller::hualex_safety_limits). Throws std::runtime_error when the URDF is missing.
std::array<double, exo::gateway::kMaxJoints> plant_torque_limits_nm(std::size_t joints,
                                                                   const std::string& deploy_dir) {
  std::array<double, exo::gateway::kMaxJoints> limits{};
  if (joints == 1) {
    limits[0] = exo::rig::OneDofParameters{}.torque_limit_nm;
    return limits;
  }
  const std::filesystem::path dir(deploy_dir.empty() ? exo::hualex::find_deploy_dir() : deploy_dir);
  return exo::hualex::joint_peak_torques_nm(
      exo::hualex::load_exo_model(dir / "models" / "hualex.urdf"));
}

// "243.5 N m" (and "nan N m"), for error messages.
std::string newton_metres(double value) {
  char text[48];
  std::snprintf(text, sizeof text, "%g N m", value);
  return text;
}

// Allocation counting starts once this many commands went out: 1 s of the closed loop.
constexpr std::uint64_t kCountAllocationsAfterCommands = 1000;

// A controller command handed from the DDS listener thread to the bus loop (trivially copyable).
struct CommandSlot {
  exo::gateway::CommandRequest request;
  exo::dds::WriterId writer{};
};
// 64 commands: 64 ms of the 1 kHz loop; a full ring drops the command (counted: the summary's
// command_queue_full).
constexpr std::size_t kCommandQueueSlots = 64;

// The periodic debug line, handed from the bus loop to the logger thread.
struct StatusLine {
  std::uint64_t frames_received = 0, frames_sent = 0, frames_rejected = 0, cycles = 0;
  double bus_load_percent = 0.0;
  std::uint32_t node_ok_mask = 0;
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

// A writer GUID as hex (prefix.entity), for log lines.
std::string writer_name(const exo::dds::WriterId& id) {
  std::string text;
  char byte[3];
  for (std::size_t i = 0; i < id.size(); ++i) {
    std::snprintf(byte, sizeof byte, "%02x", id[i]);
    text += byte;
    if (i == 11) text += '.';
  }
  return text;
}

void log_event(spdlog::logger& log, const exo::gateway::GatewayEvent& event) {
  using Kind = exo::gateway::GatewayEvent::Kind;
  switch (event.kind) {
    case Kind::kNodeOnline:
    case Kind::kCommandResumed:
    case Kind::kCommandsWithheld:
    case Kind::kCommandsForwarded:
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
      log.error("{} joint={} torque_Nm={} (rejected commands so far: {}; logged at most once a "
                "second)",
                exo::gateway::to_string(event.kind), event.node, event.value, event.count);
      break;
    case Kind::kTorqueOverLimit:
      log.error("{} joint={} torque_Nm={} limit_Nm={:.2f} (rejected commands so far: {}; logged "
                "at most once a second)",
                exo::gateway::to_string(event.kind), event.node, event.value, event.limit,
                event.count);
      break;
    case Kind::kCommandJointCountRejected:
      log.error("{} joint_count={}", exo::gateway::to_string(event.kind), event.value);
      break;
    case Kind::kSamplesDropped:
      log.warn("{} (from sample index {}; dropped so far: {}; logged once per burst)",
               exo::gateway::to_string(event.kind), static_cast<std::uint64_t>(event.value), event.count);
      break;
    case Kind::kForeignCommand:
      log.warn("{}", exo::gateway::to_string(event.kind));
      break;
    case Kind::kCommandWriterBound:
      log.info("{} {}", exo::gateway::to_string(event.kind), writer_name(event.writer));
      break;
    case Kind::kCommandWriterForeign:
    case Kind::kCommandWriterRebound:
      log.warn("{} {}", exo::gateway::to_string(event.kind), writer_name(event.writer));
      break;
  }
}

}  // namespace

int exo::services::gateway_main(int argc, char** argv) {
  exo::service::ServiceOptions options(
      "exo-gateway", "CAN <-> DDS gateway of the node controllers: SensorFrame out, JointCommand in");
  GatewaySettings settings;
  options.add("can_bus", settings.can_bus, "CAN bus URI: udp://GROUP[:PORT] or socketcan://IFACE");
  options.add("joints", settings.joints, "node controllers on the bus: 1 (1-DOF rig) or 4 (HUALEX)")
      ->check(CLI::IsMember({1, 4}));
  options.add("node_timeout_ms", settings.node_timeout_ms,
              "a node silent this long is marked not ok")
      ->check(exo::service::positive());
  options.add("command_timeout_ms", settings.command_timeout_ms,
              "controller silent this long (after its first command): send enable=false")
      ->check(exo::service::positive());
  options.add("cycle_timeout_ms", settings.cycle_timeout_ms,
              "publish an incomplete sample cycle after this long")
      ->check(exo::service::positive());
  options.add("record", settings.record, "write every frame seen to this candump -l log file");
  options.add("status_period_ms", settings.status_period_ms, "GatewayStatus period")
      ->check(CLI::Range(10.0, 3600000.0));
  options.add("torque_limit_nm", settings.torque_limit_nm,
              "|torque| a command may carry per joint, N m: one value (every joint) or one per "
              "joint (left hip, left knee, right hip, right knee), at most the plant's actuator "
              "limit; 0: the plant's actuator limit "
              "(joints 1: the rig's; 4: HUALEX's hydraulic actuators' peak over each joint's range, "
              "as exo-controller). A command beyond it, or non-finite, goes out with every joint "
              "disabled (counted, logged)");
  options.add("deploy_dir", settings.deploy_dir,
              "folder with models/hualex.urdf, for HUALEX's torque limits (default: found)");
  options.add("count_allocations", settings.count_allocations,
              "count heap allocations of the bus loop thread once it forwarded 1000 commands (in "
              "gateway_status and the summary; must stay 0)");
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
      const auto& values = settings.torque_limit_nm;
      if (values.size() != 1 && values.size() != settings.joints) {
        throw std::invalid_argument(
            "torque_limit_nm: " + std::to_string(values.size()) + " values, expected " +
            (settings.joints == 1 ? std::string("1 (the rig's joint)")
                                  : "1 (every joint) or 4 (left hip, left knee, right hip, "
                                    "right knee)"));
      }
      for (const double value : values) {
        if (!(value >= 0) || value > exo::can::kMaxTorque_Nm) {
          throw std::invalid_argument(
              "torque_limit_nm: " + newton_metres(value) + " is not in [0, " +
              newton_metres(exo::can::kMaxTorque_Nm) +
              "] (0: the plant's actuator limit; the top is the CAN command frame's range)");
        }
      }
      const auto plant = plant_torque_limits_nm(settings.joints, settings.deploy_dir);
      config.torque_limit_Nm = {};
      for (std::size_t joint = 0; joint < settings.joints; ++joint) {
        const double value = values[std::min(joint, values.size() - 1)];
        // Only tighter than the actuators: a limit above what the plant's actuator can give
        // would let through a command the controller's supervisor would never send.
        if (value > plant[joint]) {
          throw std::invalid_argument("torque_limit_nm: " + newton_metres(value) + " for joint " +
                                      std::to_string(joint) + " is above the plant's actuator limit " +
                                      newton_metres(plant[joint]) +
                                      " (a limit may only tighten it; 0: the plant's)");
        }
        config.torque_limit_Nm[joint] = value > 0 ? value : plant[joint];
      }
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
      // Commands are taken on Fast DDS's listener thread and handed over in fixed-size slots of
      // a lock-free ring; the bus loop pops them. Taken on the bus loop (take_next), every sample
      // cost that thread one free: Fast DDS's take removes the sample's instance from the reader
      // history's map (DataReaderHistory::check_and_remove_instance, operator delete; the
      // --count-allocations backtraces, about one per command: 3406 in 3.4 s of counting, 57 000
      // in a 60 s demo). The listener calls back one sample at a time per reader (ReaderCore's
      // shared scratch sample relies on it too): one producer. The ring is declared before the
      // reader (destroyed after it: no callback into a dead ring).
      exo::rt::SpscRing<CommandSlot> command_queue(kCommandQueueSlots);
      std::atomic<std::uint64_t> command_queue_full{0};
      exo::dds::Reader command_reader(
          context, topics::kJointCommand,
          [&](const exo::msg::JointCommand& message, const exo::dds::SampleMeta& meta) {
            CommandSlot slot;
            slot.writer = meta.writer;
            slot.request.joint_count = message.joint_count();
            slot.request.torque_Nm = message.torque();
            slot.request.enable = message.enable();
            slot.request.sample_index = message.sample_index();
            if (!command_queue.push(slot)) command_queue_full.fetch_add(1, std::memory_order_relaxed);
          });

      auto& notifier = node.notifier();
      exo::service::RtEventLog<exo::gateway::GatewayEvent> events(log, &log_event);
      exo::rt::Mailbox<StatusLine> status_lines;
      exo::service::LoopHeartbeat heartbeat;
      if (settings.count_allocations) {
        if (exo::rt::allocation_counter::available()) {
          exo::rt::allocation_counter::prepare();
        } else {
          log.warn("--count-allocations: not available in this build (sanitizers own the "
                   "allocator)");
        }
      }
      std::string limits_text;
      for (std::size_t joint = 0; joint < config.joint_count; ++joint) {
        char value[32];
        std::snprintf(value, sizeof value, "%s%.2f", joint == 0 ? "" : ",",
                      config.torque_limit_Nm[joint]);
        limits_text += value;
      }
      log.info("started bus={} joints={} node_timeout_ms={} command_timeout_ms={} domain={} "
                "prefix={} count_allocations={} torque_limit_nm={}",
                bus->name(), config.joint_count, settings.node_timeout_ms,
                settings.command_timeout_ms, node.common().domain_id,
                node.common().topic_prefix, settings.count_allocations,
                limits_text);
      notifier.ready("gateway running on " + bus->name());
      // Logs for the bus loop and feeds the systemd watchdog while it beats.
      exo::service::BackgroundThread logger([&] {
        StatusLine line;
        while (node.running()) {
          exo::rt::sleep_until_ns(exo::rt::monotonic_ns() + 20'000'000);
          events.drain();
          if (status_lines.take(line)) {
            log.debug("status frames_received={} frames_sent={} rejected={} bus_load_percent={:.1f} "
                      "node_ok_mask={:#x} cycles={}",
                      line.frames_received, line.frames_sent, line.frames_rejected,
                      line.bus_load_percent, line.node_ok_mask, line.cycles);
          }
          if (heartbeat.advanced()) notifier.watchdog();
        }
      });
      // The bus loop runs on this thread: what the kernel says it runs with (status).
      const exo::rt::ThreadScheduling loop_scheduling = exo::rt::current_thread_scheduling();
      const bool loop_fifo = loop_scheduling.policy == SCHED_FIFO;
      const int loop_priority = loop_fifo ? loop_scheduling.priority : 0;
      bool allocations_counted = false;
      std::uint64_t samples_published = 0, next_counting_check = 0;

      exo::msg::SensorFrame sensor_message;
      exo::msg::GatewayStatus status_message;
      CommandSlot command;
      exo::dds::WriterBinding command_binding;
      exo::gateway::SensorSample sample;
      exo::gateway::GatewayEvent event;
      can_frame frame{};
      const std::uint64_t status_period_ns = ms_to_ns(settings.status_period_ms);
      std::uint64_t next_status_ns = monotonic_ns() + status_period_ns;
      std::uint64_t send_failures = 0;
      // The longest the loop sleeps on the bus: commands are polled at least this often.
      constexpr std::uint64_t kMaxWait_ns = 200'000;

      while (node.running()) {
        heartbeat.beat();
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
        while (command_queue.pop(command)) {
          // Only the bound controller writer moves the actuators (see dds/writer_binding.hpp).
          const auto source = command_binding.check(command.writer, [&](const auto& bound) {
            return command_reader.writer_presence(bound);
          });
          using Verdict = exo::dds::WriterBinding::Verdict;
          if (source == Verdict::kForeignFirst || source == Verdict::kRebound ||
              source == Verdict::kBound) {
            exo::gateway::GatewayEvent writer_event;
            using EventKind = exo::gateway::GatewayEvent::Kind;
            writer_event.kind = source == Verdict::kBound     ? EventKind::kCommandWriterBound
                                : source == Verdict::kRebound ? EventKind::kCommandWriterRebound
                                                              : EventKind::kCommandWriterForeign;
            writer_event.writer = command.writer;
            writer_event.time_ns = now;
            events.post(writer_event);
          }
          if (!exo::dds::WriterBinding::accepted(source)) continue;
          core.on_command(command.request, now);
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
          ++samples_published;
        }
        while (core.take_event(event)) events.post(event);
        if (settings.count_allocations && !allocations_counted &&
            samples_published >= next_counting_check) {
          next_counting_check = samples_published + 100;  // statistics() copies: not every pass
          if (exo::rt::allocation_counter::available() &&
              core.statistics().commands_sent >= kCountAllocationsAfterCommands) {
            exo::rt::allocation_counter::count_this_thread(true);
            allocations_counted = true;
          }
        }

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
          status_message.commands_foreign(command_binding.rejected_samples());
          status_message.foreign_writers(command_binding.foreign_writers());
          status_message.realtime(loop_fifo);
          status_message.rt_priority(loop_priority);
          status_message.allocation_counting(allocations_counted);
          status_message.rt_thread_allocations(exo::rt::allocation_counter::allocations());
          status_message.commands_received(stats.commands_received);
          status_message.commands_rejected_joint_count(stats.commands_rejected_joint_count);
          status_message.torques_rejected(stats.joints_disabled_invalid_torque);
          status_message.torques_over_limit(stats.torques_over_limit);
          status_message.commands_rejected_torque(stats.commands_rejected_torque);
          status_message.torque_limit_nm(config.torque_limit_Nm);
          status_message.rt_thread_frees(exo::rt::allocation_counter::deallocations());
          status_writer.publish(status_message);
          status_lines.write({stats.frames_received, stats.frames_sent, stats.frames_rejected,
                              stats.cycles_published, stats.bus_load_percent,
                              static_cast<std::uint32_t>(stats.node_ok_mask)});
        }
      }

      exo::rt::allocation_counter::count_this_thread(false);
      logger.join();
      events.drain();  // the logger is gone: this thread is the ring's consumer now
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
      log.info("command writers: bound {} rebinds={} foreign_commands={} foreign_writers={}",
               command_binding.bound() ? writer_name(command_binding.bound_writer()) : "none",
               command_binding.rebinds(), command_binding.rejected_samples(),
               command_binding.foreign_writers());
      log.info("summary frames_received={} frames_sent={} frames_rejected={} ({}) cycles={} "
                "incomplete_cycles={} late_feedback_frames={} sample_index_realignments={} "
                "node_timeouts={} commands={} invalid_torques={} torques_over_limit={} "
                "commands_rejected_torque={} rejected_joint_count={} command_queue_full={} "
                "command_timeouts={} disable_frames={} withheld_node_silent={} send_failures={} recorded={} "
                "record_dropped={} last_sample_index={} realtime={} rt_priority={} "
                "allocation_counting={} rt_thread_allocations={} rt_thread_frees={} "
                "events_dropped={} samples_dropped={} frames_dropped={}",
                stats.frames_received, stats.frames_sent, stats.frames_rejected,
                rejections.empty() ? "none" : rejections, stats.cycles_published,
                stats.cycles_incomplete, stats.feedback_frames_late,
                stats.sample_index_realignments, stats.node_timeouts, stats.commands_sent,
                stats.joints_disabled_invalid_torque, stats.torques_over_limit,
                stats.commands_rejected_torque, stats.commands_rejected_joint_count,
                command_queue_full.load(),
                stats.command_timeouts,
                stats.disable_frames_sent, stats.commands_withheld_node_silent, send_failures,
                recorder ? recorder->frames_written() : 0,
                recorder ? recorder->frames_dropped() : 0, sensor_message.sample_index(),
                loop_fifo, loop_priority, allocations_counted,
                exo::rt::allocation_counter::allocations(),
                exo::rt::allocation_counter::deallocations(), events.dropped(), stats.samples_dropped,
                stats.outputs_dropped);
      if (exo::rt::allocation_counter::backtraces_recorded() > 0) {
        log.flush();
        exo::rt::allocation_counter::print_backtraces(STDERR_FILENO);
      }
    }  // endpoints destroyed before the context
    return exo::service::kExitOk;
  });
}
