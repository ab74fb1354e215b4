// CAN faults through the real processes: exo-sim-nodes (HUALEX, 4 nodes, real time) on one udp
// CAN group, exo-gateway on another, exo-can-fault forwarding between them and injecting one
// fault; this test plays the controller over DDS (DDS domains 200-204 and 212) and listens on both
// groups like any bus participant (one case adds exo-gait on the gateway's sensor_frame). Asserted
// per fault, from what the processes count and log and from the frames on the wire:
//   - every frame the stand-in corrupted, cut, replayed, duplicated, reordered or invented (its
//     --injection-log) is rejected by its receiver with the matching reason; none is accepted
//     (the command frames' 8-bit counter tells a replayed or held-back command from a new one;
//     with the former 4-bit counter the nodes accepted 1-10 of ~35-40 replays per run);
//   - each receiver rejects, by reason, exactly what a FrameDecoder rejects on what reached it;
//   - no command frame reaching the nodes carries an enabled torque the controller did not send
//     for that counter, and no SensorFrame carries an encoder value no node sent;
//   - a silent node (or 50 % loss) trips the gateway's per-node watchdog: commands go out
//     enable=false, the nodes report "disabled", forwarding resumes when the node is back.
// Scheduling stalls of this shared machine (no real-time priority) trip the 10 ms node watchdog
// now and then for every node at once, fault or not: node timeouts are printed, asserted only
// where the fault must cause them.
// Shutdown order, so the counts are exact: the stand-in stops first (everything it forwarded has
// been received), then the nodes and the gateway. Its stop starts one silence of every node for
// the gateway (4 node timeouts) and of the commands for the nodes (1 command timeout): those are
// taken off the summaries' totals.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>
#include <vector>

#include "can/can_bus.hpp"
#include "can/candump_log.hpp"
#include "can/frame_decoder.hpp"
#include "can/protocol.hpp"
#include "dds/reader.hpp"
#include "dds/topics.hpp"
#include "dds/wait.hpp"
#include "support/scaled_waits.hpp"
#include "dds/writer.hpp"
#include "bus_recorder.hpp"
#include "fault_process.hpp"
#include "support/child_process.hpp"

namespace exo::fault_test {
namespace {

using namespace std::chrono_literals;
namespace topics = dds::topics;
using Clock = std::chrono::steady_clock;

constexpr std::uint32_t kLossDomain = 200;      // drops
constexpr std::uint32_t kCorruptDomain = 201;   // corrupt, wrong DLC, unknown ids
constexpr std::uint32_t kOrderDomain = 202;     // delay, duplicates, reorder, stale counters
constexpr std::uint32_t kSilentDomain = 203;    // a silent node
constexpr std::uint32_t kFloodDomain = 204;     // the flood
constexpr std::uint32_t kDroppedIdDomain = 212;  // one id's frames dropped (a plantar source stops)

constexpr std::size_t kJoints = 4;
constexpr int kGatewayNodeTimeouts_AtStop = 4;  // the stand-in's stop silences every node
constexpr int kNodeCommandTimeouts_AtStop = 1;  // ... and the commands

// The controller's torque for joint j answering sample s, in raw 0.01 N m steps: 1..40 (0.01 to
// 0.4 N m, harmless), changing every 16 samples so that a command replayed under an older counter
// carries torques that differ from the current ones.
std::int16_t commanded_raw(std::uint64_t s, std::size_t j) {
  return static_cast<std::int16_t>(1 + ((s >> 4) * 7 + 3 * j) % 40);
}

std::int64_t now_ns() { return Clock::now().time_since_epoch().count(); }

// key=value tokens of the last line containing `marker`.
std::map<std::string, std::string> summary_fields(const std::string& log, const std::string& marker) {
  std::map<std::string, std::string> fields;
  std::istringstream lines(log);
  std::string line, last;
  while (std::getline(lines, line)) {
    if (line.find(marker) != std::string::npos) last = line;
  }
  static const std::regex kToken(R"(([a-z_0-9]+)=([^ ,()]+))");
  for (std::sregex_iterator it(last.begin(), last.end(), kToken), end; it != end; ++it) {
    fields[(*it)[1]] = (*it)[2];
  }
  return fields;
}

std::uint64_t field(const std::map<std::string, std::string>& fields, const std::string& key) {
  const auto it = fields.find(key);
  if (it == fields.end()) {
    ADD_FAILURE() << "no " << key << " in the summary";
    return 0;
  }
  return std::stoull(it->second);
}

// "bad CRC: 5" in a summary line's rejection list (0 when that reason is absent).
std::uint64_t rejections(const std::string& log, const std::string& marker, const std::string& reason) {
  std::istringstream lines(log);
  std::string line, last;
  while (std::getline(lines, line)) {
    if (line.find(marker) != std::string::npos) last = line;
  }
  const std::size_t at = last.find(reason + ": ");
  return at == std::string::npos ? 0 : std::stoull(last.substr(at + reason.size() + 2));
}

std::size_t count_lines(const std::string& log, const std::string& text) {
  std::size_t n = 0;
  for (std::size_t at = log.find(text); at != std::string::npos; at = log.find(text, at + 1)) ++n;
  return n;
}

// The stand-in as a child process (not a DDS service: none of ServiceProcess's options).
class FaultProcess {
 public:
  FaultProcess(const std::vector<std::string>& arguments, const std::string& stem)
      : pid_(test::spawn_child(EXO_CAN_FAULT_EXE, arguments, stem + ".stdout", stem + ".stderr")) {}
  ~FaultProcess() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      test::wait_child(pid_, 5s);
    }
  }
  FaultProcess(const FaultProcess&) = delete;
  FaultProcess& operator=(const FaultProcess&) = delete;
  // SIGTERM, then its exit code (-1: did not exit normally within 5 s).
  int stop() {
    kill(pid_, SIGTERM);
    const auto status = test::wait_child(pid_, 5s);
    if (!status) return -1;
    pid_ = -1;
    return WIFEXITED(*status) ? WEXITSTATUS(*status) : -1;
  }

 private:
  pid_t pid_;
};

struct RunResult {
  std::string gateway_log, nodes_log, fault_out;
  std::map<std::string, std::string> gateway, nodes, to_gateway, to_nodes;  // summary fields
  // The gateway's node timeouts before the stop, grouped by the moment they were logged: a group
  // of all 4 nodes is a stall (a process of the chain not scheduled for over 10 ms on a loaded
  // machine: every node falls silent at once), a smaller group a node lost on its own.
  std::size_t all_node_timeouts = 0;            // groups of 4
  std::array<std::size_t, kJoints> single_node_timeouts{};  // per node, in groups of fewer
  std::vector<RecordedFrame> node_bus, gateway_bus;
  // The stand-in's --injection-log: direction -> (position in its output, what it did).
  std::map<std::string, std::vector<std::pair<std::size_t, std::string>>> injections;
  // (counter, leg, the leg's torques): what each leg's frame may carry.
  std::set<std::tuple<std::uint8_t, std::size_t, std::array<std::int16_t, can::kJointsPerLeg>>>
      sent;
  std::vector<msg::SensorFrame> sensor_frames;
  std::uint64_t commands_published = 0;
  std::int64_t fault_start_ns = 0, fault_end_ns = 0;  // of the fault window (test clock)
  std::string name;
  // With FaultCase::with_gait: exo-gait's log (stopped before the stand-in) and its gait_phase.
  struct Phase {
    std::uint64_t index;
    msg::LegPhase left, right;
    double left_load;
  };
  std::string gait_log;
  std::vector<Phase> phases;
};

struct FaultCase {
  std::uint32_t domain;
  std::string name;
  std::vector<std::string> fault_arguments;  // exo-can-fault's, bus URIs added here
  double fault_start_s = 1.5;                // after the first frame: the loop runs by then
  double fault_duration_s = 2.0;
  double clean_tail_s = 0.7;                 // after the window: recovery
  bool with_gait = false;                    // exo-gait on the gateway's sensor_frame as well
};

// A udp group and port of this process and case (tests running at once never share a bus).
std::string bus_uri(int which) { return private_bus_uri(254, 41000, 8000, which); }

RunResult run_case(const FaultCase& c) {
  RunResult r;
  r.name = c.name;
  const std::string dir = output_directory("can_" + c.name);
  const std::string nodes_bus = bus_uri(0), gateway_bus = bus_uri(1);

  dds::DdsContext context(context_config(c.domain, c.name, "can-fault-test"));
  dds::Reader sensors(context, topics::kSensorFrame.with_profile(dds::qos::kStream1kHzLog));
  dds::Writer commands(context, topics::kJointCommand);

  CanBusRecorder node_listener(nodes_bus), gateway_listener(gateway_bus);
  ServiceProcess gateway(EXO_GATEWAY_EXE,
                         {"--joints", "4", "--can-bus", gateway_bus, "--status-period-ms", "100"},
                         c.domain, c.name, dir + "/gateway");
  std::vector<std::string> fault_args = {"--nodes-bus", nodes_bus, "--gateway-bus", gateway_bus,
                                         "--fault-start-s", std::to_string(c.fault_start_s),
                                         "--fault-duration-s", std::to_string(c.fault_duration_s),
                                         "--seed", "10", "--injection-log", dir + "/injections.txt"};
  fault_args.insert(fault_args.end(), c.fault_arguments.begin(), c.fault_arguments.end());
  const std::string fault_stem = dir + "/can_fault";
  FaultProcess stand_in(fault_args, fault_stem);
  if (!exo::test::wait_for_matched(commands, 1, 15s) || !exo::test::wait_for_matched(sensors, 1, 15s)) {
    ADD_FAILURE() << "the gateway did not match\n" << gateway.stderr_text();
    return r;
  }
  std::optional<ServiceProcess> gait;
  // The mutex before the reader: on an early return the reader (whose callback locks it) goes
  // first.
  std::mutex phase_mutex;
  std::optional<dds::Reader<msg::GaitPhase, msg::GaitPhasePubSubType>> phase_reader;
  if (c.with_gait) {
    r.phases.reserve(8000);
    gait.emplace(EXO_GAIT_EXE,
                 std::vector<std::string>{"--joints", "4", "--status-period-ms", "200"}, c.domain,
                 c.name, dir + "/gait");
    phase_reader.emplace(
        context, topics::kGaitPhase.with_profile(dds::qos::kStream1kHzLog),
        [&](const msg::GaitPhase& g, const dds::SampleMeta&) {
          std::lock_guard<std::mutex> lock(phase_mutex);
          r.phases.push_back({g.sample_index(), g.left(), g.right(), g.left_load_fraction()});
        });
    if (!exo::test::wait_for_matched(*phase_reader, 1, 15s)) {
      ADD_FAILURE() << "exo-gait did not match\n" << gait->stderr_text();
      return r;
    }
  }
  ServiceProcess nodes(EXO_SIM_NODES_EXE, {"--mode", "realtime", "--plant", "hualex", "--can-bus", nodes_bus},
                       c.domain, c.name, dir + "/nodes");

  // The controller: one command per new SensorFrame, answering it.
  msg::SensorFrame frame;
  msg::JointCommand command;
  command.joint_count(kJoints);
  command.enable(true);
  std::int64_t first_frame_ns = 0;
  const double run_s = c.fault_start_s + c.fault_duration_s + c.clean_tail_s;
  const auto give_up = Clock::now() + 30s;
  while (Clock::now() < give_up && nodes.running()) {
    bool fresh = false;
    while (sensors.take_next(frame)) {
      r.sensor_frames.push_back(frame);
      fresh = true;
    }
    if (fresh) {
      const std::uint64_t s = frame.sample_index();
      std::array<std::int16_t, kJoints> raw{};
      for (std::size_t j = 0; j < kJoints; ++j) {
        raw[j] = commanded_raw(s, j);
        command.torque()[j] = can::raw_to_torque(raw[j]);
      }
      command.sample_index(s);
      commands.publish(command);
      for (std::size_t leg = 0; leg < can::kLegCount; ++leg) {
        r.sent.insert({can::command_counter(s), leg, {raw[2 * leg], raw[2 * leg + 1]}});
      }
      ++r.commands_published;
    }
    if (first_frame_ns == 0 && !node_listener.frames().empty()) {
      first_frame_ns = node_listener.frames().front().time_ns;
      r.fault_start_ns = first_frame_ns + static_cast<std::int64_t>(c.fault_start_s * 1e9);
      r.fault_end_ns = r.fault_start_ns + static_cast<std::int64_t>(c.fault_duration_s * 1e9);
    }
    if (first_frame_ns != 0 && now_ns() - first_frame_ns > static_cast<std::int64_t>(run_s * 1e9)) break;
    std::this_thread::sleep_for(100us);
  }
  // The gateway logs from a thread every 20 ms: what it logged during the run is out by now.
  std::this_thread::sleep_for(100ms);
  if (gait) {
    // Before the stand-in's stop silences every source.
    EXPECT_EQ(gait->signal_and_wait(SIGTERM, 10s), 0) << gait->stderr_text();
    r.gait_log = gait->stderr_text();
    phase_reader.reset();
  }
  {
    // Lines logged within 10 ms of a group's first one (the logger drains every 20 ms) join it.
    std::vector<std::set<int>> groups;
    double group_start_s = -1.0;
    std::istringstream lines(gateway.stderr_text());
    std::string line;
    static const std::regex kTimeout(R"(^\S+T\d+:(\d+):([0-9.]+) .*node timeout node=(\d))");
    std::smatch m;
    while (std::getline(lines, line)) {
      if (!std::regex_search(line, m, kTimeout)) continue;
      const double t_s = std::stoi(m[1]) * 60.0 + std::stod(m[2]);
      if (groups.empty() || t_s - group_start_s > 0.010) {
        groups.emplace_back();
        group_start_s = t_s;
      }
      groups.back().insert(std::stoi(m[3]));
    }
    for (const std::set<int>& group : groups) {
      if (group.size() == kJoints) {
        ++r.all_node_timeouts;
      } else {
        for (int node : group) ++r.single_node_timeouts[static_cast<std::size_t>(node)];
      }
    }
  }

  EXPECT_EQ(stand_in.stop(), 0) << test::read_text(fault_stem + ".stderr");
  std::this_thread::sleep_for(100ms);  // both sides time out once (see the header)
  EXPECT_EQ(nodes.signal_and_wait(SIGTERM, 10s), 0) << nodes.stderr_text();
  EXPECT_EQ(gateway.signal_and_wait(SIGTERM, 10s), 0) << gateway.stderr_text();
  node_listener.stop();
  gateway_listener.stop();

  r.gateway_log = gateway.stderr_text();
  r.nodes_log = nodes.stderr_text();
  r.fault_out = test::read_text(fault_stem + ".stdout");
  r.gateway = summary_fields(r.gateway_log, "summary frames_received");
  r.nodes = summary_fields(r.nodes_log, "summary mode=");
  r.to_gateway = summary_fields(r.fault_out, "direction=to-gateway");
  r.to_nodes = summary_fields(r.fault_out, "direction=to-nodes");
  {
    std::istringstream lines(test::read_text(dir + "/injections.txt"));
    std::string direction, what;
    std::size_t position = 0;
    while (lines >> direction >> position >> what) r.injections[direction].emplace_back(position, what);
  }
  r.node_bus = node_listener.frames();
  r.gateway_bus = gateway_listener.frames();
  // What each side's bus carried, for a look with can-utils (test clock, the nodes' bus as can0).
  for (const auto& [bus, name] : {std::pair{&r.node_bus, "nodes"}, std::pair{&r.gateway_bus, "gateway"}}) {
    can::CandumpLogWriter log(dir + "/" + name + "_bus.log");
    for (const RecordedFrame& f : *bus) {
      log.write(std::chrono::nanoseconds(f.time_ns), std::string(name) == "nodes" ? "can0" : "can1", f.frame);
    }
  }
  return r;
}

std::uint64_t gateway_rejected(const RunResult& r, const std::string& reason) {
  return rejections(r.gateway_log, "summary frames_received", reason);
}
std::uint64_t nodes_rejected(const RunResult& r, const std::string& reason) {
  return rejections(r.nodes_log, "summary mode=", reason);
}

// The receivers' view of a capture: the command frames of the nodes' bus (what the nodes get) or
// the node frames of the gateway's bus (what the gateway gets: its own commands go to it as sent
// frames), in arrival order, through a FrameDecoder like theirs. The verdict of every frame.
struct Replay {
  std::vector<const RecordedFrame*> frames;
  std::vector<can::Rejection> verdicts;
  can::FrameDecoder decoder;
};
Replay replay(const std::vector<RecordedFrame>& bus, bool commands) {
  Replay out;
  for (const RecordedFrame& f : bus) {
    if (can::is_joint_torque_command_id(f.frame.can_id) != commands) continue;
    can::DecodedFrame decoded;
    out.frames.push_back(&f);
    out.verdicts.push_back(out.decoder.decode(f.frame, decoded));
  }
  return out;
}

const char* kReasons[] = {"unknown id", "wrong DLC", "bad CRC", "repeated rolling counter",
                          "stale rolling counter"};
const can::Rejection kReasonCodes[] = {can::Rejection::kUnknownId, can::Rejection::kWrongDlc,
                                       can::Rejection::kBadCrc, can::Rejection::kRepeatedCounter,
                                       can::Rejection::kStaleCounter};

// The receivers reject exactly what the protocol rejects on what they received, by reason: the
// nodes always (they never reset a stream); the gateway when it declared no node lost before the
// stop (a lost node's stream is reset, which this replay does not model).
void expect_receivers_follow_the_protocol(const RunResult& r) {
  const Replay commands = replay(r.node_bus, true), feedback = replay(r.gateway_bus, false);
  for (std::size_t i = 0; i < std::size(kReasons); ++i) {
    EXPECT_EQ(nodes_rejected(r, kReasons[i]), commands.decoder.rejected(kReasonCodes[i])) << kReasons[i];
    if (field(r.gateway, "node_timeouts") == kGatewayNodeTimeouts_AtStop) {
      EXPECT_EQ(gateway_rejected(r, kReasons[i]), feedback.decoder.rejected(kReasonCodes[i])) << kReasons[i];
    }
  }
}

// The frames the stand-in made or changed in one direction (its --injection-log), looked up in
// the receivers' replay of that side's capture: the capture holds every frame it sent that way,
// in its order (checked), so position n of its output is frame n of the replay. Each one must be
// rejected for `reason`; none may be accepted. (With the former 4-bit command counter a replayed
// or held-back command could land in the counter's window again after 8 or more cycles without a
// command: the nodes accepted 1-10 stale replays per run. The 8-bit counter leaves no window.)
// Returns how many were accepted (asserted 0, printed).
std::size_t expect_injected_frames_rejected(const RunResult& r, const char* direction,
                                            const char* what, can::Rejection reason) {
  const bool to_gateway = std::string(direction) == "to-gateway";
  const Replay replayed = replay(to_gateway ? r.gateway_bus : r.node_bus, !to_gateway);
  const auto& fields = to_gateway ? r.to_gateway : r.to_nodes;
  EXPECT_EQ(replayed.frames.size(), field(fields, "frames_out")) << direction << ": the listener missed frames";
  std::size_t injected = 0, wrong = 0, accepted = 0;
  const auto found = r.injections.find(direction);
  if (found == r.injections.end()) return 0;
  for (const auto& [position, kind] : found->second) {
    if (kind != what) continue;
    ++injected;
    if (position >= replayed.verdicts.size()) {
      ++wrong;
      continue;
    }
    const can::Rejection verdict = replayed.verdicts[position];
    if (verdict == reason) continue;
    if (verdict == can::Rejection::kNone) {
      ++accepted;
    } else {
      ++wrong;
    }
  }
  EXPECT_GT(injected, 0U) << direction << " " << what;
  EXPECT_EQ(accepted, 0U) << direction << ": " << what << " frames accepted by their receiver";
  EXPECT_EQ(wrong, 0U) << direction << ": " << what << " frames not rejected as " << can::to_string(reason);
  std::printf("[%s] %s %s: %zu injected, %zu rejected as %s, %zu accepted\n", r.name.c_str(),
              direction, what, injected, injected - wrong - accepted, can::to_string(reason),
              accepted);
  return accepted;
}

// Every command frame on the nodes' bus that a node would accept on its content (CRC, DLC, range)
// and that enables a joint carries torques the controller sent for that leg under that counter.
void expect_no_command_the_controller_did_not_send(const RunResult& r) {
  std::size_t enabled = 0, foreign = 0;
  for (const RecordedFrame& f : r.node_bus) {
    if (!can::is_joint_torque_command_id(f.frame.can_id)) continue;
    can::DecodedFrame decoded;
    if (can::decode(f.frame, decoded) != can::Rejection::kNone) continue;
    const auto& cmd = std::get<can::LegTorqueCommand>(decoded.payload);
    bool any_enabled = false;
    std::array<std::int16_t, can::kJointsPerLeg> raw{};
    for (std::size_t j = 0; j < can::kJointsPerLeg; ++j) {
      any_enabled = any_enabled || cmd.enable[j];
      raw[j] = static_cast<std::int16_t>(std::lround(cmd.torque_Nm[j] / can::kTorqueScale_Nm));
    }
    if (!any_enabled) continue;
    ++enabled;
    if (r.sent.count({cmd.counter, cmd.leg, raw}) == 0) ++foreign;
  }
  EXPECT_GT(enabled, 1000U) << "the loop did not run (two frames per command)";
  EXPECT_EQ(foreign, 0U) << "enabled command frames on the nodes' bus the controller never sent";
}

// Every encoder value of a node in a SensorFrame (node ok) is one that node put on its bus.
void expect_no_sensor_value_the_nodes_did_not_send(const RunResult& r) {
  std::array<std::set<std::uint32_t>, kJoints> sent_ticks;
  for (const RecordedFrame& f : r.node_bus) {
    can::DecodedFrame decoded;
    if (can::decode(f.frame, decoded) != can::Rejection::kNone) continue;
    if (decoded.type != can::FrameType::kJointFeedback) continue;
    const auto& fb = std::get<can::JointFeedback>(decoded.payload);
    sent_ticks[fb.node].insert(fb.encoder_ticks);
  }
  std::size_t checked = 0, unknown = 0;
  for (const msg::SensorFrame& s : r.sensor_frames) {
    for (std::size_t j = 0; j < kJoints; ++j) {
      if ((s.node_ok_mask() & (1U << j)) == 0) continue;
      ++checked;
      if (sent_ticks[j].count(static_cast<std::uint32_t>(s.encoder_ticks()[j])) == 0) ++unknown;
    }
  }
  EXPECT_GT(checked, 1000U);
  EXPECT_EQ(unknown, 0U) << "encoder values in sensor_frame that no node sent";
}

// What every case asserts besides its own fault: the receivers reject exactly what the protocol's
// decoder rejects, no enabled command carries torques the controller did not send, and no sensor
// value is one no node sent.
void expect_no_fault_became_motion(const RunResult& r) {
  expect_receivers_follow_the_protocol(r);
  expect_no_command_the_controller_did_not_send(r);
  expect_no_sensor_value_the_nodes_did_not_send(r);
}

std::uint64_t gateway_node_timeouts_during_run(const RunResult& r) {
  const std::uint64_t total = field(r.gateway, "node_timeouts");
  return total >= kGatewayNodeTimeouts_AtStop ? total - kGatewayNodeTimeouts_AtStop : 0;
}
std::size_t single_node_timeouts(const RunResult& r) {
  std::size_t n = 0;
  for (std::size_t t : r.single_node_timeouts) n += t;
  return n;
}
std::uint64_t node_command_timeouts_during_run(const RunResult& r) {
  const std::uint64_t total = field(r.nodes, "command_timeouts");
  return total >= kNodeCommandTimeouts_AtStop ? total - kNodeCommandTimeouts_AtStop : 0;
}

void report(const RunResult& r, const std::string& name) {
  std::printf("[%s] stand-in: %s\n", name.c_str(), r.fault_out.c_str());
  std::printf("[%s] gateway node timeouts during the run: %zu single-node, %zu all-node (stalls)\n",
              name.c_str(), single_node_timeouts(r), r.all_node_timeouts);
  std::printf("[%s] gateway: node_timeouts(run)=%llu withheld=%s cycles=%s incomplete=%s rejected=%s "
              "commands=%s; nodes: command_timeouts(run)=%llu applied=%s rejected=%s; "
              "controller commands published=%llu\n",
              name.c_str(), static_cast<unsigned long long>(gateway_node_timeouts_during_run(r)),
              r.gateway.count("withheld_node_silent") ? r.gateway.at("withheld_node_silent").c_str() : "?",
              r.gateway.count("cycles") ? r.gateway.at("cycles").c_str() : "?",
              r.gateway.count("incomplete_cycles") ? r.gateway.at("incomplete_cycles").c_str() : "?",
              r.gateway.count("frames_rejected") ? r.gateway.at("frames_rejected").c_str() : "?",
              r.gateway.count("commands") ? r.gateway.at("commands").c_str() : "?",
              static_cast<unsigned long long>(node_command_timeouts_during_run(r)),
              r.nodes.count("commands_applied") ? r.nodes.at("commands_applied").c_str() : "?",
              r.nodes.count("rejected_frames") ? r.nodes.at("rejected_frames").c_str() : "?",
              static_cast<unsigned long long>(r.commands_published));
  std::fflush(stdout);
}

// --- Lost frames ------------------------------------------------------------------------------

// 1 % and 10 % in both directions: the gateway publishes incomplete cycles (the lost node keeps
// its last value, counted), every enabled command is the controller's, the loop keeps running.
// The loss itself does not trip the 10 ms node watchdog (10 frames of one node in a row at 10 %:
// 1e-10 per frame); scheduling stalls on a loaded machine do, now and then, with or without the
// loss: node timeouts are printed, not asserted.
void expect_loss_survived(const RunResult& r) {
  EXPECT_GT(field(r.to_gateway, "dropped"), 0U);
  EXPECT_GT(field(r.to_nodes, "dropped"), 0U);
  EXPECT_GT(field(r.gateway, "incomplete_cycles"), 0U) << "lost feedback frames show as incomplete cycles";
  // A lost frame is a counter skip; a run of 8 or more lost (or late) frames of one stream makes
  // the next look old to a 4-bit counter: stale, rejected, until the sequence resynchronises.
  EXPECT_EQ(field(r.gateway, "frames_rejected"),
            gateway_rejected(r, "stale rolling counter") + gateway_rejected(r, "repeated rolling counter"));
  EXPECT_EQ(field(r.nodes, "rejected_frames"), nodes_rejected(r, "stale rolling counter") +
                                                   nodes_rejected(r, "repeated rolling counter"));
  expect_no_fault_became_motion(r);
  // The loop keeps running: enabled commands reach the nodes through most of the window (at 10 %
  // both ways about 80 % of the 1 ms cycles; the bound leaves room for a loaded machine).
  // Per leg: both of its joints enabled; the smaller of the two legs' counts.
  std::array<std::size_t, can::kLegCount> enabled_per_leg{};
  for (const RecordedFrame& f : r.node_bus) {
    can::DecodedFrame d;
    if (f.time_ns < r.fault_start_ns || f.time_ns >= r.fault_end_ns ||
        can::decode(f.frame, d) != can::Rejection::kNone || d.type != can::FrameType::kJointTorqueCommand) {
      continue;
    }
    const auto& cmd = std::get<can::LegTorqueCommand>(d.payload);
    if (cmd.enable[0] && cmd.enable[1]) ++enabled_per_leg[cmd.leg];
  }
  const std::size_t enabled_in_window = std::min(enabled_per_leg[0], enabled_per_leg[1]);
  const double window_ms = static_cast<double>(r.fault_end_ns - r.fault_start_ns) * 1e-6;
  std::printf("[%s] enabled commands at the nodes in the fault window: %zu in %.0f ms\n", r.name.c_str(),
              enabled_in_window, window_ms);
  EXPECT_GT(static_cast<double>(enabled_in_window), 0.5 * window_ms);
}

TEST(CanFaultProcess, OnePercentDroppedTheLoopKeepsRunning) {
  const RunResult r = run_case({kLossDomain, "drop1", {"--faulted", "both", "--drop-percent", "1"}});
  report(r, "drop 1%");
  expect_loss_survived(r);
}

TEST(CanFaultProcess, TenPercentDroppedTheLoopKeepsRunning) {
  const RunResult r = run_case({kLossDomain, "drop10", {"--faulted", "both", "--drop-percent", "10"}});
  report(r, "drop 10%");
  expect_loss_survived(r);
}

// 50 %: runs of 10 lost frames of a node happen (about 2 a second for 4 nodes), the gateway
// declares the node silent and sends enable=false until it reports again; the loop recovers.
TEST(CanFaultProcess, FiftyPercentDroppedTheWatchdogDisablesTheCommands) {
  const RunResult r = run_case({kLossDomain, "drop50", {"--faulted", "both", "--drop-percent", "50"}});
  report(r, "drop 50%");
  EXPECT_GT(single_node_timeouts(r), 0U);
  EXPECT_GT(field(r.gateway, "withheld_node_silent"), 0U);
  EXPECT_GE(count_lines(r.gateway_log, "controller commands withheld"), 1U);
  // Only counter rejections (runs of 8+ lost frames look stale, of 16 repeated, to a 4-bit counter).
  EXPECT_EQ(field(r.gateway, "frames_rejected"),
            gateway_rejected(r, "stale rolling counter") + gateway_rejected(r, "repeated rolling counter"));
  expect_receivers_follow_the_protocol(r);
  // Disabled frames reached the nodes during the window; enabled ones again after it.
  std::size_t disabled_in_window = 0, enabled_after = 0;
  for (const RecordedFrame& f : r.node_bus) {
    if (!can::is_joint_torque_command_id(f.frame.can_id)) continue;
    can::DecodedFrame d;
    if (can::decode(f.frame, d) != can::Rejection::kNone) continue;
    const auto& cmd = std::get<can::LegTorqueCommand>(d.payload);
    const bool enabled = cmd.enable[0] || cmd.enable[1];
    if (!enabled && f.time_ns > r.fault_start_ns && f.time_ns < r.fault_end_ns) ++disabled_in_window;
    if (enabled && f.time_ns > r.fault_end_ns + 200'000'000) ++enabled_after;
  }
  EXPECT_GT(disabled_in_window, 0U);
  EXPECT_GT(enabled_after, 100U) << "forwarding did not resume after the loss ended";
  expect_no_command_the_controller_did_not_send(r);
  expect_no_sensor_value_the_nodes_did_not_send(r);
}

// --- Bad frames: each one rejected by its receiver for the reason injected ---------------------

TEST(CanFaultProcess, CorruptPayloadsAreRejectedAsBadCrc) {
  const RunResult r = run_case({kCorruptDomain, "corrupt", {"--faulted", "both", "--corrupt-percent", "2"}});
  report(r, "corrupt 2%");
  EXPECT_GT(field(r.to_gateway, "corrupted"), 0U);
  EXPECT_GT(field(r.to_nodes, "corrupted"), 0U);
  expect_injected_frames_rejected(r, "to-gateway", "corrupted", can::Rejection::kBadCrc);
  expect_injected_frames_rejected(r, "to-nodes", "corrupted", can::Rejection::kBadCrc);
  EXPECT_EQ(gateway_rejected(r, "bad CRC"), field(r.to_gateway, "corrupted"));
  EXPECT_EQ(nodes_rejected(r, "bad CRC"), field(r.to_nodes, "corrupted"));
  expect_no_fault_became_motion(r);
}

TEST(CanFaultProcess, WrongDlcIsRejected) {
  const RunResult r = run_case({kCorruptDomain, "dlc", {"--faulted", "both", "--wrong-dlc-percent", "2"}});
  report(r, "wrong DLC 2%");
  EXPECT_GT(field(r.to_gateway, "wrong_dlc"), 0U);
  EXPECT_GT(field(r.to_nodes, "wrong_dlc"), 0U);
  expect_injected_frames_rejected(r, "to-gateway", "wrong_dlc", can::Rejection::kWrongDlc);
  expect_injected_frames_rejected(r, "to-nodes", "wrong_dlc", can::Rejection::kWrongDlc);
  EXPECT_EQ(gateway_rejected(r, "wrong DLC"), field(r.to_gateway, "wrong_dlc"));
  EXPECT_EQ(nodes_rejected(r, "wrong DLC"), field(r.to_nodes, "wrong_dlc"));
  expect_no_fault_became_motion(r);
}

// Towards the gateway (the nodes' sockets filter every id but the command's).
TEST(CanFaultProcess, UnknownIdsAreRejected) {
  const RunResult r = run_case({kCorruptDomain, "unknown", {"--faulted", "to-gateway", "--unknown-id-percent", "2"}});
  report(r, "unknown ids 2%");
  EXPECT_GT(field(r.to_gateway, "unknown_id_injected"), 0U);
  expect_injected_frames_rejected(r, "to-gateway", "unknown_id", can::Rejection::kUnknownId);
  EXPECT_EQ(gateway_rejected(r, "unknown id"), field(r.to_gateway, "unknown_id_injected"));
  expect_no_fault_became_motion(r);
}

// --- Order: the rolling counters -----------------------------------------------------------------

TEST(CanFaultProcess, DuplicatesAreRejectedAsRepeatedCounters) {
  const RunResult r = run_case({kOrderDomain, "dup", {"--faulted", "both", "--duplicate-percent", "5"}});
  report(r, "duplicate 5%");
  EXPECT_GT(field(r.to_gateway, "duplicated"), 0U);
  EXPECT_GT(field(r.to_nodes, "duplicated"), 0U);
  expect_injected_frames_rejected(r, "to-gateway", "duplicate", can::Rejection::kRepeatedCounter);
  expect_injected_frames_rejected(r, "to-nodes", "duplicate", can::Rejection::kRepeatedCounter);
  expect_no_fault_became_motion(r);
}

// A frame sent after the next frame of its id: that one is accepted (one skipped), the late one
// is stale.
TEST(CanFaultProcess, ReorderedFramesAreRejectedAsStale) {
  const RunResult r = run_case({kOrderDomain, "reorder", {"--faulted", "both", "--reorder-percent", "5"}});
  report(r, "reorder 5%");
  EXPECT_GT(field(r.to_gateway, "reordered"), 0U);
  EXPECT_GT(field(r.to_nodes, "reordered"), 0U);
  expect_injected_frames_rejected(r, "to-gateway", "reordered", can::Rejection::kStaleCounter);
  expect_injected_frames_rejected(r, "to-nodes", "reordered", can::Rejection::kStaleCounter);
  expect_no_fault_became_motion(r);
}

// A replayed frame of the same id 8 frames back (its CRC valid, its torques once sent by the
// controller): stale, rejected by the gateway and by the nodes every time (the nodes used to
// accept some: a 4-bit command counter that skipped 8 values meanwhile looked new again).
TEST(CanFaultProcess, StaleCountersAreRejected) {
  const RunResult r = run_case({kOrderDomain, "stale", {"--faulted", "both", "--stale-percent", "2"}});
  report(r, "stale 2%");
  EXPECT_GT(field(r.to_gateway, "stale_injected"), 0U);
  EXPECT_GT(field(r.to_nodes, "stale_injected"), 0U);
  expect_injected_frames_rejected(r, "to-gateway", "stale_replay", can::Rejection::kStaleCounter);
  expect_injected_frames_rejected(r, "to-nodes", "stale_replay", can::Rejection::kStaleCounter);
  expect_no_fault_became_motion(r);
}

// Every frame 3 ms late both ways (6 ms more dead time in the loop): order kept, nothing
// rejected, no watchdog trips.
TEST(CanFaultProcess, DelayedFramesKeepTheLoopRunning) {
  const RunResult r = run_case({kOrderDomain, "delay", {"--faulted", "both", "--delay-percent", "100", "--delay-ms", "3"}});
  report(r, "delay 3 ms");
  EXPECT_GT(field(r.to_gateway, "delayed"), 1000U);
  EXPECT_GT(field(r.to_nodes, "delayed"), 1000U);
  // Order is kept: no frame is rejected for the delay; a gap of 8+ frames of a stream (the
  // controller's first answers, a stall) still costs a stale frame or two.
  EXPECT_TRUE(r.injections.empty()) << "a delay changes no frame";
  EXPECT_EQ(field(r.gateway, "frames_rejected"),
            gateway_rejected(r, "stale rolling counter") + gateway_rejected(r, "repeated rolling counter"));
  expect_no_fault_became_motion(r);
}

// --- A silent node ---------------------------------------------------------------------------------

// Node 2's frames stop reaching the gateway for 1 s: it is declared silent once, every command
// frame reaching the nodes from node_timeout on is enable=false with zero torque (all joints),
// the nodes report "disabled"; forwarding resumes when node 2 reports again.
TEST(CanFaultProcess, ASilentNodeDisablesEveryJointUntilItReportsAgain) {
  FaultCase c{kSilentDomain, "silent", {"--faulted", "to-gateway", "--silent-node", "2"}};
  c.fault_duration_s = 1.0;
  const RunResult r = run_case(c);
  report(r, "silent node 2");
  EXPECT_GT(field(r.to_gateway, "silenced"), 900U);
  EXPECT_GE(r.single_node_timeouts[2], 1U) << "node 2 not declared lost\n" << r.gateway_log;
  EXPECT_GE(count_lines(r.gateway_log, "controller commands withheld"), 1U);
  EXPECT_GE(count_lines(r.gateway_log, "controller commands forwarded"), 1U);
  EXPECT_GT(field(r.gateway, "withheld_node_silent"), 500U);

  // Node 2's last feedback before the gap, and its first after, on the gateway's side: the
  // longest gap between two of its frames there.
  const canid_t node2 = can::joint_feedback_id(2);
  std::int64_t last = 0, back = 0, previous = 0;
  for (const RecordedFrame& f : r.gateway_bus) {
    if (f.frame.can_id != node2) continue;
    if (previous != 0 && f.time_ns - previous > back - last) {
      last = previous;
      back = f.time_ns;
    }
    previous = f.time_ns;
  }
  ASSERT_GT(last, 0);
  ASSERT_GT(back, last + 500'000'000) << "no gap in node 2's frames";
  // The gateway's 10 ms node timeout, plus up to 40 ms for the processes to be scheduled on a
  // loaded 2-vCPU machine (measured values are printed).
  constexpr std::int64_t kSafeBy_ns = 50'000'000;
  std::int64_t first_disabled = 0, enabled_late = 0;
  std::size_t disabled = 0, enabled_after = 0, status_checked = 0, status_not_disabled = 0;
  for (const RecordedFrame& f : r.node_bus) {
    can::DecodedFrame d;
    if (can::decode(f.frame, d) != can::Rejection::kNone) continue;
    if (d.type == can::FrameType::kJointTorqueCommand) {
      const auto& cmd = std::get<can::LegTorqueCommand>(d.payload);
      bool enabled = false;
      double torque = 0.0;
      for (std::size_t j = 0; j < can::kJointsPerLeg; ++j) {
        enabled = enabled || cmd.enable[j];
        torque = std::max(torque, std::abs(cmd.torque_Nm[j]));
      }
      if (f.time_ns > last && f.time_ns < back) {
        if (!enabled && torque == 0.0) {
          ++disabled;
          if (first_disabled == 0) first_disabled = f.time_ns;
        }
        if (enabled && f.time_ns > last + kSafeBy_ns) ++enabled_late;
      }
      if (enabled && f.time_ns > back + 100'000'000) ++enabled_after;
    } else if (d.type == can::FrameType::kJointFeedback && f.time_ns > last + kSafeBy_ns + 5'000'000 &&
               f.time_ns < back) {
      // A node applies the newest command each 1 ms tick: disabled one tick after its frame.
      ++status_checked;
      if (std::get<can::JointFeedback>(d.payload).status != can::NodeStatus::kDisabled) ++status_not_disabled;
    }
  }
  std::printf("[silent node 2] first enable=false frame on the nodes' bus %.1f ms after node 2's last "
              "frame reached the gateway; %zu disabled frames during the %.0f ms gap\n",
              (first_disabled - last) * 1e-6, disabled, (back - last) * 1e-6);
  ASSERT_GT(first_disabled, 0);
  EXPECT_LE(first_disabled - last, kSafeBy_ns);
  EXPECT_GE(first_disabled - last, 9'000'000) << "disabled before the node timeout";
  EXPECT_EQ(enabled_late, 0) << "enabled commands while node 2 was silent";
  // The same on the whole commands the nodes got (both legs' frames of a cycle): from the first
  // all-disabled one after node 2's last frame until it reports again, none enabled.
  const SafeStateAtTheNodes safe = safe_state_after(r.node_bus, last, back);
  std::printf("[silent node 2] whole commands at the nodes: first all-disabled %.1f ms after node "
              "2's last frame, then %zu all-disabled, %zu enabled until it reported again\n",
              safe.time_to_safe_ms(), safe.safe_commands, safe.unsafe_after);
  ASSERT_NE(safe.first_safe_ns, 0) << "no all-disabled whole command while node 2 was silent";
  EXPECT_LE(safe.first_safe_ns - last, kSafeBy_ns);
  EXPECT_EQ(safe.unsafe_after, 0U) << "an enabled whole command after the safe state";
  EXPECT_GT(safe.safe_commands, 250U) << "not kept disabled for the 1 s gap";
  EXPECT_GT(status_checked, 1000U);
  EXPECT_EQ(status_not_disabled, 0U) << "nodes not reporting disabled while node 2 was silent";
  EXPECT_GT(enabled_after, 100U) << "forwarding did not resume";
  expect_no_command_the_controller_did_not_send(r);
}

// --- A flood -------------------------------------------------------------------------------------

// 8000 extra frames per second (the rest of a 1 Mbit/s bus) at id 0x000, random payloads, both
// ways: every one reaching the gateway rejected as an unknown id; the nodes' sockets filter them.
TEST(CanFaultProcess, AFloodIsRejectedAndTheLoopKeepsRunning) {
  const RunResult r = run_case({kFloodDomain, "flood", {"--faulted", "both", "--flood-fps", "8000"}});
  report(r, "flood 8000/s");
  EXPECT_GT(field(r.to_gateway, "flood_injected"), 8000U);
  EXPECT_GT(field(r.to_nodes, "flood_injected"), 8000U);
  EXPECT_EQ(gateway_rejected(r, "unknown id"), field(r.to_gateway, "flood_injected"));
  EXPECT_EQ(nodes_rejected(r, "unknown id"), 0U) << "the nodes' sockets filter the flood";
  expect_no_fault_became_motion(r);
}

// --- One id's frames dropped: a foot's plantar source stops
// ----------------------------------------

// The left foot's plantar frame (0x030) stops reaching the gateway for 2 s while every other frame
// goes through: the gateway sends NaN for that foot (it holds no value it did not receive), and
// the real exo-gait, on the gateway's sensor_frame, reads the left leg `unknown` with no load once
// it has had no value for 100 ms (its --plantar-timeout-ms), logs it once and counts it, leaves
// the right leg alone, and classifies the left leg again when its frames come back. The chain
// of gait_phase_classifier.hpp's "stale" rule, end to end over CAN.
TEST(CanFaultProcess, ADroppedPlantarFrameMakesTheFootUnknownDownstreamUntilItComesBack) {
  FaultCase c{kDroppedIdDomain, "dropped_id", {"--faulted", "to-gateway", "--drop-id", "0x030"}};
  c.clean_tail_s = 1.5;
  c.with_gait = true;
  const RunResult r = run_case(c);
  report(r, "drop id 0x030");
  // 100 Hz for 2 s, fewer when the emulated nodes fall behind real time on a loaded machine (as
  // in the silent-node case).
  EXPECT_GE(field(r.to_gateway, "id_dropped"), 120U);
  EXPECT_LE(field(r.to_gateway, "id_dropped"), 201U);
  EXPECT_EQ(field(r.to_gateway, "dropped"), 0U);
  std::size_t left_frames_in_window = 0, right_frames_in_window = 0;
  for (const RecordedFrame& f : r.gateway_bus) {
    if (f.time_ns < r.fault_start_ns + 20'000'000 || f.time_ns > r.fault_end_ns - 20'000'000)
      continue;
    left_frames_in_window += f.frame.can_id == can::plantar_pressure_id(0);
    right_frames_in_window += f.frame.can_id == can::plantar_pressure_id(1);
  }
  EXPECT_EQ(left_frames_in_window, 0U)
      << "a left plantar frame reached the gateway inside the window";
  EXPECT_GT(right_frames_in_window, 100U);

  // The gateway's sensor_frame (a foot's values only in the cycle its frame arrived, NaN between):
  // the longest run of samples without a left value is the window, never a held value meanwhile,
  // while the right foot's values keep coming.
  std::uint64_t last_left = 0, gap_first = 0,
                gap_last = 0;  // the gap: samples without a left value
  for (const msg::SensorFrame& s : r.sensor_frames) {
    if (std::isnan(s.plantar_pressure()[0]) || std::isnan(s.plantar_pressure()[1])) continue;
    if (last_left != 0 && s.sample_index() - last_left > gap_last + 1 - gap_first) {
      gap_first = last_left + 1;
      gap_last = s.sample_index() - 1;
    }
    last_left = s.sample_index();
  }
  std::size_t right_values_in_gap = 0;
  for (const msg::SensorFrame& s : r.sensor_frames) {
    right_values_in_gap += s.sample_index() >= gap_first && s.sample_index() <= gap_last &&
                           std::isfinite(s.plantar_pressure()[2]);
  }
  ASSERT_GT(gap_last, gap_first + 1000) << "no gap in the left foot's values";
  EXPECT_GT(right_values_in_gap, 100U) << "the right foot's values missing too";

  ASSERT_FALSE(r.phases.empty()) << r.gait_log;
  // exo-gait's left leg: unknown from 100 ms after its last value (its --plantar-timeout-ms) to
  // the end of the gap, with no load; the right leg known meanwhile; the left known again after.
  std::uint64_t first_unknown = 0, last_unknown = 0;
  std::size_t unknown = 0, unknown_outside = 0, unknown_loaded = 0, right_unknown_meanwhile = 0,
              known_after = 0;
  // Start-up: the left leg is unknown until exo-gait first classifies it, which takes the
  // classifier's own time from its first input (when that is depends on discovery and load: 70
  // outputs fell within 500 samples of the gap once). Counted from its first known output, which
  // must come before the gap.
  bool left_classified = false;
  std::uint64_t first_classified = 0;
  for (const RunResult::Phase& p : r.phases) {
    const bool left_unknown = p.left == msg::LegPhase::PHASE_UNKNOWN;
    if (!left_classified) {
      if (left_unknown) continue;
      left_classified = true;
      first_classified = p.index;
    }
    if (left_unknown && p.index >= gap_first && p.index <= gap_last) {
      if (first_unknown == 0) first_unknown = p.index;
      last_unknown = p.index;
      ++unknown;
      unknown_loaded += p.left_load > 0.0;
      right_unknown_meanwhile += p.right == msg::LegPhase::PHASE_UNKNOWN;
    } else if (left_unknown) {
      ++unknown_outside;
    } else if (p.index > gap_last) {
      ++known_after;
    }
  }
  std::printf(
      "[drop id 0x030] no left value for samples %llu..%llu; left leg unknown %llu..%llu "
      "(%zu outputs, %zu with a load, %zu outside the gap after its first classification at "
      "%llu), right leg unknown meanwhile %zu, left known after %zu\n",
      static_cast<unsigned long long>(gap_first), static_cast<unsigned long long>(gap_last),
      static_cast<unsigned long long>(first_unknown), static_cast<unsigned long long>(last_unknown),
      unknown, unknown_loaded, unknown_outside, static_cast<unsigned long long>(first_classified),
      right_unknown_meanwhile, known_after);
  ASSERT_TRUE(left_classified) << "exo-gait never classified the left leg\n" << r.gait_log;
  ASSERT_LT(first_classified, gap_first) << "the left leg was first classified inside the gap";
  ASSERT_GT(first_unknown, 0U) << "the left leg never read unknown\n" << r.gait_log;
  // 100 ms after the last value (the gait_phase reader may miss a few outputs at either end).
  EXPECT_GE(first_unknown, gap_first + 99);
  EXPECT_LE(first_unknown, gap_first + 130);
  EXPECT_GE(last_unknown + 30, gap_last);
  EXPECT_EQ(unknown_outside, 0U) << "unknown before the timeout or after the values came back";
  EXPECT_EQ(unknown_loaded, 0U);
  EXPECT_EQ(right_unknown_meanwhile, 0U);
  EXPECT_GT(known_after, 300U) << "the left leg was not classified again";
  EXPECT_NE(r.gait_log.find("left foot: no plantar value for over 100 ms"), std::string::npos)
      << r.gait_log;
  EXPECT_EQ(r.gait_log.find("right foot: no plantar value"), std::string::npos) << r.gait_log;
  EXPECT_NE(r.gait_log.find("plantar_stale_episodes left=1 right=0"), std::string::npos)
      << r.gait_log;
  expect_no_fault_became_motion(r);
}

TEST(CanFaultProcess, BadArgumentsExitTwoWithOneLine) {
  const std::vector<std::vector<std::string>> bad = {
      {"--gateway-bus", "udp://239.0.0.1:47000"},
      {"--nodes-bus", "udp://239.0.0.2:47000", "--gateway-bus", "udp://239.0.0.1:47000",
       "--drop-percent", "101"},
      {"--nodes-bus", "udp://239.0.0.2:47000", "--gateway-bus", "udp://239.0.0.1:47000",
       "--silent-node", "4"},
      {"--nodes-bus", "udp://239.0.0.2:47000", "--gateway-bus", "udp://239.0.0.1:47000",
       "--flood-id", "0x800"},
      {"--nodes-bus", "udp://239.0.0.2:47000", "--gateway-bus", "udp://239.0.0.1:47000",
       "--drop-id", "0x30x"},
      {"--nodes-bus", "udp://239.0.0.2:47000", "--gateway-bus", "udp://239.0.0.1:47000",
       "--drop-id", "0x123"},
      {"--nodes-bus", "udp://239.0.0.2:47000", "--gateway-bus", "udp://239.0.0.2:47000"},
      {"--nodes-bus", "tcp://x", "--gateway-bus", "udp://239.0.0.1:47000"},
      {"--nodes-bus", "udp://239.0.0.2:47000", "--gateway-bus", "udp://239.0.0.1:47000",
       "--delay-percent", "5"},
      {"--nodes-bus", "udp://239.0.0.2:47000", "--gateway-bus", "udp://239.0.0.1:47000",
       "--faulted", "up"},
      {"--bogus"},
  };
  for (const auto& arguments : bad) {
    std::string err;
    EXPECT_EQ(run_to_completion(EXO_CAN_FAULT_EXE, arguments, &err), 2) << arguments.back();
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_NE(err.find("exo-can-fault: "), std::string::npos) << err;
  }
  std::string err;
  EXPECT_EQ(run_to_completion(EXO_CAN_FAULT_EXE, {"--help"}, &err), 0);
}

}  // namespace
}  // namespace exo::fault_test
