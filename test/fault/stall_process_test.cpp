// Machine stalls in a HUALEX real-time chain of real processes (exo-sim-nodes, exo-gateway,
// exo-estimator, exo-gait, exo-controller with fixed gains on one udp CAN group, DDS domain 214):
// the gateway and the estimator are SIGSTOPped for 40 ms, five times each, while the simulated
// pilot walks (40 ms: the gap the estimator then sees, ~32-40 samples, is one it predicts
// through; longer ones restart its filters). A stall must not latch a safety fault when the pilot's
// motion is normal: after each one the controller commands again (enabled) within a bound well
// below the fault's 500 ms clear time, never reports safety mode fault, and the simulated exo never
// moves faster than the fault limit (sim_truth). Before the estimator's fix
// (joint_state_estimator.hpp, "Missed readings", "No lock-out") the reading after the gap such a
// stall leaves (the gateway's burst overflows its 8-sample queue; a stopped estimator keeps only
// the newest frame) was an acceleration spike of thousands of rad/s^2, and where the extrapolation
// through the gap was 0.2 rad off, that joint's filter rejected every later reading and its
// velocity estimate ramped into the fault limit: latched for the rest of the run. That happened
// after some stalls only (test_cluster_cores reproduces it deterministically); this test is the
// check through the real processes and transports.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "dds/topics.hpp"
#include "dds/writer.hpp"
#include "estimation/absolute_encoder.hpp"
#include "fault_process.hpp"

namespace exo::fault_test {
namespace {

using namespace std::chrono_literals;
namespace topics = dds::topics;
using Clock = std::chrono::steady_clock;

constexpr std::uint32_t kDomain = 214;
constexpr double kVelocityFaultLimit = 1.5 * 15.0;  // controller.yaml: 1.5 x velocity_limit_rad_s

// A udp group and port of this process (no other test shares the bus).
std::string bus_uri() { return private_bus_uri(252, 41000, 4000); }

struct CommandRecord {
  std::uint64_t sample_index = 0;
  bool enable = false;
  Clock::time_point received;
};
CommandRecord to_command_record(const msg::JointCommand& c) {
  CommandRecord r;
  r.sample_index = c.sample_index();
  r.enable = c.enable();
  return r;
}

struct StatusRecord {
  msg::SafetyMode mode = msg::SAFETY_PASSIVE;
  std::string reason;
  Clock::time_point received;
};
StatusRecord to_status_record(const msg::ControllerStatus& s) {
  StatusRecord r;
  r.mode = s.safety_mode();
  r.reason = s.safety_reason();
  return r;
}

struct TruthRecord {
  double fastest_exo_joint = 0.0;  // rad/s, over the four joints
  Clock::time_point received;
};
TruthRecord to_truth_record(const msg::SimTruth& t) {
  TruthRecord r;
  for (std::size_t j = 0; j < 4; ++j)
    r.fastest_exo_joint = std::max(r.fastest_exo_joint, std::abs(t.exo_velocity()[j]));
  return r;
}

struct Episode {
  const char* stopped = "";
  Clock::time_point stop, resume;
};

TEST(StallProcess, GatewayAndEstimatorStallsLatchNoFaultAndCommandsContinue) {
  const std::string dir = output_directory("stall");
  const std::string bus = bus_uri();
  dds::DdsContext context(context_config(kDomain, "stall", "stall-observer"));
  RecordingReader<msg::JointCommand, msg::JointCommandPubSubType, CommandRecord> commands(
      context, topics::kJointCommand.with_profile(dds::qos::kStream1kHzLog), &to_command_record);
  RecordingReader<msg::ControllerStatus, msg::ControllerStatusPubSubType, StatusRecord> statuses(
      context, topics::kControllerStatus, &to_status_record);
  RecordingReader<msg::SimTruth, msg::SimTruthPubSubType, TruthRecord> truths(
      context, topics::kSimTruth.with_profile(dds::qos::kStream1kHzLog), &to_truth_record);

  // A corner of the learner's box the learning runs visited while its P bound was 200 (README,
  // "HUALEX learning on the cluster": alpha 1 <-> 8, P 0 <-> 200, D 0 <-> 8; now P <= 100, so
  // stiffer than it can choose), fixed: no learner in this chain.
  ServiceProcess controller(EXO_CONTROLLER_EXE,
                            {"--plant", "hualex", "--mode", "realtime", "--learning", "false",
                             "--alpha", "8", "--p", "200", "--d", "8", "--status-period-ms", "50"},
                            kDomain, "stall", dir + "/controller");
  ServiceProcess estimator(EXO_ESTIMATOR_EXE, {"--joints", "4"}, kDomain, "stall",
                           dir + "/estimator");
  ServiceProcess gait(EXO_GAIT_EXE, {"--joints", "4"}, kDomain, "stall", dir + "/gait");
  ServiceProcess gateway(EXO_GATEWAY_EXE, {"--joints", "4", "--can-bus", bus}, kDomain, "stall",
                         dir + "/gateway");
  ASSERT_TRUE(commands.matched(15s)) << controller.stderr_text();
  ASSERT_TRUE(statuses.matched(15s)) << controller.stderr_text();
  std::this_thread::sleep_for(2s);  // discovery settles before the plant moves (as exo-demo)
  ServiceProcess nodes(EXO_SIM_NODES_EXE,
                       {"--mode", "realtime", "--plant", "hualex", "--can-bus", bus, "--seed", "1"},
                       kDomain, "stall", dir + "/nodes");
  ASSERT_TRUE(truths.matched(15s)) << nodes.stderr_text();

  // Walking and commanded: an enabled command for a moving sample, then 3 s (the classifier's
  // stride period, the DMP prediction).
  ASSERT_TRUE(commands.wait_for(
      Clock::time_point{}, [](const CommandRecord& c) { return c.enable && c.sample_index > 0; },
      20s))
      << controller.stderr_text() << gateway.stderr_text();
  std::this_thread::sleep_for(3s);
  const Clock::time_point stalls_begin = Clock::now();

  std::vector<Episode> episodes;
  for (int e = 0; e < 10; ++e) {
    ServiceProcess& victim = e % 2 == 0 ? gateway : estimator;
    Episode ep;
    ep.stopped = e % 2 == 0 ? "exo-gateway" : "exo-estimator";
    ep.stop = Clock::now();
    ASSERT_EQ(kill(victim.pid(), SIGSTOP), 0);
    std::this_thread::sleep_for(40ms);
    ep.resume = Clock::now();
    ASSERT_EQ(kill(victim.pid(), SIGCONT), 0);
    episodes.push_back(ep);
    std::this_thread::sleep_for(1200ms);
  }
  const Clock::time_point stalls_end = Clock::now();

  EXPECT_EQ(nodes.signal_and_wait(SIGTERM, 10s), 0) << nodes.stderr_text();
  EXPECT_EQ(controller.signal_and_wait(SIGTERM, 10s), 0) << controller.stderr_text();
  EXPECT_EQ(gateway.signal_and_wait(SIGTERM, 10s), 0) << gateway.stderr_text();
  EXPECT_EQ(estimator.signal_and_wait(SIGTERM, 10s), 0) << estimator.stderr_text();
  EXPECT_EQ(gait.signal_and_wait(SIGTERM, 10s), 0) << gait.stderr_text();

  const auto all_commands = commands.copy();
  const auto all_statuses = statuses.copy();
  const auto all_truths = truths.copy();

  // No fault reported while the stalls happened and after them.
  for (const auto& s : all_statuses) {
    if (s.received < stalls_begin) continue;
    EXPECT_NE(s.mode, msg::SAFETY_FAULT) << "safety fault: " << s.reason;
  }
  // The pilot's motion stayed normal: the exo (the plant's truth) never reached the fault limit.
  double fastest = 0.0;
  for (const auto& t : all_truths) {
    if (t.received >= stalls_begin) fastest = std::max(fastest, t.fastest_exo_joint);
  }
  std::printf("fastest exo joint from the first stall on: %.2f rad/s\n", fastest);
  EXPECT_LT(fastest, kVelocityFaultLimit);

  // Commands continue after each stall: an enabled one within 400 ms of SIGCONT (a latched fault
  // disables them for at least fault_clear_ms = 500 ms).
  for (const Episode& ep : episodes) {
    SCOPED_TRACE(std::string(ep.stopped) + " stalled");
    const auto enabled_again =
        std::find_if(all_commands.begin(), all_commands.end(),
                     [&](const CommandRecord& c) { return c.received >= ep.resume && c.enable; });
    ASSERT_NE(enabled_again, all_commands.end()) << "no enabled command after SIGCONT";
    const double ms =
        std::chrono::duration<double, std::milli>(enabled_again->received - ep.resume).count();
    std::size_t disabled = 0;
    for (const auto& c : all_commands) {
      if (c.received >= ep.stop && c.received < ep.resume + 1s && !c.enable) ++disabled;
    }
    std::printf(
        "%s stalled 40 ms: first enabled command %.1f ms after SIGCONT, %zu disabled "
        "commands in the stall + 1 s\n",
        ep.stopped, ms, disabled);
    EXPECT_LT(ms, 400.0);
  }
  // Over the whole stall phase most commands were enabled (ten 40 ms stalls in ~12.4 s).
  std::size_t total = 0, disabled = 0;
  for (const auto& c : all_commands) {
    if (c.received < stalls_begin || c.received >= stalls_end) continue;
    ++total;
    if (!c.enable) ++disabled;
  }
  ASSERT_GT(total, 0U);
  std::printf("stall phase: %zu commands, %zu disabled (%.1f %%)\n", total, disabled,
              100.0 * static_cast<double>(disabled) / static_cast<double>(total));
  EXPECT_LT(static_cast<double>(disabled), 0.1 * static_cast<double>(total));
}

// The same fault, deterministic, through the real exo-estimator, exo-gait and exo-controller: the
// test plays the gateway and publishes sensor_frame at 1 kHz with a constructed motion and three
// 40-sample gaps (what the gateway publishes after a stall). Before each gap the left knee
// accelerates from rest at 300 rad/s^2 for 40 ms (to 12 rad/s); during the gap it brakes to rest
// (the exo on held, then zero torque), so the estimator's extrapolation through the gap is 0.48
// rad off the first reading after it. The old filter rejected that reading and every later one,
// its velocity estimate ramped beyond the fault limit and the controller latched the velocity
// fault (for good: the filter never took a reading again). Now no fault, the knee's estimate is
// back at rest, and the estimator counts one reacquisition per gap.
struct StateRecord {
  std::uint64_t sample_index = 0;
  double knee_velocity = 0.0;  // left knee, rad/s
  Clock::time_point received;
};
StateRecord to_state_record(const msg::JointState& st) {
  StateRecord r;
  r.sample_index = st.sample_index();
  r.knee_velocity = st.velocity()[1];
  return r;
}

// The constructed motion: per 2 s cycle (from cycle_start), the left knee rests at 0.2 rad for
// 1 s, accelerates for 40 ms (+300 rad/s^2), brakes for 40 ms (-300 rad/s^2: the gap) to rest at
// 0.68 rad, holds, and returns to 0.2 rad along a half cosine over the last 0.6 s (< 1.3 rad/s).
// The other joints move slowly (0.1 rad, 0.5 Hz).
double knee_angle(double t) {
  const double c = std::fmod(t, 2.0);
  if (c < 1.0) return 0.2;
  if (c < 1.04) return 0.2 + 150.0 * (c - 1.0) * (c - 1.0);
  if (c < 1.08) {
    const double s = c - 1.04;
    return 0.44 + 12.0 * s - 150.0 * s * s;
  }
  if (c < 1.4) return 0.68;
  return 0.2 + 0.24 * (1.0 + std::cos(M_PI * (c - 1.4) / 0.6));
}
constexpr double kGapFrom_s = 1.04;  // of each 2 s cycle
constexpr int kGapSamples = 40;

TEST(StallProcess, AGapAfterWhichTheExtrapolationIsOffLatchesNoFault) {
  const std::string dir = output_directory("stall_gap");
  dds::DdsContext context(context_config(kDomain, "stall_gap", "stall-gateway"));
  dds::Writer<msg::SensorFrame, msg::SensorFramePubSubType> frames(context, topics::kSensorFrame);
  RecordingReader<msg::JointState, msg::JointStatePubSubType, StateRecord> states(
      context, topics::kJointState.with_profile(dds::qos::kStream1kHzLog), &to_state_record);
  RecordingReader<msg::ControllerStatus, msg::ControllerStatusPubSubType, StatusRecord> statuses(
      context, topics::kControllerStatus, &to_status_record);
  ServiceProcess controller(EXO_CONTROLLER_EXE,
                            {"--plant", "hualex", "--mode", "realtime", "--learning", "false",
                             "--alpha", "8", "--p", "200", "--d", "8", "--status-period-ms", "50"},
                            kDomain, "stall_gap", dir + "/controller");
  ServiceProcess estimator(EXO_ESTIMATOR_EXE, {"--joints", "4"}, kDomain, "stall_gap",
                           dir + "/estimator");
  ServiceProcess gait(EXO_GAIT_EXE, {"--joints", "4"}, kDomain, "stall_gap", dir + "/gait");
  ASSERT_TRUE(exo::test::wait_for_matched(frames, 2, 15s))
      << estimator.stderr_text() << gait.stderr_text();
  ASSERT_TRUE(states.matched(15s)) << estimator.stderr_text();
  ASSERT_TRUE(statuses.matched(15s)) << controller.stderr_text();

  // 1 kHz on the absolute clock; sample k is the motion at k ms; the gaps publish nothing.
  constexpr int kCycles = 3;
  const auto start = Clock::now();
  msg::SensorFrame frame;
  frame.joint_count(4);
  frame.node_ok_mask(0xF);
  frame.imu_acceleration({0.0f, 0.0f, 9.81f});
  for (std::uint64_t k = 1; k <= static_cast<std::uint64_t>(kCycles * 2000 + 500); ++k) {
    const double t = 0.001 * static_cast<double>(k);
    const double c = std::fmod(t, 2.0);
    std::this_thread::sleep_until(start + std::chrono::microseconds(1000 * k));
    if (t >= 1.0 && c >= kGapFrom_s && c < kGapFrom_s + 0.001 * kGapSamples) continue;
    for (std::size_t j = 0; j < 4; ++j) {
      const double angle =
          j == 1 ? knee_angle(t) : 0.3 + 0.1 * std::sin(M_PI * t + static_cast<double>(j));
      frame.encoder_ticks()[j] = estimation::angle_to_ticks(angle, estimation::kFeedbackTickBits);
    }
    // Heel and toe loaded alternately per leg (the classifier reports phases; the controller
    // needs a fresh one).
    const bool left_heel = std::fmod(t, 1.0) < 0.5;
    frame.plantar_pressure({left_heel ? 3000.f : 300.f, left_heel ? 300.f : 3000.f,
                            left_heel ? 300.f : 3000.f, left_heel ? 3000.f : 300.f});
    frame.sample_index(k);
    frames.publish(frame);
  }
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(controller.signal_and_wait(SIGTERM, 10s), 0) << controller.stderr_text();
  EXPECT_EQ(estimator.signal_and_wait(SIGTERM, 10s), 0) << estimator.stderr_text();
  EXPECT_EQ(gait.signal_and_wait(SIGTERM, 10s), 0) << gait.stderr_text();

  bool active_seen = false;
  for (const auto& st : statuses.copy()) {
    active_seen = active_seen || st.mode == msg::SAFETY_ACTIVE || st.mode == msg::SAFETY_DEGRADED;
    EXPECT_NE(st.mode, msg::SAFETY_FAULT) << "safety fault: " << st.reason;
  }
  EXPECT_TRUE(active_seen) << "the controller never commanded: " << controller.stderr_text();
  // The knee's estimate after each gap: beyond the fault limit only for the readings the filter
  // rejects before it reacquires (it publishes its prediction for them: 2 of them, far below the
  // fault's 20-sample persistence), then at rest again.
  const auto all_states = states.copy();
  for (int cycle = 0; cycle < kCycles; ++cycle) {
    const std::uint64_t gap_end =
        static_cast<std::uint64_t>(2000 * cycle + 1000 * kGapFrom_s) + kGapSamples;
    double fastest = 0.0, at_rest = -1.0;
    int beyond = 0;
    for (const auto& st : all_states) {
      if (st.sample_index >= gap_end && st.sample_index < gap_end + 300) {
        fastest = std::max(fastest, std::abs(st.knee_velocity));
        if (std::abs(st.knee_velocity) > kVelocityFaultLimit) ++beyond;
      }
      if (st.sample_index >= gap_end + 100 && st.sample_index < gap_end + 300) {
        at_rest = std::max(at_rest, std::abs(st.knee_velocity));
      }
    }
    std::printf(
        "gap %d: the knee's velocity estimate after it: at most %.2f rad/s (%d samples beyond "
        "%.1f rad/s), from 100 ms on at most %.2f rad/s (true: 0)\n",
        cycle, fastest, beyond, kVelocityFaultLimit, at_rest);
    EXPECT_LE(beyond, 2);
    EXPECT_GE(at_rest, 0.0) << "no joint_state received 100-300 ms after gap " << cycle;
    EXPECT_LT(at_rest, 0.5);
  }
  // Counted and logged: the estimator restarted the knee's filter on its readings once per gap.
  const std::string log = estimator.stderr_text();
  const std::size_t at = log.find("filter_reacquisitions=");
  ASSERT_NE(at, std::string::npos) << log;
  EXPECT_EQ(std::stoull(log.substr(at + 22)), static_cast<unsigned long long>(kCycles)) << log;
}

}  // namespace
}  // namespace exo::fault_test
