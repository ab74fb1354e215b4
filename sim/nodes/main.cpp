// exo-sim-nodes: the plant and pilot behind the node controllers, speaking the node protocol on
// the CAN bus (real time at 1 kHz or lock-step), publishing the simulator's truth (SimTruth) for
// scoring; or, with --replay, a candump log put back on the bus with its original timing.
//
// Real time (--rt, service/realtime_setup.hpp): the node loop is the main thread, SCHED_FIFO at
// --rt-priority (default 80, the top of the chain: it stands in for the nodes' hardware clocks)
// when permitted. Each sample instant is reached by an absolute CLOCK_MONOTONIC sleep; the loop
// neither logs nor calls into systemd (events go through an RtEventLog ring, liveness through a
// LoopHeartbeat, to a SCHED_OTHER logger thread).
#include <time.h>

#include <chrono>
#include <cstdio>
#include <thread>
#include <exception>
#include <memory>
#include <string>

#include "can/can_bus.hpp"
#include "can/candump_log.hpp"
#include "dds/topics.hpp"
#include "nodes/candump_replay.hpp"
#include "nodes/node_emulator.hpp"
#include "nodes/node_plant_factory.hpp"
#include "rt/realtime.hpp"
#include "service/loop_heartbeat.hpp"
#include "service/node.hpp"
#include "service/option_checks.hpp"
#include "service/rt_event_log.hpp"

namespace {

using exo::service::monotonic_ns;
using exo::sim::NodeEmulator;

constexpr std::uint64_t kControlPeriod_ns = 1'000'000;  // the nodes' 1 kHz sample clock
// The loop listens for commands on the bus until this long before a sample instant, then sleeps
// to the instant on the absolute clock and takes what arrived meanwhile: the tick lands on the
// instant (a relative wait on the socket may wake tens of microseconds late, timer slack).
constexpr std::uint64_t kListenGuard_ns = 100'000;

// What the node loop has to say, logged by the logger thread (RtEventLog).
struct NodeLoopEvent {
  enum class Kind : std::uint8_t { kLockstepWaiting, kStaleCommands };
  Kind kind = Kind::kLockstepWaiting;
  std::uint64_t sample_index = 0;
  std::uint64_t count = 0;  // kStaleCommands: new since the last event
  std::uint64_t total = 0;  // kStaleCommands: since the start
};

// Command frames rejected for their counter: repeated, stale (a replay, a held-back frame) or, in
// lock-step, not answering the current sample.
std::uint64_t stale_commands(const exo::sim::NodeEmulatorStatistics& stats) {
  using exo::can::Rejection;
  return stats.commands_rejected[static_cast<std::size_t>(Rejection::kRepeatedCounter)] +
         stats.commands_rejected[static_cast<std::size_t>(Rejection::kStaleCounter)] +
         stats.commands_not_current;
}

void log_node_loop_event(spdlog::logger& log, const NodeLoopEvent& e) {
  switch (e.kind) {
    case NodeLoopEvent::Kind::kLockstepWaiting:
      log.warn("lockstep: no command for sample {} for over 1 s; waiting", e.sample_index);
      break;
    case NodeLoopEvent::Kind::kStaleCommands:
      log.warn(
          "rejected {} command frame(s) for their counter (repeated, stale or not answering "
          "the current sample) by sample {}; {} since the start",
          e.count, e.sample_index, e.total);
      break;
  }
}

struct Settings {
  std::string mode = "realtime";
  exo::sim::NodePlantSettings plant;
  double duration = 0.0;
  std::string can_bus = "udp://239.0.0.1:47000";
  std::string replay;
  std::uint32_t node_command_timeout_ms = 20;
  // Start only once this many sim_truth readers have matched (lock-step runs flat out: a scorer
  // that is still in discovery would miss the first samples). 0: do not wait.
  std::uint32_t truth_readers = 0;
};

class TruthPublisher {
 public:
  TruthPublisher(exo::dds::DdsContext& context, int joint_count)
      : writer_(context, exo::dds::topics::kSimTruth) {
    message_.joint_count(static_cast<std::uint32_t>(joint_count));
  }
  void publish(const exo::sim::NodePlant& plant, std::uint64_t sample_index) {
    const exo::sim::NodeTruth truth = plant.truth();
    message_.pilot_position(truth.pilot_position);
    message_.pilot_velocity(truth.pilot_velocity);
    message_.exo_position(truth.exo_position);
    message_.exo_velocity(truth.exo_velocity);
    message_.interaction_torque(truth.interaction_torque);
    message_.sample_index(sample_index);
    writer_.publish(message_);
  }
  std::int32_t matched_readers() const { return writer_.matched_count(); }

 private:
  exo::dds::Writer<exo::msg::SimTruth, exo::msg::SimTruthPubSubType> writer_;
  exo::msg::SimTruth message_;
};

// Sends what the emulator queued; returns the number of frames the bus refused.
std::uint64_t send_queued(NodeEmulator& emulator, exo::can::CanBus& bus) {
  std::uint64_t failures = 0;
  can_frame frame{};
  while (emulator.take_frame(frame)) {
    if (!bus.send(frame)) ++failures;
  }
  return failures;
}

int run_replay(const Settings& settings, exo::can::CanBus& bus, spdlog::logger& log) {
  exo::can::CandumpLogReader reader(settings.replay);
  log.info("replaying {} onto {}", settings.replay, bus.name());
  const exo::sim::ReplayResult result = exo::sim::replay_candump_log(
      reader, bus, [] { return !exo::service::shutdown_requested(); }, settings.duration);
  log.info("summary replayed_frames={} log_seconds={:.3f} send_failures={} late_frames={} "
           "backwards_timestamps={} stopped_early={}",
           result.frames_sent, result.log_seconds, result.send_failures, result.late_frames,
           result.backwards_timestamps, result.stopped);
  return exo::service::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  exo::service::ServiceOptions options(
      "exo-sim-nodes",
      "Simulated node controllers on the CAN bus: plant + pilot, real time (1 kHz) or lock-step; "
      "or --replay a candump log");
  Settings s;
  options.add("mode", s.mode, "realtime (1 kHz, absolute sleeps) | lockstep (step per command)")
      ->check(CLI::IsMember({"realtime", "lockstep"}));
  options.add("plant", s.plant.plant, "1dof | hualex")->check(CLI::IsMember({"1dof", "hualex"}));
  options.add("pilot", s.plant.pilot, "1dof pilot motion: sine (0.5 rad, 1 Hz) | variable")
      ->check(CLI::IsMember({"sine", "variable"}));
  options.add("model_error", s.plant.model_error,
              "true J, B, m (HUALEX: link masses, inertias) are (1 + E) x the identified ones, 0..1")
      ->check(CLI::Range(0.0, 1.0));
  options.add("seed", s.plant.seed, "seed of the pilot's variability (and HUALEX sensor noise)");
  options.add("amplitude", s.plant.amplitude, "1dof pilot amplitude, rad")->check(exo::service::non_negative());
  options.add("frequency", s.plant.frequency, "1dof sine frequency, Hz")->check(exo::service::positive());
  options.add("variability", s.plant.variability,
              "1dof pilot's deviation from the prediction (relative amplitude/phase)")
      ->check(exo::service::non_negative());
  options.add("hualex_pilot", s.plant.hualex_pilot, "hualex pilot: A | B | C")->check(CLI::IsMember({"A", "B", "C"}));
  options.add("terrain", s.plant.terrain, "hualex terrain: flat | slope | stairs")
      ->check(CLI::IsMember({"flat", "slope", "stairs"}));
  options
      .add("encoder_bits", s.plant.encoder_bits,
           "the joints' absolute encoders, bits per revolution, 10..19 (the feedback frame's "
           "19-bit ticks); 0: the plant's, 1dof 17, hualex 19. exo-estimator must be told the same")
      ->check(CLI::Range(0, 19));
  options.add("duration", s.duration,
              "seconds to run, 0 = until SIGINT/SIGTERM (realtime: wall time; lockstep: "
              "simulated time; replay: log time)")
      ->check(exo::service::non_negative());
  options.add("can_bus", s.can_bus, "CAN bus URI: udp://GROUP[:PORT] or socketcan://IFACE");
  options.add("replay", s.replay, "replay this candump log onto the bus instead of simulating");
  options.add("truth_readers", s.truth_readers,
              "wait (up to 10 s) for this many sim_truth readers before the first step (0: no wait)");
  options.add("node_command_timeout_ms", s.node_command_timeout_ms,
              "realtime node watchdog: no valid command this long -> zero torque")
      ->check(CLI::Range(1U, 60000U));
  return exo::service::run_node(options, argc, argv, [&](exo::service::Node& node) {
    auto& log = node.log();
    exo::can::CanBusUri bus_uri;
    exo::sim::NodeEmulatorConfig emulator_config;
    exo::service::validate_config([&] {
      if (!(s.duration >= 0.0)) throw std::invalid_argument("duration must be >= 0 s");
      if (s.node_command_timeout_ms == 0) {
        throw std::invalid_argument("node_command_timeout_ms must be > 0");
      }
      bus_uri = exo::can::parse_can_bus_uri(s.can_bus);
      bus_uri.receive_own_frames = false;
      if (s.replay.empty() && bus_uri.receive_ids.empty()) {
        // The nodes listen to the commands (both legs' frames) only.
        bus_uri.receive_ids = {exo::can::joint_torque_command_id(0),
                               exo::can::joint_torque_command_id(1)};
      }
      emulator_config.timing = exo::sim::parse_node_timing(s.mode.c_str());
      emulator_config.command_timeout_ticks = s.node_command_timeout_ms;  // 1 tick = 1 ms
      s.plant.duration_s = s.duration;
    });

    int exit_code = exo::service::kExitOk;
    std::unique_ptr<exo::can::CanBus> bus = exo::can::open_can_bus(bus_uri);
    if (!s.replay.empty()) return run_replay(s, *bus, log);
    std::unique_ptr<exo::sim::NodePlant> plant;
    try {
      plant = exo::sim::make_node_plant(s.plant);
    } catch (const std::invalid_argument& e) {
      throw exo::service::ConfigError(e.what());
    }
    NodeEmulator emulator(*plant, emulator_config);
    const bool lockstep = emulator_config.timing == exo::sim::NodeTiming::kLockstep;
    const std::uint64_t step_limit =
        s.duration > 0.0 ? static_cast<std::uint64_t>(s.duration * 1000.0 + 0.5) : 0;

    exo::dds::DdsContext& context = node.dds();
    {
      TruthPublisher truth(context, plant->joint_count());
      auto& notifier = node.notifier();
      log.info("started mode={} plant={} joints={} bus={} duration_s={} domain={} prefix={}",
                s.mode, s.plant.plant, plant->joint_count(), bus->name(), s.duration,
                node.common().domain_id, node.common().topic_prefix);
      notifier.ready("simulated nodes running on " + bus->name());

      if (s.truth_readers > 0) {
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
        while (truth.matched_readers() < static_cast<std::int32_t>(s.truth_readers) &&
               std::chrono::steady_clock::now() < deadline && node.running()) {
          std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        if (truth.matched_readers() < static_cast<std::int32_t>(s.truth_readers)) {
          log.warn("only {} of {} sim_truth readers matched after 10 s: starting anyway",
                    truth.matched_readers(), s.truth_readers);
        } else {
          // The reader side completes its own match a moment after the writer side.
          std::this_thread::sleep_for(std::chrono::milliseconds(200));
        }
      }
      exo::service::RtEventLog<NodeLoopEvent> events(log, &log_node_loop_event);
      exo::service::LoopHeartbeat heartbeat;
      exo::service::BackgroundThread logger([&] {
        while (node.running()) {
          exo::rt::sleep_until_ns(exo::rt::monotonic_ns() + 50'000'000);
          events.drain();
          if (heartbeat.advanced()) notifier.watchdog();
        }
      });
      std::uint64_t send_failures = 0, deadline_misses = 0, ticks = 0, long_waits = 0;
      bool diverged = false;
      emulator.start();
      send_failures += send_queued(emulator, *bus);
      truth.publish(*plant, 0);
      can_frame frame{};
      std::uint64_t next_ns = monotonic_ns() + kControlPeriod_ns;
      std::uint64_t last_emission_ns = monotonic_ns();
      bool warned_waiting = false;
      std::uint64_t stale_logged = 0, stale_logged_ns = 0;  // at most one event per 100 ms

      while (node.running()) {
        NodeEmulator::Outcome outcome = NodeEmulator::Outcome::kNothing;
        if (!lockstep) {
          // Listen until just before the next sample instant, sleep to it (absolute), take what
          // arrived meanwhile, then tick.
          const std::uint64_t listen_until_ns = next_ns - kListenGuard_ns;
          for (std::uint64_t now = monotonic_ns(); now < listen_until_ns; now = monotonic_ns()) {
            if (bus->receive(frame, std::chrono::nanoseconds(listen_until_ns - now))) {
              emulator.on_frame(frame);
            }
          }
          exo::rt::sleep_until_ns(next_ns);
          while (bus->receive(frame, std::chrono::nanoseconds(0))) emulator.on_frame(frame);
          outcome = emulator.realtime_tick();
          ++ticks;
          next_ns += kControlPeriod_ns;
          const std::uint64_t now = monotonic_ns();
          if (now > next_ns) {  // a whole period overran: skip ahead instead of bursting
            ++deadline_misses;
            next_ns = now + kControlPeriod_ns;
          }
        } else {
          // One frame at a time: every command is the next step's, none is skipped.
          const std::uint64_t resend_ns = emulator_config.boot_resend_ticks * kControlPeriod_ns;
          const std::uint64_t now = monotonic_ns();
          std::uint64_t wait_ns = 100'000'000;  // wake up now and then to see a stop request
          if (!emulator.started()) {
            const std::uint64_t due = last_emission_ns + resend_ns;
            wait_ns = due > now ? due - now : 0;
          }
          if (bus->receive(frame, std::chrono::nanoseconds(wait_ns))) emulator.on_frame(frame);
          const bool resend_due = monotonic_ns() >= last_emission_ns + resend_ns;
          outcome = emulator.lockstep_poll(resend_due);
          if (outcome == NodeEmulator::Outcome::kNothing && emulator.started() && !warned_waiting &&
              monotonic_ns() - last_emission_ns > 1'000'000'000ULL) {
            warned_waiting = true;
            ++long_waits;
            events.post({NodeLoopEvent::Kind::kLockstepWaiting, emulator.sample_index()});
          }
        }
        if (const std::uint64_t stale = stale_commands(emulator.statistics());
            stale != stale_logged && monotonic_ns() - stale_logged_ns >= 100'000'000) {
          events.post({NodeLoopEvent::Kind::kStaleCommands, emulator.sample_index(),
                       stale - stale_logged, stale});
          stale_logged = stale;
          stale_logged_ns = monotonic_ns();
        }
        if (outcome == NodeEmulator::Outcome::kNothing) continue;
        last_emission_ns = monotonic_ns();
        warned_waiting = false;
        send_failures += send_queued(emulator, *bus);
        if (outcome == NodeEmulator::Outcome::kStepped) {
          truth.publish(*plant, emulator.sample_index());
          if (plant->diverged()) {
            diverged = true;  // logged after the loop
            break;
          }
        }
        heartbeat.beat();
        const std::uint64_t progress = lockstep ? emulator.sample_index() : ticks;
        if (step_limit > 0 && progress >= step_limit) break;
      }

      logger.join();
      events.drain();  // the logger is gone: this thread is the ring's consumer now
      if (diverged) {
        log.error("the plant diverged at sample {} (t = {:.3f} s); stopping", emulator.sample_index(),
                  plant->time_s());
      }
      notifier.stopping();
      const exo::sim::NodeEmulatorStatistics& stats = emulator.statistics();
      std::string rejections;
      for (std::size_t reason = 1; reason < exo::can::kRejectionCount; ++reason) {
        if (stats.commands_rejected[reason] == 0) continue;
        rejections += std::string(rejections.empty() ? "" : ", ") +
                      exo::can::to_string(static_cast<exo::can::Rejection>(reason)) + ": " +
                      std::to_string(stats.commands_rejected[reason]);
      }
      log.info("summary mode={} steps={} sim_time_s={:.3f} commands_received={} "
                "commands_applied={} commands_superseded={} commands_not_current={} "
                "command_timeouts={} timeout_steps={} "
                "lockstep_long_waits={} rejected_frames={} ({}) boot_resends={} "
                "deadline_misses={} send_failures={} encode_failures={} diverged={}",
                s.mode, stats.steps, plant->time_s(), stats.commands_received,
                stats.commands_applied, stats.commands_superseded, stats.commands_not_current,
                stats.command_timeouts,
                stats.timeout_ticks, long_waits, stats.commands_rejected_total,
                rejections.empty() ? "none" : rejections, stats.boot_resends, deadline_misses,
                send_failures, stats.encode_failures, diverged);
      std::printf("exo-sim-nodes: %llu steps, %llu commands applied, %llu command timeouts, "
                  "%llu rejected frames\n",
                  static_cast<unsigned long long>(stats.steps),
                  static_cast<unsigned long long>(stats.commands_applied),
                  static_cast<unsigned long long>(stats.command_timeouts),
                  static_cast<unsigned long long>(stats.commands_rejected_total));
      std::fflush(stdout);
      if (diverged) exit_code = exo::service::kExitFailure;
    }  // endpoints before the context
    return exit_code;
  });
}
