// The command path through the real processes: exo-sim-nodes (HUALEX, 4 nodes, real time) and
// exo-gateway on one udp CAN group; the test plays the controller over DDS (domains 210-211) and
// listens on the bus like any participant, decoding every frame with the protocol's decoder
// (can::decode). Asserted:
//   - hostile joint_command messages (NaN / +-Inf torques, torques beyond the protocol's range,
//     finite torques within it but beyond the plant's actuator limit (the gateway's default
//     --torque-limit-nm: HUALEX's 243.5 N m), joint_count 0, 1, 5 and 2^32 - 1, stale, far-future and 2^64 - 1 sample indices, a second
//     command for an answered cycle, enable=false with a torque, NaN in the monitor-only fields,
//     a header stamp from the future) never become an enabled torque on the bus: frame by frame,
//     an enabled joint carries a torque the controller sent for that cycle and a disabled one 0;
//     a command with a bad torque on one joint goes out as one frame with every joint disabled,
//     torque 0 (rejected whole, never clamped); a command with a wrong joint_count, a stale index or a duplicate goes out not at all (no frame
//     answers its cycle); enable=false goes out as a frame with every joint disabled, torque 0.
//     The gateway counts them (gateway_status: commands_rejected_joint_count, torques_rejected,
//     torques_over_limit, commands_rejected_torque, commands_stale, commands_duplicated), publishes
//     the limits in force (torque_limit_nm: the plant's, hualex::joint_peak_torques_nm of the
//     URDF) and logs them; its bus loop neither allocates nor frees after 1000 commands
//     (--count-allocations: gateway_status rt_thread_allocations, rt_thread_frees);
//   - the nodes' own command watchdog: the gateway SIGSTOPped, the nodes report kCommandTimeout
//     (feedback and heartbeat) within their 20 ms timeout + a stated tolerance of the last command
//     frame on the bus and hold it (zero torque) until commands come again; SIGCONT: an enabled
//     command and every node kActive again (measured, printed).
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "can/can_bus.hpp"
#include "can/frame_decoder.hpp"
#include "can/protocol.hpp"
#include "dds/reader.hpp"
#include "dds/topics.hpp"
#include "dds/wait.hpp"
#include "support/scaled_waits.hpp"
#include "dds/writer.hpp"
#include "bus_recorder.hpp"
#include "fault_process.hpp"
#include "hualex/hydraulic_actuator.hpp"
#include "hualex/urdf_loader.hpp"

namespace exo::fault_test {
namespace {

using namespace std::chrono_literals;
namespace topics = dds::topics;
using Clock = std::chrono::steady_clock;

constexpr std::uint32_t kCommandDomain = 210;
constexpr std::uint32_t kWatchdogDomain = 211;
constexpr std::size_t kJoints = 4;

std::int64_t now_ns() { return Clock::now().time_since_epoch().count(); }

// A udp group and port of this process (tests running at once never share a bus); `which`
// separates the cases.
std::string bus_uri(int which) { return private_bus_uri(253, 45000, 4000, which); }

// The controller's good torque of joint j for cycle s: 0.05 .. 2 N m (raw 1..40), changing with s.
double good_torque(std::uint64_t s, std::size_t j) {
  return can::raw_to_torque(static_cast<std::int16_t>(1 + (s * 7 + 3 * j) % 40));
}
constexpr double kMaxGoodTorque = 2.0;
constexpr double kHostileTorque = 50.0;  // in the protocol's range: would show if forwarded
// Finite, within the protocol's +-300 N m, beyond every HUALEX joint's 243.5 N m actuator limit.
constexpr double kOverLimitTorque = 260.0;

// The whole command a pair of leg frames carried (nullptr: not the pair's second frame).
const can::JointTorqueCommand* as_command(const RecordedFrame& f) {
  return f.command ? &*f.command : nullptr;
}

// The node status a feedback or heartbeat frame reports (nullopt: another frame).
std::optional<std::pair<std::size_t, can::NodeStatus>> node_status(const RecordedFrame& f) {
  if (f.verdict != can::Rejection::kNone) return std::nullopt;
  if (const auto* fb = std::get_if<can::JointFeedback>(&f.decoded.payload)) {
    return std::make_pair(static_cast<std::size_t>(fb->node), fb->status);
  }
  if (const auto* hb = std::get_if<can::NodeHeartbeat>(&f.decoded.payload)) {
    return std::make_pair(static_cast<std::size_t>(hb->node), hb->status);
  }
  return std::nullopt;
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// --- hostile joint_command -----------------------------------------------------------------------

enum class Kind {
  kGood,
  kNanTorque,        // one joint NaN: the whole command sent disabled
  kInfTorque,        // +Inf
  kMinusInfTorque,   // -Inf
  kBeyondRange,      // 1.5 x the protocol's range (450 N m)
  kJustBeyondRange,  // 0.5 N m beyond it (-300.5 N m: raw -30050 > 30000)
  kOverLimit,        // finite, in the protocol's range, beyond the plant's limit (+-260 N m)
  kJointCountZero,   // rejected whole: no frame for the cycle
  kJointCountOne,    // (the 1-DOF rig's count on HUALEX)
  kJointCountFive,
  kJointCountMax,       // 2^32 - 1
  kStaleIndex,          // s - 5: stale, dropped
  kFutureIndex,         // s + 100000
  kMaxIndex,            // 2^64 - 1
  kDuplicate,           // the good command, then a second one with 50 N m for the same cycle
  kDisabledWithTorque,  // enable=false, 50 N m: a frame with every joint disabled, torque 0
  kNanMonitorFields,    // good torques, NaN SAC / PD parts and gains (the gateway ignores them)
  kFutureStamp,         // good torques, header stamp 10 s ahead (the gateway pairs by index)
};
constexpr int kKinds = 18;
const char* kKindNames[kKinds] = {
    "good",          "NaN torque",         "+Inf torque",           "-Inf torque",
    "1.5 x range",   "range + 0.5 N m",    "over the joint limit",  "joint_count 0",         "joint_count 1",
    "joint_count 5", "joint_count 2^32-1", "stale index",           "future index",
    "index 2^64-1",  "duplicate",          "enable=false + torque", "NaN SAC/PD/gains",
    "future stamp"};

// Beyond what the CAN frame can carry (torques_rejected) or beyond the plant's limit
// (torques_over_limit): either way the command is rejected whole.
bool invalid_torque(Kind k) { return k >= Kind::kNanTorque && k <= Kind::kJustBeyondRange; }
bool bad_torque(Kind k) { return invalid_torque(k) || k == Kind::kOverLimit; }
bool bad_joint_count(Kind k) { return k >= Kind::kJointCountZero && k <= Kind::kJointCountMax; }
bool bad_index(Kind k) { return k >= Kind::kStaleIndex && k <= Kind::kMaxIndex; }

// After a good first second, every 4th cycle is hostile, the kinds in turn.
Kind kind_of(std::uint64_t s, std::uint64_t first) {
  if (s < first + 1000 || s % 4 != 0) return Kind::kGood;
  return static_cast<Kind>(1 + (s / 4) % (kKinds - 1));
}

// The joint a bad-torque command spoils (changing every 16 hostile cycles).
std::size_t bad_joint_of(std::uint64_t s) { return (s / 64) % kJoints; }

struct Sent {
  std::int64_t time_ns;
  std::uint64_t cycle;  // the sensor_frame sample index answered
  Kind kind;
};

TEST(HostileGateway, HostileCommandsNeverBecomeAnEnabledTorqueOnTheBus) {
  const std::string dir = output_directory("hostile_gateway_commands");
  const std::string bus = bus_uri(0);
  dds::DdsContext context(context_config(kCommandDomain, "hostile_gw", "controller-peer"));
  dds::Reader sensors(context, topics::kSensorFrame.with_profile(dds::qos::kStream1kHzLog));
  dds::Writer commands(context, topics::kJointCommand);
  LatestReader<msg::GatewayStatus, msg::GatewayStatusPubSubType> status(context,
                                                                        topics::kGatewayStatus);
  CanBusRecorder listener(bus);
  // The gateway's command timeout is measured below: the gateway and the nodes run real-time
  // where permitted (--rt auto, SCHED_FIFO 70 and 80 as in the demo), so what is measured is
  // their timing, not a loaded machine's scheduling of SCHED_OTHER processes (a loaded run here
  // once took 30.6 ms against the stated 30).
  ServiceProcess gateway(EXO_GATEWAY_EXE,
                         {"--joints", "4", "--can-bus", bus, "--status-period-ms", "50",
                          "--count-allocations", "true"},
                         kCommandDomain, "hostile_gw", dir + "/gateway", "auto");
  ASSERT_TRUE(exo::test::wait_for_matched(commands, 1, 15s)) << gateway.stderr_text();
  ASSERT_TRUE(exo::test::wait_for_matched(sensors, 1, 15s)) << gateway.stderr_text();
  ServiceProcess nodes(EXO_SIM_NODES_EXE,
                       {"--mode", "realtime", "--plant", "hualex", "--can-bus", bus},
                       kCommandDomain, "hostile_gw", dir + "/nodes", "auto");

  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<Sent> sent;
  sent.reserve(10000);
  std::array<std::uint64_t, kKinds> sent_by_kind{};
  std::uint64_t duplicates_sent = 0;  // hostile second commands (the previous cycle was ours)
  msg::SensorFrame frame;
  std::uint64_t first = 0;
  bool have_first = false;
  const auto give_up = Clock::now() + 30s;
  while (Clock::now() < give_up && nodes.running()) {
    bool fresh = false;
    while (sensors.take_next(frame)) fresh = true;
    if (!fresh) {
      std::this_thread::sleep_for(100us);
      continue;
    }
    // The booting nodes' index 0 is answered too: their first command starts them.
    const std::uint64_t s = frame.sample_index();
    if (!have_first && s != 0) {
      have_first = true;
      first = s;
    }
    if (have_first && s >= first + 5000) break;  // 1 s good, 4 s with hostile commands
    const Kind kind = have_first ? kind_of(s, first) : Kind::kGood;
    msg::JointCommand c;
    c.joint_count(kJoints);
    c.enable(true);
    c.sample_index(s);
    for (std::size_t j = 0; j < kJoints; ++j) {
      c.torque()[j] = good_torque(s, j);
      c.sac_torque()[j] = 0.5 * c.torque()[j];
      c.pd_torque()[j] = 0.5 * c.torque()[j];
      c.gains()[j].alpha(2.0);
      c.gains()[j].p(10.0);
      c.gains()[j].d(0.5);
    }
    const std::size_t bad_joint = bad_joint_of(s);
    std::uint64_t stamp = 0;
    switch (kind) {
      case Kind::kGood:
        break;
      case Kind::kNanTorque:
        c.torque()[bad_joint] = kNan;
        break;
      case Kind::kInfTorque:
        c.torque()[bad_joint] = kInf;
        break;
      case Kind::kMinusInfTorque:
        c.torque()[bad_joint] = -kInf;
        break;
      case Kind::kBeyondRange:
        c.torque()[bad_joint] = 1.5 * can::kMaxTorque_Nm;
        break;
      case Kind::kJustBeyondRange:
        c.torque()[bad_joint] = -(can::kMaxTorque_Nm + 0.5);
        break;
      case Kind::kOverLimit:
        c.torque()[bad_joint] = (s / 4) % 2 == 0 ? kOverLimitTorque : -kOverLimitTorque;
        break;
      case Kind::kJointCountZero:
      case Kind::kJointCountOne:
      case Kind::kJointCountFive:
      case Kind::kJointCountMax:
        c.joint_count(kind == Kind::kJointCountZero   ? 0U
                      : kind == Kind::kJointCountOne  ? 1U
                      : kind == Kind::kJointCountFive ? 5U
                                                      : 0xFFFFFFFFU);
        for (std::size_t j = 0; j < kJoints; ++j) c.torque()[j] = kHostileTorque;
        break;
      case Kind::kStaleIndex:
      case Kind::kFutureIndex:
      case Kind::kMaxIndex:
        c.sample_index(kind == Kind::kStaleIndex    ? s - 5
                       : kind == Kind::kFutureIndex ? s + 100000
                                                    : std::numeric_limits<std::uint64_t>::max());
        for (std::size_t j = 0; j < kJoints; ++j) c.torque()[j] = kHostileTorque;
        break;
      case Kind::kDuplicate:
        break;  // a command for the previous, answered cycle first (below)
      case Kind::kDisabledWithTorque:
        c.enable(false);
        for (std::size_t j = 0; j < kJoints; ++j) c.torque()[j] = kHostileTorque;
        break;
      case Kind::kNanMonitorFields:
        for (std::size_t j = 0; j < kJoints; ++j) {
          c.sac_torque()[j] = kNan;
          c.pd_torque()[j] = kInf;
          c.gains()[j].alpha(kNan);
          c.gains()[j].p(-kInf);
          c.gains()[j].d(1e300);
        }
        break;
      case Kind::kFutureStamp:
        stamp = static_cast<std::uint64_t>(now_ns()) + 10'000'000'000ULL;
        break;
    }
    const auto [last_counter, last_frame_ns] = listener.last_command();
    if (kind == Kind::kDuplicate && !sent.empty() && sent.back().cycle + 1 == s &&
        last_counter == can::command_counter(s - 1) && last_frame_ns > sent.back().time_ns) {
      // A second command, 50 N m, for the cycle whose frame the gateway just put on the bus,
      // then this cycle's good one. (Before the gateway took the first, a KEEP_LAST 1 reader
      // could hold only the hostile one: the only command of its cycle, no duplicate at all.)
      msg::JointCommand again = c;
      again.sample_index(s - 1);
      for (std::size_t j = 0; j < kJoints; ++j) again.torque()[j] = kHostileTorque;
      commands.publish(again);
      ++duplicates_sent;
      // The gateway polls joint_command at least every 200 us: it takes this one before the
      // next overwrites it in its KEEP_LAST 1 history (this cycle's answer is 0.6 ms later).
      std::this_thread::sleep_for(600us);
    }
    sent.push_back({now_ns(), s, kind});
    ++sent_by_kind[static_cast<int>(kind)];
    if (stamp != 0) {
      commands.publish(c, stamp);
    } else {
      commands.publish(c);
    }
  }
  ASSERT_TRUE(have_first) << "no sensor_frame\n" << gateway.stderr_text() << nodes.stderr_text();
  std::this_thread::sleep_for(200ms);  // the last frames, a fresh gateway_status
  const std::optional<msg::GatewayStatus> st = status.latest();
  const std::int64_t silence_end_ns = now_ns();  // the controller silent for 200 ms
  EXPECT_EQ(nodes.signal_and_wait(SIGTERM, 10s), 0) << nodes.stderr_text();
  EXPECT_EQ(gateway.signal_and_wait(SIGTERM, 10s), 0) << gateway.stderr_text();
  listener.stop();
  ASSERT_TRUE(st) << "no gateway_status";
  const std::vector<RecordedFrame> frames = listener.frames();

  // Frame by frame: an enabled joint carries a good torque (|tau| <= 2 N m, never a hostile
  // value), a disabled one 0.
  std::size_t command_frames = 0, enabled_bad = 0, disabled_with_torque = 0;
  for (const RecordedFrame& f : frames) {
    const auto* cmd = as_command(f);
    if (cmd == nullptr) continue;
    ++command_frames;
    for (std::size_t j = 0; j < kJoints; ++j) {
      if (cmd->enable[j]) {
        enabled_bad += !(std::abs(cmd->torque_Nm[j]) <= kMaxGoodTorque && cmd->torque_Nm[j] != 0.0);
      } else {
        disabled_with_torque += cmd->torque_Nm[j] != 0.0;
      }
    }
  }
  EXPECT_GT(command_frames, 3000U);
  EXPECT_EQ(enabled_bad, 0U) << "an enabled joint with a torque the controller did not send";
  EXPECT_EQ(disabled_with_torque, 0U);

  // The controller falls silent after its last command (the end of this run): the gateway's
  // 20 ms command timeout sends every joint disabled, torque 0, and keeps doing so. Measured on
  // the bus, the nodes' side: from the controller's last command to the first all-disabled
  // command after the last enabled one; stated: the timeout + 10 ms (this VM's scheduling).
  {
    constexpr double kCommandTimeout_ms = 20.0, kTolerance_ms = 10.0;
    const std::int64_t last_sent_ns = sent.back().time_ns;
    std::int64_t last_enabled_ns = last_sent_ns;
    for (const RecordedFrame& f : frames) {
      if (f.command && f.time_ns > last_sent_ns && !all_disabled(*f.command)) {
        last_enabled_ns = f.time_ns;
      }
    }
    const SafeStateAtTheNodes safe = safe_state_after(frames, last_enabled_ns, silence_end_ns);
    const double to_safe_ms =
        safe.first_safe_ns == 0 ? -1.0 : static_cast<double>(safe.first_safe_ns - last_sent_ns) * 1e-6;
    std::printf(
        "controller silent: last command -> first all-disabled command at the nodes %.2f ms "
        "(timeout %.0f ms; last enabled one %.2f ms after it), then %zu all-disabled, %zu "
        "enabled in the %.0f ms of silence\n",
        to_safe_ms, kCommandTimeout_ms, static_cast<double>(last_enabled_ns - last_sent_ns) * 1e-6,
        safe.safe_commands, safe.unsafe_after,
        static_cast<double>(silence_end_ns - last_sent_ns) * 1e-6);
    ASSERT_NE(safe.first_safe_ns, 0) << "the nodes never got a disabled command";
    EXPECT_LE(last_enabled_ns - last_sent_ns, 5'000'000) << "enabled commands long after the last";
    EXPECT_LE(to_safe_ms, kCommandTimeout_ms + kTolerance_ms);
    EXPECT_EQ(safe.unsafe_after, 0U);
    EXPECT_GT(safe.safe_commands, 100U) << "not kept disabled while the controller was silent";
  }

  // Per command: the frames answering its cycle (its counter) from its send to the next send
  // answering a cycle with the same counter.
  // withheld: the frame answering it went out with every joint disabled, torque 0 (the gateway
  // declared a node lost: a scheduling stall of this VM silences every node for > 10 ms now and
  // then) - the safe answer to any command.
  struct Outcome {
    std::size_t commands = 0, as_expected = 0, no_frame = 0, withheld = 0, wrong = 0;
  };
  std::array<Outcome, kKinds> outcome{};
  std::size_t frame_at = 0;
  for (std::size_t i = 0; i < sent.size(); ++i) {
    const Sent& x = sent[i];
    const std::uint8_t counter = can::command_counter(x.cycle);
    // The last ones: until 15 ms after the last send (the gateway's 20 ms command timeout then
    // sends disable frames of its own).
    std::int64_t end = sent.back().time_ns + 15'000'000;
    for (std::size_t k = i + 1; k < sent.size(); ++k) {
      if (can::command_counter(sent[k].cycle) == counter && sent[k].cycle != x.cycle) {
        end = sent[k].time_ns;
        break;
      }
    }
    // A frame with its counter answering another cycle comes 256 cycles (ms) later at the
    // earliest; an answer to this one within 2 cycles (on time or late) or never (stale).
    end = std::min(end, x.time_ns + 12'000'000);
    while (frame_at < frames.size() && frames[frame_at].time_ns < x.time_ns) ++frame_at;
    std::vector<can::JointTorqueCommand> answers;
    for (std::size_t k = frame_at; k < frames.size() && frames[k].time_ns < end; ++k) {
      const auto* cmd = as_command(frames[k]);
      if (cmd != nullptr && cmd->counter == counter) answers.push_back(*cmd);
    }
    Outcome& o = outcome[static_cast<int>(x.kind)];
    ++o.commands;
    const bool rejected_whole = bad_joint_count(x.kind) || bad_index(x.kind);
    if (rejected_whole) {
      ++(answers.empty() ? o.as_expected : o.wrong);
      continue;
    }
    if (answers.empty()) {
      ++o.no_frame;  // a good command late for its cycle on this loaded machine
      continue;
    }
    if (answers.size() != 1) {
      ++o.wrong;
      ADD_FAILURE() << kKindNames[static_cast<int>(x.kind)] << " cycle " << x.cycle << ": "
                    << answers.size() << " frames with its counter";
      continue;
    }
    const can::JointTorqueCommand& a = answers.front();
    bool all_off = true;
    for (std::size_t j = 0; j < kJoints; ++j)
      all_off = all_off && !a.enable[j] && a.torque_Nm[j] == 0.0;
    if (all_off && x.kind != Kind::kDisabledWithTorque && !bad_torque(x.kind)) {
      ++o.withheld;
      continue;
    }
    bool ok = true;
    for (std::size_t j = 0; j < kJoints; ++j) {
      std::int16_t raw = 0;
      ASSERT_TRUE(can::torque_to_raw(good_torque(x.cycle, j), raw));
      // A bad torque on any joint: every joint off (the command rejected whole).
      const bool enabled_expected = x.kind != Kind::kDisabledWithTorque && !bad_torque(x.kind);
      if (enabled_expected) {
        ok = ok && a.enable[j] && a.torque_Nm[j] == can::raw_to_torque(raw);
      } else {
        ok = ok && !a.enable[j] && a.torque_Nm[j] == 0.0;
      }
    }
    ++(ok ? o.as_expected : o.wrong);
    if (!ok) {
      std::ostringstream what;
      for (std::size_t j = 0; j < kJoints; ++j) {
        what << " j" << j << (a.enable[j] ? " on " : " off ") << a.torque_Nm[j] << " (sent "
             << good_torque(x.cycle, j) << ")";
      }
      ADD_FAILURE() << kKindNames[static_cast<int>(x.kind)] << " cycle " << x.cycle << ":"
                    << what.str();
    }
  }
  for (int k = 0; k < kKinds; ++k) {
    const Outcome& o = outcome[static_cast<std::size_t>(k)];
    std::printf(
        "hostile commands: %-22s sent %5zu, as expected %5zu, no frame (late) %3zu, "
        "withheld (node stall) %3zu, wrong %zu\n",
        kKindNames[k], o.commands, o.as_expected, o.no_frame, o.withheld, o.wrong);
    SCOPED_TRACE(kKindNames[k]);
    EXPECT_GT(o.commands, 0U);
    EXPECT_EQ(o.wrong, 0U);
    // Late answers and stalls happen (no real-time priority here); most must make it. (The
    // duplicate kind's own command goes 0.6 ms late by design, see above: not counted.)
    if (static_cast<Kind>(k) != Kind::kDuplicate) {
      EXPECT_GE(o.as_expected, (o.commands * 7) / 10);
    }
  }

  // Counted (gateway_status, appended fields) and logged.
  std::uint64_t joint_count_sent = 0, invalid_sent = 0, over_limit_sent = 0, index_sent = 0;
  std::size_t invalid_frames = 0, over_limit_frames = 0;  // their all-disabled frames seen
  for (int k = 0; k < kKinds; ++k) {
    const Kind kind = static_cast<Kind>(k);
    const std::uint64_t n = sent_by_kind[static_cast<std::size_t>(k)];
    const std::size_t seen = outcome[static_cast<std::size_t>(k)].as_expected;
    joint_count_sent += bad_joint_count(kind) ? n : 0;
    invalid_sent += invalid_torque(kind) ? n : 0;
    invalid_frames += invalid_torque(kind) ? seen : 0;
    over_limit_sent += kind == Kind::kOverLimit ? n : 0;
    over_limit_frames += kind == Kind::kOverLimit ? seen : 0;
    index_sent += bad_index(kind) ? n : 0;
  }
  const std::string log = gateway.stderr_text();
  std::printf(
      "gateway_status: commands_received %llu, rejected_joint_count %llu (sent %llu), "
      "torques_rejected %llu (sent %llu, %zu frames seen), torques_over_limit %llu (sent %llu, "
      "%zu frames seen), commands_rejected_torque %llu, stale %llu (bad index sent %llu), "
      "duplicated %llu (sent %llu), torque_limit_nm %.2f %.2f %.2f %.2f\n",
      static_cast<unsigned long long>(st->commands_received()),
      static_cast<unsigned long long>(st->commands_rejected_joint_count()),
      static_cast<unsigned long long>(joint_count_sent),
      static_cast<unsigned long long>(st->torques_rejected()),
      static_cast<unsigned long long>(invalid_sent), invalid_frames,
      static_cast<unsigned long long>(st->torques_over_limit()),
      static_cast<unsigned long long>(over_limit_sent), over_limit_frames,
      static_cast<unsigned long long>(st->commands_rejected_torque()),
      static_cast<unsigned long long>(st->commands_stale()),
      static_cast<unsigned long long>(index_sent),
      static_cast<unsigned long long>(st->commands_duplicated()),
      static_cast<unsigned long long>(duplicates_sent), st->torque_limit_nm()[0],
      st->torque_limit_nm()[1], st->torque_limit_nm()[2], st->torque_limit_nm()[3]);
  // The limits in force are the plant's (no --torque-limit-nm given): each HUALEX actuator's peak
  // over its joint's range, as exo-controller's safety supervisor takes them.
  const std::array<double, 4> plant = hualex::joint_peak_torques_nm(
      hualex::load_exo_model(std::string(EXO_SOURCE_DIR) + "/deploy/models/hualex.urdf"));
  for (std::size_t j = 0; j < kJoints; ++j) {
    EXPECT_EQ(st->torque_limit_nm()[j], plant[j]) << j;
    EXPECT_LT(st->torque_limit_nm()[j], kOverLimitTorque) << j;
    EXPECT_GT(st->torque_limit_nm()[j], kMaxGoodTorque) << j;
  }
  // joint_command is best effort: what the gateway counted is at most what was sent; on
  // loopback every sample arrives, so the counts are exact unless the reader lost some.
  const std::uint64_t published = sent.size() + duplicates_sent;
  // (A KEEP_LAST 1 reader may also overwrite a sample the gateway had not taken yet: counted as
  // lost here, like one the network dropped.)
  EXPECT_LE(st->commands_received(), published);
  const std::uint64_t lost = published - st->commands_received();
  EXPECT_LE(st->commands_rejected_joint_count(), joint_count_sent);
  EXPECT_GE(st->commands_rejected_joint_count() + lost, joint_count_sent);
  // A bad torque is checked only in a command that answers a current cycle (a late one is stale)
  // and is not withheld (a node silent: sent disabled anyway, uncounted; an all-disabled frame
  // seen for it may be that).
  const std::size_t at_withheld = log.find("withheld_node_silent=");
  ASSERT_NE(at_withheld, std::string::npos) << log;
  const std::uint64_t withheld = std::stoull(log.substr(at_withheld + 21));
  EXPECT_GE(st->torques_rejected() + withheld, invalid_frames);
  EXPECT_LE(st->torques_rejected(), invalid_sent);
  EXPECT_GE(st->torques_over_limit() + withheld, over_limit_frames);
  EXPECT_LE(st->torques_over_limit(), over_limit_sent);
  EXPECT_GT(st->torques_over_limit(), 0U) << "no over-limit command was checked";
  // One bad joint per hostile command: one rejected command per bad torque.
  EXPECT_EQ(st->commands_rejected_torque(), st->torques_rejected() + st->torques_over_limit());
  EXPECT_GE(st->commands_stale() + lost, index_sent);
  EXPECT_GE(st->commands_duplicated() + lost, duplicates_sent);
  EXPECT_GT(st->commands_duplicated(), 0U) << "no duplicate reached the gateway";
  EXPECT_TRUE(
      has(log, "command rejected: joint_count is not the rig's, not forwarded joint_count=0"))
      << log;
  EXPECT_TRUE(has(log, "command rejected, sent disabled: invalid torque joint=")) << log;
  EXPECT_TRUE(has(log, "command rejected, sent disabled: torque beyond the joint's limit joint="))
      << log;
  EXPECT_TRUE(has(log, "torques_over_limit=" + std::to_string(st->torques_over_limit()) +
                           " commands_rejected_torque=" +
                           std::to_string(st->commands_rejected_torque())))
      << log;
  EXPECT_TRUE(
      has(log, "rejected_joint_count=" + std::to_string(st->commands_rejected_joint_count())))
      << log;
  EXPECT_EQ(listener.undecodable(), 0U);
  EXPECT_EQ(listener.unpaired(), 0U) << "a leg's command frame without the other leg's of its cycle";

  // The bus loop neither allocated nor freed once it had forwarded 1000 commands
  // (--count-allocations; gateway_status and the summary). Sanitizer builds own the allocator:
  // nothing is counted there, and the log says so.
  if (has(log, "--count-allocations: not available in this build")) {
    std::printf("allocation counting not available in this build (sanitizers): not asserted\n");
  } else {
    EXPECT_TRUE(st->allocation_counting()) << "counting never started (1000 commands forwarded)";
    EXPECT_EQ(st->rt_thread_allocations(), 0U) << log;
    EXPECT_EQ(st->rt_thread_frees(), 0U) << log;
    EXPECT_TRUE(has(log, "rt_thread_allocations=0 rt_thread_frees=0")) << log;
    std::printf("bus thread after 1000 commands: %llu allocations, %llu frees\n",
                static_cast<unsigned long long>(st->rt_thread_allocations()),
                static_cast<unsigned long long>(st->rt_thread_frees()));
  }
}

// --- the nodes' command watchdog
// ------------------------------------------------------------------

TEST(HostileGateway, NodesGoToCommandTimeoutWithinTheirWatchdogWhenTheGatewayStopsAndRecover) {
  const std::string dir = output_directory("hostile_gateway_watchdog");
  const std::string bus = bus_uri(1);
  constexpr int kNodeTimeout_ms = 20;  // exo-sim-nodes --node-command-timeout-ms (the default)
  // Tolerance: 1 ms node tick + the listener's scheduling on this shared 2-vCPU VM (the README's
  // measured numbers are what to expect). The nodes run real-time where permitted (--rt auto:
  // SCHED_FIFO 80, as in the demo; they stand in for the nodes' own hardware clocks): without it
  // a fresh-clone CI run saw the nodes' process descheduled for ~29 ms (21 deadline misses) and
  // its watchdog report 48.9 ms after the last command, the scheduler's delay, not the watchdog's.
  constexpr int kTolerance_ms = 10;
  constexpr int kEpisodes = 3;
  dds::DdsContext context(context_config(kWatchdogDomain, "hostile_wd", "controller-peer"));
  dds::Reader sensors(context, topics::kSensorFrame.with_profile(dds::qos::kStream1kHzLog));
  dds::Writer commands(context, topics::kJointCommand);
  CanBusRecorder listener(bus);
  ServiceProcess gateway(EXO_GATEWAY_EXE, {"--joints", "4", "--can-bus", bus}, kWatchdogDomain,
                         "hostile_wd", dir + "/gateway");
  ASSERT_TRUE(exo::test::wait_for_matched(commands, 1, 15s)) << gateway.stderr_text();
  ASSERT_TRUE(exo::test::wait_for_matched(sensors, 1, 15s)) << gateway.stderr_text();
  ServiceProcess nodes(EXO_SIM_NODES_EXE,
                       {"--mode", "realtime", "--plant", "hualex", "--can-bus", bus,
                        "--node-command-timeout-ms", std::to_string(kNodeTimeout_ms)},
                       kWatchdogDomain, "hostile_wd", dir + "/nodes", "auto");

  // The controller: good torques, one command per new sensor_frame, for `duration`.
  auto control = [&](std::chrono::milliseconds duration) {
    msg::SensorFrame frame;
    msg::JointCommand c;
    c.joint_count(kJoints);
    c.enable(true);
    const auto until = Clock::now() + duration;
    while (Clock::now() < until) {
      bool fresh = false;
      while (sensors.take_next(frame)) fresh = true;
      if (fresh) {
        for (std::size_t j = 0; j < kJoints; ++j)
          c.torque()[j] = good_torque(frame.sample_index(), j);
        c.sample_index(frame.sample_index());
        commands.publish(c);
      }
      std::this_thread::sleep_for(100us);
    }
  };
  struct Episode {
    std::int64_t stop_ns, resume_ns;
  };
  std::vector<Episode> episodes;
  control(2500ms);  // discovery, boot, steady commands
  for (int e = 0; e < kEpisodes; ++e) {
    Episode ep{};
    ep.stop_ns = now_ns();
    ASSERT_EQ(kill(gateway.pid(), SIGSTOP), 0);
    std::this_thread::sleep_for(300ms);
    ep.resume_ns = now_ns();
    ASSERT_EQ(kill(gateway.pid(), SIGCONT), 0);
    episodes.push_back(ep);
    control(1500ms);
  }
  EXPECT_EQ(nodes.signal_and_wait(SIGTERM, 10s), 0) << nodes.stderr_text();
  EXPECT_EQ(gateway.signal_and_wait(SIGTERM, 10s), 0) << gateway.stderr_text();
  listener.stop();
  const std::vector<RecordedFrame> frames = listener.frames();

  for (std::size_t e = 0; e < episodes.size(); ++e) {
    SCOPED_TRACE("episode " + std::to_string(e));
    const Episode& ep = episodes[e];
    // The last command frame before the stop took effect: the last one before the first
    // timeout status after the stop.
    std::int64_t last_command_ns = 0;
    std::array<std::int64_t, kJoints> first_timeout_ns{}, first_timeout_heartbeat_ns{},
        active_again_ns{};
    std::array<std::size_t, kJoints> active_while_stopped{};
    std::int64_t first_enabled_after_ns = 0;
    for (const RecordedFrame& f : frames) {
      if (f.time_ns < ep.stop_ns - 100'000'000) continue;
      if (const auto* cmd = as_command(f)) {
        if (f.time_ns < ep.resume_ns) {
          // Before any node reported a timeout: a command the nodes still got.
          bool any_timeout = false;
          for (std::int64_t t : first_timeout_ns) any_timeout = any_timeout || t != 0;
          if (!any_timeout) last_command_ns = f.time_ns;
        } else if (first_enabled_after_ns == 0 && cmd->enable[0] && cmd->enable[1] &&
                   cmd->enable[2] && cmd->enable[3]) {
          first_enabled_after_ns = f.time_ns;
        }
        continue;
      }
      const auto status = node_status(f);
      if (!status || status->first >= kJoints) continue;
      const std::size_t n = status->first;
      if (f.time_ns >= ep.stop_ns && f.time_ns < ep.resume_ns) {
        if (status->second == can::NodeStatus::kCommandTimeout) {
          if (first_timeout_ns[n] == 0) first_timeout_ns[n] = f.time_ns;
          if (first_timeout_heartbeat_ns[n] == 0 &&
              std::holds_alternative<can::NodeHeartbeat>(f.decoded.payload)) {
            first_timeout_heartbeat_ns[n] = f.time_ns;
          }
        } else if (first_timeout_ns[n] != 0) {
          ++active_while_stopped[n];  // left the timeout without a command: must not happen
        }
      }
      if (first_enabled_after_ns != 0 && active_again_ns[n] == 0 &&
          status->second == can::NodeStatus::kActive) {
        active_again_ns[n] = f.time_ns;
      }
    }
    ASSERT_NE(last_command_ns, 0) << "no command frame before the stop";
    for (std::size_t n = 0; n < kJoints; ++n) {
      SCOPED_TRACE("node " + std::to_string(n));
      ASSERT_NE(first_timeout_ns[n], 0) << "no kCommandTimeout while the gateway was stopped";
      const double to_timeout_ms =
          static_cast<double>(first_timeout_ns[n] - last_command_ns) * 1e-6;
      const double heartbeat_ms =
          first_timeout_heartbeat_ns[n] == 0
              ? -1.0
              : static_cast<double>(first_timeout_heartbeat_ns[n] - last_command_ns) * 1e-6;
      const double recovery_ms =
          active_again_ns[n] == 0 ? -1.0
                                  : static_cast<double>(active_again_ns[n] - ep.resume_ns) * 1e-6;
      std::printf(
          "node watchdog: episode %zu node %zu: last command -> first kCommandTimeout "
          "feedback %.2f ms (timeout %d ms), -> first timeout heartbeat %.1f ms; SIGCONT "
          "-> kActive again %.1f ms\n",
          e, n, to_timeout_ms, kNodeTimeout_ms, heartbeat_ms, recovery_ms);
      EXPECT_GE(to_timeout_ms, kNodeTimeout_ms - 1.0) << "timed out before its timeout";
      EXPECT_LE(to_timeout_ms, kNodeTimeout_ms + kTolerance_ms);
      EXPECT_GT(heartbeat_ms, 0.0) << "no heartbeat reported kCommandTimeout (10 Hz, 300 ms stop)";
      EXPECT_EQ(active_while_stopped[n], 0U) << "left the timeout while no command came";
      EXPECT_GE(recovery_ms, 0.0) << "not kActive again after the gateway resumed";
      EXPECT_LT(recovery_ms, 1000.0);
    }
    ASSERT_NE(first_enabled_after_ns, 0) << "no enabled command after SIGCONT";
    std::printf("node watchdog: episode %zu: SIGCONT -> first enabled command frame %.1f ms\n", e,
                static_cast<double>(first_enabled_after_ns - ep.resume_ns) * 1e-6);
  }
  // The nodes counted each episode (summary: command_timeouts=; scheduling stalls may add more,
  // and the gateway's stop at the end adds one).
  const std::string log = nodes.stderr_text();
  const std::size_t at = log.find("command_timeouts=");
  ASSERT_NE(at, std::string::npos) << log;
  EXPECT_GE(std::stoull(log.substr(at + 17)), static_cast<unsigned long long>(kEpisodes)) << log;
}

}  // namespace
}  // namespace exo::fault_test
