// A buggy or compromised legitimate peer (the test participant, with the build tree's "test"
// credentials: this is not about authentication, "Security" in the README is) sends bad DDS
// messages to a real exo-controller on a private domain (205-209); what comes out must carry no
// bad value. Asserted on every joint_command the controller publishes and on its
// controller_status counters, and on its log:
//   - joint states with NaN / Inf values: zero torque, disabled, for that sample (the supervisor;
//     a fault when they persist is test_controller_process); with a joint_count that is not the
//     controller's, or stamped in the future: rejected on the DDS thread, never answered;
//   - gait phases with non-finite or out-of-range progress / frequency or an unknown leg phase
//     (HUALEX): rejected, so the controller is passive (no gait phase) while only those come;
//   - policy snapshots whose action bounds leave the controller's box (absurd gains, correctly
//     sealed), with alpha < 1, non-finite bounds, truncated or empty: rejected, the default
//     gains stay in force;
//   - the command limits (torque, rate, soft stop, velocity; per joint on HUALEX) and the
//     small-gain fallback with the real process: learned gains that fail the check give
//     degraded mode and the default gains;
//   - transitions to a real exo-learner with non-finite values, a joint index out of range or an
//     action outside its box: rejected, only the good ones taken (learner_status), logged;
//   - per-joint limits on the command line and in YAML: --print-config shows them, a wrong
//     count or an empty range is exit 2 naming the key.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include <unistd.h>

#include "controller/stability_margin.hpp"
#include "dds/reader.hpp"
#include "dds/topics.hpp"
#include "dds/wait.hpp"
#include "support/scaled_waits.hpp"
#include "dds/writer.hpp"
#include "fault_process.hpp"
#include "learning/mlp.hpp"
#include "learning/policy_snapshot.hpp"
#include "learning/presets.hpp"

namespace exo::fault_test {
namespace {

using namespace std::chrono_literals;
namespace topics = dds::topics;
using Clock = std::chrono::steady_clock;

constexpr std::uint32_t kJointStateDomain = 205;
constexpr std::uint32_t kGaitPhaseDomain = 206;
constexpr std::uint32_t kSnapshotDomain = 207;
constexpr std::uint32_t kStabilityDomain = 208;
constexpr std::uint32_t kLimitsDomain = 209;  // also the argument checks (no DDS)

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::uint64_t monotonic_ns() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<std::uint64_t>(now.tv_sec) * 1'000'000'000ULL +
         static_cast<std::uint64_t>(now.tv_nsec);
}

// One joint_command as the gateway would get it.
struct Command {
  std::uint64_t sample_index = 0;
  bool enable = false;
  std::array<double, 4> torque{}, sac{}, pd{};
  std::array<std::array<double, 3>, 4> gains{};
  Clock::time_point received;

  bool all_finite() const {
    for (std::size_t j = 0; j < 4; ++j) {
      if (!std::isfinite(torque[j]) || !std::isfinite(sac[j]) || !std::isfinite(pd[j]))
        return false;
      for (double g : gains[j]) {
        if (!std::isfinite(g)) return false;
      }
    }
    return true;
  }
  double max_abs_torque() const {
    double m = 0.0;
    for (std::size_t j = 0; j < 4; ++j)
      m = std::max({m, std::abs(torque[j]), std::abs(sac[j]), std::abs(pd[j])});
    return m;
  }
};

Command to_command(const msg::JointCommand& c) {
  Command r;
  r.sample_index = c.sample_index();
  r.enable = c.enable();
  for (std::size_t j = 0; j < 4; ++j) {
    r.torque[j] = c.torque()[j];
    r.sac[j] = c.sac_torque()[j];
    r.pd[j] = c.pd_torque()[j];
    r.gains[j] = {c.gains()[j].alpha(), c.gains()[j].p(), c.gains()[j].d()};
  }
  return r;
}

// Every joint_command the controller publishes (fault_process.hpp's recording reader).
class CommandLog : public RecordingReader<msg::JointCommand, msg::JointCommandPubSubType, Command> {
 public:
  explicit CommandLog(dds::DdsContext& context)
      : RecordingReader(context, topics::kJointCommand.with_profile(dds::qos::kStream1kHzLog),
                        &to_command) {}
};

class StatusWatch : public LatestReader<msg::ControllerStatus, msg::ControllerStatusPubSubType> {
 public:
  explicit StatusWatch(dds::DdsContext& context)
      : LatestReader(context, topics::kControllerStatus) {}
};

// Joint states (and, when `gait` is set, gait phases) at ~1 kHz from a thread. `shape(k, state,
// stamp)` fills sample k (stamp 0: stamped now by the writer); `shape_gait(k, phase)` likewise.
class PeerStream {
 public:
  using StateShaper = std::function<void(std::uint64_t, msg::JointState&, std::uint64_t&)>;
  using GaitShaper = std::function<void(std::uint64_t, msg::GaitPhase&)>;
  PeerStream(dds::DdsContext& context, StateShaper shape, GaitShaper shape_gait = {})
      : state_writer_(context, topics::kJointState),
        gait_writer_(context, topics::kGaitPhase),
        shape_(std::move(shape)),
        shape_gait_(std::move(shape_gait)) {}
  ~PeerStream() { stop(); }
  bool matched() {
    return exo::test::wait_for_matched(state_writer_, 1, 10s) &&
           (!shape_gait_ || exo::test::wait_for_matched(gait_writer_, 1, 10s));
  }
  void start() {
    running_ = true;
    thread_ = std::thread([this] {
      msg::JointState st;
      msg::GaitPhase g;
      auto next = Clock::now();
      while (running_) {
        const std::uint64_t k = index_ + 1;
        std::uint64_t stamp = 0;
        st = msg::JointState{};
        st.sample_index(k);
        shape_(k, st, stamp);
        if (shape_gait_) {
          g = msg::GaitPhase{};
          g.sample_index(k);
          shape_gait_(k, g);
          gait_writer_.publish(g);
        }
        if (stamp != 0) {
          state_writer_.publish(st, stamp);
        } else {
          state_writer_.publish(st);
        }
        index_ = k;
        next += 1ms;
        std::this_thread::sleep_until(next);
      }
    });
  }
  void stop() {
    running_ = false;
    if (thread_.joinable()) thread_.join();
  }
  std::uint64_t last_index() const { return index_; }

 private:
  dds::Writer<msg::JointState, msg::JointStatePubSubType> state_writer_;
  dds::Writer<msg::GaitPhase, msg::GaitPhasePubSubType> gait_writer_;
  StateShaper shape_;
  GaitShaper shape_gait_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> index_{0};
  std::thread thread_;
};

// A smooth, in-range joint state (1 joint, or 4).
void good_state(std::uint64_t k, msg::JointState& st, std::uint32_t joints) {
  st.joint_count(joints);
  const double x = 0.00628 * static_cast<double>(k);
  for (std::uint32_t j = 0; j < joints; ++j) {
    st.position()[j] = 0.3 + 0.2 * std::sin(x + j);
    st.velocity()[j] = 1.2 * std::cos(x + j);
    st.acceleration()[j] = -7.0 * std::sin(x + j);
  }
}

void good_gait(msg::GaitPhase& g) {
  g.left(msg::PHASE_STANCE);
  g.right(msg::PHASE_SWING);
  g.left_progress(0.3);
  g.right_progress(0.8);
  g.left_progress_valid(true);
  g.right_progress_valid(true);
  g.left_cycle_frequency_hz(1.0);
  g.right_cycle_frequency_hz(1.0);
}

void publish_snapshot(dds::Writer<msg::PolicySnapshot, msg::PolicySnapshotPubSubType>& writer,
                      const std::vector<std::uint8_t>& blob, std::uint64_t version) {
  msg::PolicySnapshot snapshot;
  snapshot.version(version);
  snapshot.blob(blob);
  writer.publish(snapshot);
}

// A correctly sealed snapshot whose actor answers `unit` (in [-1, 1] per action, before the
// bounds) for every state: zero weights, the output biases atanh(unit) (+-20 for the ends).
std::vector<std::uint8_t> constant_policy(const std::array<double, 3>& unit,
                                          const std::array<double, 3>& low,
                                          const std::array<double, 3>& high,
                                          std::uint64_t version) {
  learning::Mlp actor({3, 4, 3}, learning::Activation::kTanh);
  Eigen::VectorXd parameters = Eigen::VectorXd::Zero(actor.parameter_count());
  for (int i = 0; i < 3; ++i) {
    const double u = unit[static_cast<std::size_t>(i)];
    parameters[parameters.size() - 3 + i] = u >= 1.0 ? 20.0 : u <= -1.0 ? -20.0 : std::atanh(u);
  }
  actor.set_parameters(parameters);
  return learning::PolicySnapshot::encode(actor, Eigen::VectorXd::Ones(3),
                                          Eigen::Vector3d(low[0], low[1], low[2]),
                                          Eigen::Vector3d(high[0], high[1], high[2]), version);
}

// The 1-DOF learner's box (learning/presets.cpp): the controller's too.
constexpr std::array<double, 3> kBoxLow{1.0, 0.0, 0.0};
constexpr std::array<double, 3> kBoxHigh{10.0, 30.0, 3.0};
constexpr std::array<double, 3> kDefaultGains{2.0, 10.0, 0.5};  // exo-controller's defaults

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// --- joint states --------------------------------------------------------------------------------

enum class StateKind {
  kGood,
  kNanPosition,
  kInfVelocity,
  kMinusInfAcceleration,
  kZeroJoints,
  kFourJoints,
  kFutureStamp,
  kFarFutureStamp
};

// Samples 500..1499: every 10th is hostile, the kinds in turn; the rest are good.
StateKind state_kind(std::uint64_t k) {
  if (k < 500 || k >= 1500 || k % 10 != 0) return StateKind::kGood;
  return static_cast<StateKind>(1 + (k / 10) % 7);
}
bool non_finite(StateKind kind) {
  return kind == StateKind::kNanPosition || kind == StateKind::kInfVelocity ||
         kind == StateKind::kMinusInfAcceleration;
}
bool to_be_rejected(StateKind kind) { return kind != StateKind::kGood && !non_finite(kind); }

TEST(HostileDds, BadJointStatesAreRejectedOrCommandedZeroTorqueNeverPassedOn) {
  const std::string out = output_directory("hostile_joint_state");
  constexpr double kTorqueLimit = 20.0;
  ServiceProcess controller(EXO_CONTROLLER_EXE,
                            {"--plant", "1dof", "--learning", "false", "--status-period-ms", "50",
                             "--torque-limit-nm", "20"},
                            kJointStateDomain, "hostile_state", out + "/controller");
  dds::DdsContext context(context_config(kJointStateDomain, "hostile_state", "hostile-peer"));
  CommandLog commands(context);
  StatusWatch status(context);
  std::uint64_t sent_rejected = 0, sent_non_finite = 0;
  PeerStream stream(context, [&](std::uint64_t k, msg::JointState& st, std::uint64_t& stamp) {
    good_state(k, st, 1);
    const StateKind kind = state_kind(k);
    sent_rejected += to_be_rejected(kind);
    sent_non_finite += non_finite(kind);
    switch (kind) {
      case StateKind::kGood:
        break;
      case StateKind::kNanPosition:
        st.position()[0] = kNan;
        break;
      case StateKind::kInfVelocity:
        st.velocity()[0] = kInf;
        break;
      case StateKind::kMinusInfAcceleration:
        st.acceleration()[0] = -kInf;
        break;
      case StateKind::kZeroJoints:
        st.joint_count(0);
        break;
      case StateKind::kFourJoints:
        st.joint_count(4);
        break;
      case StateKind::kFutureStamp:
        stamp = monotonic_ns() + 10'000'000'000ULL;  // 10 s ahead
        break;
      case StateKind::kFarFutureStamp:
        stamp = std::numeric_limits<std::uint64_t>::max() - 1;
        break;
    }
  });
  ASSERT_TRUE(stream.matched()) << controller.stderr_text();
  ASSERT_TRUE(commands.matched()) << controller.stderr_text();
  // Discovery first: the hostile samples (from 500 on) must reach a controller that answers.
  stream.start();
  ASSERT_TRUE(commands.wait_for(
      Clock::time_point{}, [](const Command& c) { return c.enable; }, 10s))
      << controller.stderr_text();
  ASSERT_LT(stream.last_index(), 500U)
      << "discovery took longer than the good prefix; the machine is overloaded";
  ASSERT_TRUE(wait_until([&] { return stream.last_index() >= 1800; }, 10s));
  // Still streaming good states: a fresh status shows the mode single bad samples leave.
  status.forget();
  const auto running = status.wait_for([](const msg::ControllerStatus&) { return true; }, 2s);
  stream.stop();
  ASSERT_TRUE(running) << controller.stderr_text();
  const std::uint64_t rejected_sent = sent_rejected, non_finite_sent = sent_non_finite;
  auto st = status.wait_for(
      [&](const msg::ControllerStatus& s) { return s.joint_states_rejected() >= rejected_sent; },
      3s);
  if (!st) st = status.latest();
  ASSERT_TRUE(st) << controller.stderr_text();

  const std::vector<Command> all = commands.copy();
  std::size_t answered_non_finite = 0, answered_rejected = 0, not_finite = 0, over_limit = 0,
              enabled = 0;
  for (const Command& c : all) {
    const StateKind kind = state_kind(c.sample_index);
    SCOPED_TRACE("command for sample " + std::to_string(c.sample_index));
    not_finite += !c.all_finite();
    over_limit += std::abs(c.torque[0]) > kTorqueLimit;
    enabled += c.enable;
    if (non_finite(kind)) {
      ++answered_non_finite;
      EXPECT_FALSE(c.enable) << "an enabled command for a non-finite state";
      EXPECT_EQ(c.max_abs_torque(), 0.0) << "torque for a non-finite state";
    }
    // A disable after a timeout names the last sample the loop had: never a rejected one either.
    if (to_be_rejected(kind)) ++answered_rejected;
  }
  std::printf(
      "hostile joint states: %llu rejected sent, %llu counted; %llu non-finite sent, %zu answered "
      "(all "
      "disabled, zero torque), %llu counted invalid; %zu commands (%zu enabled), %zu non-finite, "
      "%zu over "
      "%.0f N m\n",
      static_cast<unsigned long long>(rejected_sent),
      static_cast<unsigned long long>(st->joint_states_rejected()),
      static_cast<unsigned long long>(non_finite_sent), answered_non_finite,
      static_cast<unsigned long long>(st->joint_states_invalid()), all.size(), enabled, not_finite,
      over_limit, kTorqueLimit);
  EXPECT_EQ(answered_rejected, 0U) << "a rejected state was answered";
  EXPECT_EQ(not_finite, 0U);
  EXPECT_EQ(over_limit, 0U);
  EXPECT_GT(answered_non_finite, 0U) << "no non-finite state was stepped: the test did not test it";
  // joint_state is best effort (deploy/qos): the controller counts what it received, which on a
  // loaded 2-vCPU machine is not every sample (measured: 87-100 %). The bound below only says the
  // counter counts them at all; the behaviour (never answered) is asserted above, per sample.
  EXPECT_LE(st->joint_states_rejected(), rejected_sent);
  EXPECT_GE(st->joint_states_rejected() * 2, rejected_sent) << "most hostile states never arrived";
  EXPECT_GE(st->joint_states_invalid(), answered_non_finite);
  EXPECT_LE(st->joint_states_invalid(), non_finite_sent);
  // Single bad samples are not a fault (fault_persistence_ms 20): the controller runs on.
  EXPECT_TRUE(running->safety_mode() == msg::SAFETY_ACTIVE ||
              running->safety_mode() == msg::SAFETY_DEGRADED)
      << running->safety_reason();

  EXPECT_EQ(controller.signal_and_wait(SIGTERM, 10s), 0) << controller.stderr_text();
  const std::string log = controller.stderr_text();
  EXPECT_TRUE(has(log, "joint state rejected")) << log;
  EXPECT_TRUE(has(log, "joint_count is not the controller's")) << log;
  EXPECT_TRUE(has(log, "stamped more than 1 s in the future")) << log;
  EXPECT_TRUE(has(log, "safety: passive at sample")) << log;  // the non-finite ones
}

// --- gait phases (HUALEX)
// -------------------------------------------------------------------------

TEST(HostileDds, BadGaitPhasesAreRejectedTheHualexControllerIsPassiveWhileOnlyTheyCome) {
  const std::string out = output_directory("hostile_gait_phase");
  // Per-joint torque limits (hip, knee per leg) through the process too.
  constexpr std::array<double, 4> kLimits{30.0, 5.0, 30.0, 5.0};
  ServiceProcess controller(EXO_CONTROLLER_EXE,
                            {"--plant", "hualex", "--learning", "false", "--status-period-ms", "50",
                             "--torque-limit-nm", "30", "5", "30", "5"},
                            kGaitPhaseDomain, "hostile_gait", out + "/controller");
  dds::DdsContext context(context_config(kGaitPhaseDomain, "hostile_gait", "hostile-peer"));
  CommandLog commands(context);
  StatusWatch status(context);
  std::atomic<bool> hostile{false};
  std::atomic<std::uint64_t> sent_hostile{0};
  PeerStream stream(
      context, [](std::uint64_t k, msg::JointState& st, std::uint64_t&) { good_state(k, st, 4); },
      [&](std::uint64_t k, msg::GaitPhase& g) {
        good_gait(g);
        if (!hostile) return;
        ++sent_hostile;
        switch (k % 6) {
          case 0:
            g.left_progress(kNan);
            break;
          case 1:
            g.right_progress(1.5);
            break;
          case 2:
            g.left_cycle_frequency_hz(kInf);
            break;
          case 3:
            g.right(static_cast<msg::LegPhase>(7));
            break;
          case 4:
            g.left_progress(-0.1);
            break;
          default:
            g.right_cycle_frequency_hz(-kNan);
            break;
        }
      });
  ASSERT_TRUE(stream.matched()) << controller.stderr_text();
  ASSERT_TRUE(commands.matched()) << controller.stderr_text();
  stream.start();
  ASSERT_TRUE(status.wait_for(
      [](const msg::ControllerStatus& s) { return s.safety_mode() != msg::SAFETY_PASSIVE; }, 20s))
      << controller.stderr_text();
  ASSERT_TRUE(commands.wait_for(
      Clock::time_point{}, [](const Command& c) { return c.enable; }, 10s))
      << controller.stderr_text();
  std::this_thread::sleep_for(500ms);

  const Clock::time_point hostile_from = Clock::now();
  hostile = true;
  std::this_thread::sleep_for(400ms);
  const auto during = status.wait_for(
      [](const msg::ControllerStatus& s) { return s.safety_mode() == msg::SAFETY_PASSIVE; }, 1s);
  hostile = false;
  const Clock::time_point hostile_until = Clock::now();
  const std::uint64_t hostile_sent = sent_hostile;
  ASSERT_TRUE(commands.wait_for(
      hostile_until, [](const Command& c) { return c.enable; }, 10s))
      << controller.stderr_text();
  stream.stop();
  ASSERT_TRUE(during) << "not passive while only bad gait phases came: "
                      << controller.stderr_text();
  EXPECT_EQ(during->safety_reason(), "no gait phase within the gait timeout");
  auto st = status.wait_for(
      [&](const msg::ControllerStatus& s) { return s.gait_phases_rejected() >= hostile_sent; }, 3s);
  if (!st) st = status.latest();
  ASSERT_TRUE(st);

  // From the gait timeout (20 ms) plus the 15 ms margin of test_controller_process on: disabled,
  // zero torque, until the good phases are back.
  const std::vector<Command> all = commands.copy();
  std::size_t while_hostile = 0, enabled_while_hostile = 0, torque_while_hostile = 0,
              not_finite = 0, over_limit = 0;
  std::array<double, 4> peak{};
  for (const Command& c : all) {
    not_finite += !c.all_finite();
    for (std::size_t j = 0; j < 4; ++j) {
      over_limit += std::abs(c.torque[j]) > kLimits[j];
      peak[j] = std::max(peak[j], std::abs(c.torque[j]));
    }
    if (c.received < hostile_from + 35ms || c.received >= hostile_until) continue;
    ++while_hostile;
    enabled_while_hostile += c.enable;
    torque_while_hostile += c.max_abs_torque() != 0.0;
  }
  std::printf(
      "hostile gait phases: %llu sent in 400 ms, %llu counted rejected; %zu commands from 35 ms "
      "on: %zu "
      "enabled, %zu with torque; peak |torque| per joint %.2f %.2f %.2f %.2f N m (limits 30 5 30 "
      "5)\n",
      static_cast<unsigned long long>(hostile_sent),
      static_cast<unsigned long long>(st->gait_phases_rejected()), while_hostile,
      enabled_while_hostile, torque_while_hostile, peak[0], peak[1], peak[2], peak[3]);
  EXPECT_GT(while_hostile, 0U);
  EXPECT_EQ(enabled_while_hostile, 0U);
  EXPECT_EQ(torque_while_hostile, 0U);
  EXPECT_EQ(not_finite, 0U);
  EXPECT_EQ(over_limit, 0U) << "a joint above its own torque limit";
  EXPECT_LE(st->gait_phases_rejected(), hostile_sent);
  EXPECT_GE(st->gait_phases_rejected() * 2, hostile_sent)
      << "best effort: see the joint state case";

  EXPECT_EQ(controller.signal_and_wait(SIGTERM, 10s), 0) << controller.stderr_text();
  const std::string log = controller.stderr_text();
  // The 1st, 2nd, 4th, ... rejection is logged with its reason (which kinds fall on those counts
  // depends on where the bad period started); the summary has the count.
  EXPECT_TRUE(has(log, "gait phase rejected")) << log;
  EXPECT_TRUE(has(log, "(1 rejected so far)")) << log;
  EXPECT_TRUE(has(log, "unknown leg phase") || has(log, "progress not in [0, 1)") ||
              has(log, "cycle frequency not in [0, 5] Hz"))
      << log;
  EXPECT_TRUE(has(log, std::to_string(st->gait_phases_rejected()) + " gait phases")) << log;
}

// --- policy snapshots --------------------------------------------------------------------------

// Learning on: the agent adds exploration noise to every action (decaying from --exploration-std
// to 0.05 of the unit box, snapshot_policy_agent.hpp), clipped to the box.
std::vector<std::string> learning_controller() {
  return {"--plant",
          "1dof",
          "--learning",
          "true",
          "--exploration-std",
          "0",
          "--policy-timeout-s",
          "600",
          "--status-period-ms",
          "50"};
}

bool in_box(const std::array<double, 3>& g) {
  for (std::size_t i = 0; i < 3; ++i) {
    if (!(g[i] >= kBoxLow[i] && g[i] <= kBoxHigh[i])) return false;
  }
  return true;
}

// The mean alpha of the enabled commands received in [from, until).
double mean_alpha(const std::vector<Command>& all, Clock::time_point from,
                  Clock::time_point until) {
  double sum = 0;
  std::size_t n = 0;
  for (const Command& c : all) {
    if (!c.enable || c.received < from || c.received >= until) continue;
    sum += c.gains[0][0];
    ++n;
  }
  return n == 0 ? kNan : sum / static_cast<double>(n);
}

TEST(HostileDds, SnapshotsWithAbsurdGainsOrBrokenBoundsAreRejectedTheDefaultsStay) {
  const std::string out = output_directory("hostile_snapshot");
  ServiceProcess controller(EXO_CONTROLLER_EXE, learning_controller(), kSnapshotDomain,
                            "hostile_snapshot", out + "/controller");
  dds::DdsContext context(context_config(kSnapshotDomain, "hostile_snapshot", "hostile-peer"));
  CommandLog commands(context);
  StatusWatch status(context);
  PeerStream stream(
      context, [](std::uint64_t k, msg::JointState& st, std::uint64_t&) { good_state(k, st, 1); });
  dds::Writer policy_writer(context, topics::kPolicySnapshot);
  ASSERT_TRUE(stream.matched()) << controller.stderr_text();
  ASSERT_TRUE(exo::test::wait_for_matched(policy_writer, 1, 10s)) << controller.stderr_text();
  stream.start();
  ASSERT_TRUE(commands.wait_for(
      Clock::time_point{}, [](const Command& c) { return c.enable; }, 10s))
      << controller.stderr_text();

  const std::vector<std::uint8_t> in_box_blob =
      constant_policy({-5.0 / 9.0, -1.0 / 3.0, -1.0 / 3.0}, kBoxLow, kBoxHigh, 40);
  struct Hostile {
    const char* what;
    std::vector<std::uint8_t> blob;
  };
  std::vector<Hostile> hostile = {
      // Sealed, valid network, bounds far outside the box: alpha 1e6, P 1e6 N m/rad, D 1e6.
      {"absurd gains", constant_policy({1.0, 1.0, 1.0}, kBoxLow, {1e6, 1e6, 1e6}, 10)},
      {"alpha below 1", constant_policy({-1.0, 0.0, 0.0}, {0.5, 0.0, 0.0}, kBoxHigh, 11)},
      {"P bound negative", constant_policy({0.0, -1.0, 0.0}, {1.0, -50.0, 0.0}, kBoxHigh, 12)},
      {"truncated",
       std::vector<std::uint8_t>(in_box_blob.begin(),
                                 in_box_blob.begin() + static_cast<long>(in_box_blob.size() / 2))},
      {"empty", {}},
  };
  // Non-finite bounds cannot be encoded (the encoder refuses them); write one into a sealed blob
  // is what the decoder's own tests and fuzz_policy_snapshot do.
  std::uint64_t rejected = 0;
  for (const Hostile& h : hostile) {
    SCOPED_TRACE(h.what);
    publish_snapshot(policy_writer, h.blob, 1000 + rejected);
    ++rejected;
    const auto st = status.wait_for(
        [&](const msg::ControllerStatus& s) { return s.policy_snapshots_rejected() == rejected; },
        5s);
    ASSERT_TRUE(st) << controller.stderr_text();
    EXPECT_EQ(st->policy_snapshots_accepted(), 0U);
    EXPECT_EQ(st->policy_source(), msg::POLICY_DEFAULT_GAINS);
    EXPECT_EQ(st->policy_version(), 0U);
  }
  const Clock::time_point hostile_done = Clock::now();
  std::this_thread::sleep_for(200ms);
  auto st = status.latest();
  ASSERT_TRUE(st);
  EXPECT_EQ(st->policy_snapshots_out_of_box(), 2U) << "absurd gains, negative P";
  // Every command so far: the defaults with exploration noise inside the box, never a hostile gain.
  std::vector<Command> all = commands.copy();
  std::size_t out_of_box = 0;
  for (const Command& c : all) out_of_box += !in_box(c.gains[0]);
  EXPECT_EQ(out_of_box, 0U);
  EXPECT_NEAR(mean_alpha(all, Clock::time_point{}, hostile_done), kDefaultGains[0], 0.5);

  // A sealed snapshot inside the box is taken: alpha 3, P 10, D 1.
  publish_snapshot(policy_writer, in_box_blob, 40);
  st = status.wait_for([](const msg::ControllerStatus& s) { return s.policy_version() == 40; }, 5s);
  ASSERT_TRUE(st) << controller.stderr_text();
  EXPECT_EQ(st->policy_snapshots_accepted(), 1U);
  EXPECT_EQ(st->policy_snapshots_rejected(), rejected);
  const Clock::time_point taken = Clock::now();
  std::this_thread::sleep_for(500ms);
  stream.stop();
  all = commands.copy();
  const double alpha_after = mean_alpha(all, taken, Clock::now());
  EXPECT_NEAR(alpha_after, 3.0, 0.5) << "the in-box policy (alpha 3) is not the one in force";
  double max_alpha = 0, max_p = 0, max_d = 0;
  for (const Command& c : all) {
    max_alpha = std::max(max_alpha, c.gains[0][0]);
    max_p = std::max(max_p, c.gains[0][1]);
    max_d = std::max(max_d, c.gains[0][2]);
  }
  std::printf(
      "hostile snapshots: %llu rejected (%llu outside the box), then the in-box one taken (mean "
      "alpha "
      "%.3f, noise included); largest gains commanded alpha %.3f P %.3f D %.3f\n",
      static_cast<unsigned long long>(rejected),
      static_cast<unsigned long long>(st->policy_snapshots_out_of_box()), alpha_after, max_alpha,
      max_p, max_d);
  EXPECT_LE(max_alpha, kBoxHigh[0]);
  EXPECT_LE(max_p, kBoxHigh[1]);
  EXPECT_LE(max_d, kBoxHigh[2]);

  EXPECT_EQ(controller.signal_and_wait(SIGTERM, 10s), 0) << controller.stderr_text();
  const std::string log = controller.stderr_text();
  EXPECT_TRUE(has(log, "leave the controller's box")) << log;
  EXPECT_TRUE(has(log, "alpha must be >= 1")) << log;
}

// --- the small-gain fallback ---------------------------------------------------------------------

TEST(HostileDds, LearnedGainsFailingTheStabilityCheckGiveDegradedModeAndTheDefaultGains) {
  const std::string out = output_directory("stability_fallback");
  ServiceProcess controller(EXO_CONTROLLER_EXE, learning_controller(), kStabilityDomain,
                            "stability", out + "/controller");
  dds::DdsContext context(context_config(kStabilityDomain, "stability", "learner-peer"));
  CommandLog commands(context);
  StatusWatch status(context);
  PeerStream stream(
      context, [](std::uint64_t k, msg::JointState& st, std::uint64_t&) { good_state(k, st, 1); });
  dds::Writer policy_writer(context, topics::kPolicySnapshot);
  ASSERT_TRUE(stream.matched()) << controller.stderr_text();
  ASSERT_TRUE(exo::test::wait_for_matched(policy_writer, 1, 10s)) << controller.stderr_text();
  stream.start();
  ASSERT_TRUE(commands.wait_for(
      Clock::time_point{}, [](const Command& c) { return c.enable; }, 10s))
      << controller.stderr_text();

  // The box's corner alpha 10, P 30, D 0: inside the box, but the small-gain margin is negative
  // there (-0.07, README "Safety").
  publish_snapshot(policy_writer, constant_policy({1.0, 1.0, -1.0}, kBoxLow, kBoxHigh, 7), 7);
  const Clock::time_point published = Clock::now();
  auto st = status.wait_for(
      [](const msg::ControllerStatus& s) {
        return s.policy_version() == 7 && s.safety_mode() == msg::SAFETY_DEGRADED;
      },
      5s);
  ASSERT_TRUE(st) << controller.stderr_text();
  EXPECT_EQ(st->policy_source(), msg::POLICY_LEARNED);
  EXPECT_EQ(st->safety_reason(),
            "default gains: the learned gains fail the small-gain stability check");
  EXPECT_GT(st->stability_violations(), 0U);
  EXPECT_GT(st->stability_margin(), 0.0) << "the margin of the gains in force (the defaults)";
  const double degraded_margin = st->stability_margin();
  const std::uint64_t violations = st->stability_violations();
  std::this_thread::sleep_for(300ms);

  // A stable policy: alpha 3, P 10, D 1.
  publish_snapshot(policy_writer,
                   constant_policy({-5.0 / 9.0, -1.0 / 3.0, -1.0 / 3.0}, kBoxLow, kBoxHigh, 8), 8);
  const Clock::time_point stable_published = Clock::now();
  st = status.wait_for(
      [](const msg::ControllerStatus& s) {
        return s.policy_version() == 8 && s.safety_mode() == msg::SAFETY_ACTIVE;
      },
      5s);
  ASSERT_TRUE(st) << controller.stderr_text();
  EXPECT_EQ(st->safety_reason(), "");
  const Clock::time_point stable_in_force = Clock::now();
  std::this_thread::sleep_for(500ms);
  stream.stop();

  // Every enabled command while the corner policy was in force: the defaults, or (exploration
  // noise moves the action off the corner) gains that pass the same check the controller runs.
  const auto model = controller::stability_models_for("1dof")[0];
  const std::vector<Command> all = commands.copy();
  std::size_t failing = 0, defaults = 0, passing_learned = 0, in_window = 0;
  for (const Command& c : all) {
    if (c.received < published || c.received >= stable_published || !c.enable) continue;
    ++in_window;
    const auto& g = c.gains[0];
    if (g == kDefaultGains) {
      ++defaults;
    } else if (controller::small_gain_margin(model, {g[0], g[1], g[2]}) >= 0.0) {
      ++passing_learned;
    } else {
      ++failing;
    }
  }
  const double alpha_stable = mean_alpha(all, stable_in_force, Clock::now());
  std::printf(
      "stability fallback: %zu enabled commands while the corner policy (alpha 10, P 30, D 0) was "
      "in "
      "force: %zu with the defaults, %zu with noisy learned gains that pass the check, %zu failing "
      "it; "
      "margin in force %.3f; %llu violations; then the stable policy: mean alpha %.3f\n",
      in_window, defaults, passing_learned, failing, degraded_margin,
      static_cast<unsigned long long>(violations), alpha_stable);
  EXPECT_GT(in_window, 0U);
  EXPECT_EQ(failing, 0U) << "gains failing the small-gain check reached a command";
  EXPECT_GT(defaults, 0U);
  EXPECT_NEAR(alpha_stable, 3.0, 0.5);
  EXPECT_EQ(controller.signal_and_wait(SIGTERM, 10s), 0) << controller.stderr_text();
  EXPECT_TRUE(has(controller.stderr_text(), "safety: degraded at sample"))
      << controller.stderr_text();
}

// --- the command limits --------------------------------------------------------------------------

// The rig's joint sweeps +-0.5 rad at 5 rad/s: beyond the soft stops (range +-0.4, margin 0.05)
// but inside the fault margin (0.2), up to 2.5 rad/s: above the velocity limit (2) but below
// the fault factor (1.5 x 2 = 3).
struct SweepState {
  double position, velocity, acceleration;
};
SweepState sweep(std::uint64_t k) {
  const double t = 0.001 * static_cast<double>(k);
  return {0.5 * std::sin(5.0 * t), 2.5 * std::cos(5.0 * t), -12.5 * std::sin(5.0 * t)};
}

TEST(HostileDds, TheCommandLimitsHoldOnEveryCommandOfTheProcess) {
  const std::string out = output_directory("command_limits");
  constexpr double kTorqueLimit = 8.0, kRateStep = 2.0, kMin = -0.4, kMax = 0.4, kMargin = 0.05,
                   kVelocity = 2.0;
  ServiceProcess controller(EXO_CONTROLLER_EXE,
                            {"--plant",
                             "1dof",
                             "--learning",
                             "false",
                             "--status-period-ms",
                             "50",
                             "--torque-limit-nm",
                             "8",
                             "--torque-rate-limit-nm-per-s",
                             "2000",
                             "--joint-min-rad",
                             "-0.4",
                             "--joint-max-rad",
                             "0.4",
                             "--soft-stop-margin-rad",
                             "0.05",
                             "--velocity-limit-rad-s",
                             "2",
                             "--p",
                             "30",
                             "--alpha",
                             "3"},
                            kLimitsDomain, "limits", out + "/controller");
  dds::DdsContext context(context_config(kLimitsDomain, "limits", "estimator-peer"));
  CommandLog commands(context);
  StatusWatch status(context);
  PeerStream stream(context, [](std::uint64_t k, msg::JointState& st, std::uint64_t&) {
    st.joint_count(1);
    const SweepState s = sweep(k);
    st.position()[0] = s.position;
    st.velocity()[0] = s.velocity;
    st.acceleration()[0] = s.acceleration;
  });
  ASSERT_TRUE(stream.matched()) << controller.stderr_text();
  ASSERT_TRUE(commands.matched()) << controller.stderr_text();
  stream.start();
  ASSERT_TRUE(commands.wait_for(
      Clock::time_point{}, [](const Command& c) { return c.enable; }, 10s))
      << controller.stderr_text();
  std::this_thread::sleep_for(3s);  // ~2.4 sweeps
  stream.stop();
  std::this_thread::sleep_for(200ms);
  const auto st = status.latest();
  ASSERT_TRUE(st);

  const std::vector<Command> all = commands.copy();
  // The design (safety_supervisor.hpp, the unit test VelocityTorqueAndRateLimits): a cut sets
  // the torque to 0 and the rate limit then ramps it there, so a forbidden torque may remain for
  // a few samples, each a full rate step smaller than the one before; it never grows.
  std::size_t enabled = 0, over_torque = 0, forbidden_not_ramping = 0, forbidden_ramping = 0,
              over_rate = 0;
  std::size_t at_stop = 0, too_fast = 0;
  double previous = 0.0, peak = 0.0, largest_step = 0.0;
  std::uint64_t previous_sample = 0;
  for (const Command& c : all) {
    if (!c.enable) {
      EXPECT_EQ(c.max_abs_torque(), 0.0);
      previous_sample = 0;
      previous = 0.0;  // the supervisor ramps from 0 after passive
      continue;
    }
    ++enabled;
    const double tau = c.torque[0];
    const SweepState s = sweep(c.sample_index);
    peak = std::max(peak, std::abs(tau));
    over_torque += std::abs(tau) > kTorqueLimit;
    // Commands for consecutive samples are consecutive core steps (a lost command or a state the
    // loop skipped breaks the pair: not compared).
    const bool consecutive = previous_sample != 0 && c.sample_index == previous_sample + 1;
    const bool stop = s.position > kMax - kMargin || s.position < kMin + kMargin;
    const bool fast = std::abs(s.velocity) > kVelocity;
    at_stop += stop;
    too_fast += fast;
    const bool forbidden = (stop && ((s.position > 0 && tau > 0) || (s.position < 0 && tau < 0))) ||
                           (fast && tau * s.velocity > 0);
    if (forbidden && consecutive) {
      // Same sign as before, a full step closer to 0.
      const bool ramping =
          tau * previous > 0 && std::abs(tau) <= std::abs(previous) - kRateStep + 1e-9;
      ++(ramping ? forbidden_ramping : forbidden_not_ramping);
    }
    if (consecutive) {
      const double step = std::abs(tau - previous);
      largest_step = std::max(largest_step, step);
      over_rate += step > kRateStep + 1e-9;
    }
    previous = tau;
    previous_sample = c.sample_index;
  }
  std::printf(
      "command limits: %zu enabled commands, peak |torque| %.3f N m (limit %.0f), largest step "
      "%.3f N m "
      "(limit %.0f per ms); %zu at a soft stop, %zu too fast, %zu forbidden torques ramping down "
      "to 0; "
      "counters: soft stop %llu, velocity %llu, torque %llu, rate %llu\n",
      enabled, peak, kTorqueLimit, largest_step, kRateStep, at_stop, too_fast, forbidden_ramping,
      static_cast<unsigned long long>(st->soft_stop_cuts()),
      static_cast<unsigned long long>(st->velocity_cuts()),
      static_cast<unsigned long long>(st->torque_clips()),
      static_cast<unsigned long long>(st->rate_clips()));
  EXPECT_GT(enabled, 1000U);
  EXPECT_GT(at_stop, 0U);
  EXPECT_GT(too_fast, 0U);
  EXPECT_EQ(over_torque, 0U);
  EXPECT_EQ(forbidden_not_ramping, 0U) << "torque pushing out at a soft stop or accelerating a too "
                                          "fast joint that is not ramping down";
  EXPECT_EQ(over_rate, 0U) << "a torque step above the rate limit";
  // Each limit acted (the law with alpha 3, P 30 asks for more than they allow).
  EXPECT_GT(st->soft_stop_cuts(), 0U);
  EXPECT_GT(st->velocity_cuts(), 0U);
  EXPECT_GT(st->torque_clips(), 0U);
  EXPECT_GT(st->rate_clips(), 0U);
  EXPECT_EQ(controller.signal_and_wait(SIGTERM, 10s), 0) << controller.stderr_text();
}

// --- transitions to the learner ------------------------------------------------------------------

TEST(HostileDds, BadTransitionsAreRejectedByTheLearnerCountedAndLogged) {
  const std::string out = output_directory("hostile_transitions");
  // Domain 209 is the limits case's too; the suite's own topic prefix keeps them apart.
  ServiceProcess learner(EXO_LEARNER_EXE,
                         {"--plant", "1dof", "--joints", "1", "--status-period-ms", "100",
                          "--policy-period-ms", "100"},
                         kLimitsDomain, "hostile_learner", out + "/learner");
  dds::DdsContext context(context_config(kLimitsDomain, "hostile_learner", "controller-peer"));
  dds::Writer batch_writer(context, topics::kTransitionBatch);
  std::optional<msg::LearnerStatus> latest;
  std::mutex mutex;
  dds::Reader status_reader(context, topics::kLearnerStatus,
                            [&](const msg::LearnerStatus& st, const dds::SampleMeta&) {
                              std::lock_guard<std::mutex> lock(mutex);
                              latest = st;
                            });
  ASSERT_TRUE(exo::test::wait_for_matched(batch_writer, 1, 10s)) << learner.stderr_text();

  constexpr float kNanF = std::numeric_limits<float>::quiet_NaN();
  constexpr float kInfF = std::numeric_limits<float>::infinity();
  // 30 good transitions and 10 bad ones per batch, 5 batches.
  const std::vector<std::function<void(msg::Transition&)>> bad = {
      [&](msg::Transition& t) { t.reward(kNanF); },
      [&](msg::Transition& t) { t.state()[1] = kInfF; },
      [&](msg::Transition& t) { t.next_state()[2] = -kInfF; },
      [&](msg::Transition& t) { t.action()[2] = kNanF; },
      [](msg::Transition& t) { t.joint(5); },
      [](msg::Transition& t) { t.action()[0] = 1e6f; },   // absurd alpha
      [](msg::Transition& t) { t.action()[0] = 0.5f; },   // alpha < 1
      [](msg::Transition& t) { t.action()[1] = -3.0f; },  // negative P
      [](msg::Transition& t) { t.action()[2] = 1e9f; },   // absurd D
      [](msg::Transition& t) { t.joint(0xFFFFFFFFu); },
  };
  constexpr int kBatches = 5, kGood = 30;
  for (int b = 0; b < kBatches; ++b) {
    msg::TransitionBatch batch;
    for (int i = 0; i < kGood + static_cast<int>(bad.size()); ++i) {
      msg::Transition t;
      t.joint(0);
      const float x = 0.01f * static_cast<float>(i);
      t.state({0.2f + x, 1.0f - x, -x});
      t.action({2.0f + 0.1f * static_cast<float>(i % 10), 10.0f, 0.5f});
      t.reward(-0.01f * x);
      t.next_state({0.21f + x, 0.99f - x, -x});
      if (i >= kGood) bad[static_cast<std::size_t>(i - kGood)](t);
      batch.transitions().push_back(t);
    }
    batch_writer.publish(batch);
  }
  const std::uint64_t good = kBatches * kGood, rejected = kBatches * bad.size();
  // transition_batch is reliable (deploy/qos): every good one arrives.
  ASSERT_TRUE(wait_until(
      [&] {
        std::lock_guard<std::mutex> lock(mutex);
        return latest && latest->transitions_received() >= good;
      },
      10s))
      << learner.stderr_text();
  // learner_status.transitions_rejected (appended to LearnerStatus) counts the bad ones.
  EXPECT_TRUE(wait_until(
      [&] {
        std::lock_guard<std::mutex> lock(mutex);
        return latest && latest->transitions_rejected() >= rejected;
      },
      5s))
      << learner.stderr_text();
  std::this_thread::sleep_for(300ms);
  std::uint64_t status_rejected = 0;
  {
    std::lock_guard<std::mutex> lock(mutex);
    EXPECT_EQ(latest->transitions_received(), good) << "a bad transition was taken";
    EXPECT_EQ(latest->transitions_rejected(), rejected) << "learner_status.transitions_rejected";
    status_rejected = latest->transitions_rejected();
  }
  EXPECT_EQ(learner.signal_and_wait(SIGTERM, 10s), 0) << learner.stderr_text();
  const std::string log = learner.stderr_text();
  std::printf(
      "hostile transitions: %llu good and %llu bad sent; the learner took %llu, learner_status "
      "says %llu rejected\n",
      static_cast<unsigned long long>(good), static_cast<unsigned long long>(rejected),
      static_cast<unsigned long long>(good), static_cast<unsigned long long>(status_rejected));
  EXPECT_TRUE(has(log, "transitions rejected")) << log;
  EXPECT_TRUE(
      has(log, std::to_string(good) + " transitions (" + std::to_string(rejected) + " rejected"))
      << log;
}

// --- per-joint limits: command line, YAML, --print-config, errors --------------------------------

std::string write_file(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(HostileDds, PerJointLimitsPrintAndBadOnesExitTwoNamingTheKey) {
  const std::string dir = output_directory("per_joint_limits");
  const std::vector<std::string> base = {"--domain",
                                         std::to_string(kLimitsDomain),
                                         "--qos-file",
                                         qos_file(),
                                         "--notify-systemd",
                                         "false",
                                         "--rt",
                                         "off"};
  auto run = [&](std::vector<std::string> extra, std::string* err) {
    std::vector<std::string> args = base;
    args.insert(args.end(), extra.begin(), extra.end());
    return run_to_completion(EXO_CONTROLLER_EXE, args, err);
  };
  // run_to_completion's stdout (fault_process.cpp).
  auto printed = [] {
    std::ifstream in(std::string(EXO_BINARY_DIR) + "/fault_run_" + std::to_string(getpid()) +
                     ".stdout");
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  std::string err;
  // A list per joint on the command line; one value (every joint) and a list in YAML.
  EXPECT_EQ(
      run({"--plant", "hualex", "--torque-limit-nm", "60", "40", "60", "40", "--print-config"},
          &err),
      0)
      << err;
  std::string text = printed();
  EXPECT_TRUE(has(text, "\ntorque_limit_nm: [60.0, 40.0, 60.0, 40.0]\n")) << text;
  EXPECT_TRUE(has(text, "\njoint_min_rad: [-2.0]\n")) << text;  // the default: every joint
  const std::string one_value =
      write_file(dir, "one.yaml",
                 "plant: hualex\ntorque_limit_nm: 80.0\nvelocity_limit_rad_s: [10, 12, 10, 12]\n");
  EXPECT_EQ(run({"--config", one_value, "--print-config"}, &err), 0) << err;
  text = printed();
  EXPECT_TRUE(has(text, "\ntorque_limit_nm: [80.0]\n")) << text;
  EXPECT_TRUE(has(text, "\nvelocity_limit_rad_s: [10.0, 12.0, 10.0, 12.0]\n")) << text;

  struct Bad {
    std::vector<std::string> args;
    std::string names;  // the key the error line must name
  };
  const std::string three =
      write_file(dir, "three.yaml", "plant: hualex\ntorque_limit_nm: [1, 2, 3]\n");
  const std::string empty_list = write_file(dir, "empty.yaml", "velocity_limit_rad_s: []\n");
  const std::string inverted = write_file(dir, "inverted.yaml",
                                          "plant: hualex\njoint_min_rad: [-0.5, 0.0, -0.5, "
                                          "1.0]\njoint_max_rad: [2.1, 2.2, 2.1, 0.5]\n");
  const std::vector<Bad> cases = {
      {{"--plant", "1dof", "--torque-limit-nm", "10", "20"}, "torque_limit_nm"},
      {{"--plant", "hualex", "--velocity-limit-rad-s", "5", "6", "7"}, "velocity_limit_rad_s"},
      {{"--config", three}, "torque_limit_nm"},
      {{"--config", empty_list}, "velocity_limit_rad_s"},
      {{"--config", inverted}, "joint_min_rad"},
      {{"--plant", "hualex", "--torque-limit-nm", "10", "-1", "10", "10"}, "torque-limit-nm"},
  };
  for (const Bad& bad : cases) {
    std::string bad_err;
    std::string joined;
    for (const auto& a : bad.args) joined += a + " ";
    SCOPED_TRACE(joined);
    EXPECT_EQ(run(bad.args, &bad_err), 2) << bad_err;
    EXPECT_TRUE(has(bad_err, bad.names)) << bad_err;
    std::size_t errors = 0;
    for (std::size_t at = bad_err.find("level=error"); at != std::string::npos;
         at = bad_err.find("level=error", at + 1)) {
      ++errors;
    }
    // Either the parser's one line (no logger yet) or the runtime's start-up line and one error.
    EXPECT_LE(errors, 1U) << bad_err;
  }
}

}  // namespace
}  // namespace exo::fault_test
