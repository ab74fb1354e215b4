// exo-can-fault: a fault-injecting stand-in between two CAN bus segments. It forwards every frame
// of the nodes' bus to the gateway's bus and back (two threads, one per direction) and injects the
// configured faults (can_fault_injector.hpp) in the directions chosen, with a seeded RNG, counting
// what it did: one summary line per direction on stdout when it stops (SIGINT/SIGTERM or
// --duration-s). No DDS: it sits below the gateway, where the wire would be.
#include <signal.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "can/can_bus.hpp"
#include "can_fault/can_fault_injector.hpp"
#include "rt/realtime.hpp"

namespace {

std::atomic<bool> stop_requested{false};
void on_signal(int) { stop_requested.store(true); }

struct Direction {
  Direction(const char* direction, exo::can::CanBus* source, exo::can::CanBus* sink,
            exo::sim::CanFaultInjector faults)
      : name(direction), from(source), to(sink), injector(std::move(faults)) {}
  const char* name;
  exo::can::CanBus* from;
  exo::can::CanBus* to;
  exo::sim::CanFaultInjector injector;
  std::uint64_t send_failures = 0;
  std::uint64_t sent = 0;  // position of the next frame in this direction's output
  std::vector<std::pair<std::uint64_t, exo::sim::Injection>> injections;  // for --injection-log
};

// Forwards one direction until stopped; every wait is bounded so a stop is seen within 1 ms.
void forward(Direction& direction, std::uint64_t stop_at_ns) {
  constexpr std::uint64_t kMaxWait_ns = 1'000'000;
  can_frame frame{};
  while (!stop_requested.load(std::memory_order_relaxed)) {
    std::uint64_t now = exo::rt::monotonic_ns();
    if (stop_at_ns != 0 && now >= stop_at_ns) break;
    std::uint64_t wait_ns = kMaxWait_ns;
    if (const std::uint64_t due = direction.injector.next_due_ns(); due != 0) {
      wait_ns = due > now ? std::min(wait_ns, due - now) : 0;
    }
    if (direction.from->receive(frame, std::chrono::nanoseconds(wait_ns))) {
      direction.injector.on_frame(frame, exo::rt::monotonic_ns());
      while (direction.from->receive(frame, std::chrono::nanoseconds(0))) {
        direction.injector.on_frame(frame, exo::rt::monotonic_ns());
      }
    }
    now = exo::rt::monotonic_ns();
    direction.injector.poll(now);
    exo::sim::Injection injection = exo::sim::Injection::kForwarded;
    while (direction.injector.take_due(frame, now, &injection)) {
      if (!direction.to->send(frame)) {
        ++direction.send_failures;
        continue;
      }
      if (injection != exo::sim::Injection::kForwarded) direction.injections.emplace_back(direction.sent, injection);
      ++direction.sent;
    }
  }
}

// An 11-bit CAN id in decimal or 0x hex; false for anything else.
bool parse_can_id(const std::string& text, canid_t& id) {
  try {
    std::size_t used = 0;
    const unsigned long value = std::stoul(text, &used, 0);
    if (used != text.size() || value > CAN_SFF_MASK) return false;
    id = static_cast<canid_t>(value);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

void print_summary(const Direction& d) {
  const exo::sim::CanFaultStatistics& s = d.injector.statistics();
  std::printf(
      "exo-can-fault: summary direction=%s frames_in=%llu frames_out=%llu dropped=%llu "
      "silenced=%llu id_dropped=%llu corrupted=%llu wrong_dlc=%llu delayed=%llu reordered=%llu "
      "duplicated=%llu stale_injected=%llu unknown_id_injected=%llu flood_injected=%llu "
      "send_failures=%llu\n",
      d.name, static_cast<unsigned long long>(s.frames_in),
      static_cast<unsigned long long>(s.frames_out), static_cast<unsigned long long>(s.dropped),
      static_cast<unsigned long long>(s.silenced), static_cast<unsigned long long>(s.id_dropped),
      static_cast<unsigned long long>(s.corrupted), static_cast<unsigned long long>(s.wrong_dlc),
      static_cast<unsigned long long>(s.delayed), static_cast<unsigned long long>(s.reordered),
      static_cast<unsigned long long>(s.duplicated),
      static_cast<unsigned long long>(s.stale_injected),
      static_cast<unsigned long long>(s.unknown_id_injected),
      static_cast<unsigned long long>(s.flood_injected),
      static_cast<unsigned long long>(d.send_failures));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app(
      "exo-can-fault: forwards CAN frames between the nodes' bus and the gateway's bus, injecting "
      "faults (drop, corrupt, wrong DLC, delay, reorder, duplicate, stale counters, unknown ids, a "
      "silent node, one id's frames dropped, a flood) with a seeded RNG; prints what it did per "
      "direction when it stops. "
      "Percentages apply to every frame of a faulted direction inside the fault window.");
  std::string nodes_bus, gateway_bus, faulted = "to-gateway";
  exo::sim::CanFaultConfig config;
  std::uint64_t seed = 1;
  double duration_s = 0.0;
  std::string flood_id = "0x000";
  std::vector<std::string> drop_ids;
  std::string injection_log;
  app.add_option("--nodes-bus", nodes_bus, "the node controllers' bus URI, e.g. udp://239.0.0.2:47001")
      ->required();
  app.add_option("--gateway-bus", gateway_bus, "the gateway's bus URI, e.g. udp://239.0.0.1:47000")
      ->required();
  app.add_option("--faulted", faulted, "the directions faults apply to")
      ->check(CLI::IsMember({"to-gateway", "to-nodes", "both"}))
      ->capture_default_str();
  const auto percent = CLI::Range(0.0, 100.0);
  app.add_option("--drop-percent", config.drop_percent, "frames lost")->check(percent);
  app.add_option("--corrupt-percent", config.corrupt_percent,
                 "frames with one payload bit flipped (CRC not updated)")->check(percent);
  app.add_option("--wrong-dlc-percent", config.wrong_dlc_percent,
                 "frames one byte longer (8: shorter), resealed")->check(percent);
  app.add_option("--delay-percent", config.delay_percent, "frames held --delay-ms")->check(percent);
  app.add_option("--delay-ms", config.delay_ms, "delay of a delayed frame")
      ->check(CLI::Range(0.0, 10000.0));
  app.add_option("--reorder-percent", config.reorder_percent,
                 "frames sent after the next frame of their id")->check(percent);
  app.add_option("--duplicate-percent", config.duplicate_percent, "frames sent twice")->check(percent);
  app.add_option("--stale-percent", config.stale_percent,
                 "frames followed by a copy of their id's frame 8 frames back")->check(percent);
  app.add_option("--unknown-id-percent", config.unknown_id_percent,
                 "frames followed by a sealed copy under an id outside the protocol")->check(percent);
  app.add_option("--silent-node", config.silent_node, "drop every frame of this node (0..3)")
      ->check(CLI::Range(0, 3));
  app.add_option(
      "--drop-id", drop_ids,
      "drop every frame of this protocol id (decimal or 0x hex; repeatable), e.g. 0x030: "
      "the left foot's plantar frame");
  app.add_option("--flood-fps", config.flood_fps, "inject this many frames per second")
      ->check(CLI::Range(0.0, 100000.0));
  app.add_option("--flood-id", flood_id, "11-bit id of the flood frames (decimal or 0x hex)")
      ->capture_default_str();
  app.add_option("--fault-start-s", config.start_s, "faults start this long after the first frame")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--fault-duration-s", config.duration_s, "faults last this long (0: to the end)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--seed", seed, "RNG seed (one stream per direction: seed, seed + 1)")
      ->capture_default_str();
  app.add_option("--injection-log", injection_log,
                 "write '<direction> <position> <what>' for every frame it made or changed, position "
                 "counting the frames it sent that way from 0 (written when it stops)");
  app.add_option("--duration-s", duration_s, "stop after this long (0: at SIGINT/SIGTERM)")
      ->check(CLI::NonNegativeNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "exo-can-fault: %s\n", e.what());
    return 2;
  }
  if (!parse_can_id(flood_id, config.flood_id)) {
    std::fprintf(stderr, "exo-can-fault: --flood-id: '%s' is not an 11-bit id (0..0x7FF)\n",
                 flood_id.c_str());
    return 2;
  }
  for (const std::string& text : drop_ids) {
    canid_t id = 0;
    if (!parse_can_id(text, id)) {
      std::fprintf(stderr, "exo-can-fault: --drop-id: '%s' is not an 11-bit id (0..0x7FF)\n",
                   text.c_str());
      return 2;
    }
    config.drop_ids.set(id);
  }

  std::unique_ptr<exo::can::CanBus> nodes, gateway;
  try {
    config.validate();
    exo::can::CanBusUri nodes_uri = exo::can::parse_can_bus_uri(nodes_bus);
    exo::can::CanBusUri gateway_uri = exo::can::parse_can_bus_uri(gateway_bus);
    if (nodes_uri.to_string() == gateway_uri.to_string()) {
      throw std::invalid_argument("--nodes-bus and --gateway-bus must be different buses");
    }
    // A bridge must not hear what it forwards: its own frames are filtered on both sides.
    nodes_uri.receive_own_frames = false;
    gateway_uri.receive_own_frames = false;
    nodes = exo::can::open_can_bus(nodes_uri);
    gateway = exo::can::open_can_bus(gateway_uri);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "exo-can-fault: %s\n", e.what());
    return 2;
  } catch (const exo::can::CanBusError& e) {
    std::fprintf(stderr, "exo-can-fault: %s\n", e.what());
    return 1;
  }

  const exo::sim::CanFaultConfig none;
  const bool to_gateway = faulted != "to-nodes";
  const bool to_nodes = faulted != "to-gateway";
  Direction up{"to-gateway", nodes.get(), gateway.get(),
               exo::sim::CanFaultInjector(to_gateway ? config : none, seed)};
  Direction down{"to-nodes", gateway.get(), nodes.get(),
                 exo::sim::CanFaultInjector(to_nodes ? config : none, seed + 1)};

  struct sigaction action {};
  action.sa_handler = on_signal;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  std::printf("exo-can-fault: forwarding %s <-> %s, faults %s, seed %llu\n",
              nodes->name().c_str(), gateway->name().c_str(), faulted.c_str(),
              static_cast<unsigned long long>(seed));
  std::fflush(stdout);
  const std::uint64_t stop_at_ns =
      duration_s > 0.0 ? exo::rt::monotonic_ns() + static_cast<std::uint64_t>(duration_s * 1e9) : 0;
  std::thread down_thread([&] { forward(down, stop_at_ns); });
  forward(up, stop_at_ns);
  stop_requested.store(true);
  down_thread.join();
  print_summary(up);
  print_summary(down);
  std::fflush(stdout);
  if (!injection_log.empty()) {
    std::FILE* log = std::fopen(injection_log.c_str(), "w");
    if (log == nullptr) {
      std::fprintf(stderr, "exo-can-fault: cannot write --injection-log %s\n", injection_log.c_str());
      return 1;
    }
    for (const Direction* d : {&up, &down}) {
      for (const auto& [position, injection] : d->injections) {
        std::fprintf(log, "%s %llu %s\n", d->name, static_cast<unsigned long long>(position),
                     exo::sim::to_string(injection));
      }
    }
    std::fclose(log);
  }
  return 0;
}
