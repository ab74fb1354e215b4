// exo-controller as a real process on a private DDS domain (170-173), the test playing its peers
// over DDS: the estimator (joint_state), the learner (policy_snapshot) and the gateway (it reads
// joint_command and controller_status). Asserted on what the controller publishes:
//   - no joint state for state_timeout_ms (20 ms): zero torque, disabled, for the last sample;
//     enabled again when states return;
//   - a snapshot with a bad checksum or the wrong state size for the plant (a joint-identity
//     policy on the rig) is counted in controller_status (policy_snapshots_rejected), logged with
//     the reason and not used: the policy in force stays;
//   - a restarted controller gets the newest policy at once (transient-local), never an older one;
//   - bad arguments: exit 2 with one line;
//   - the safety supervisor through the processes (domains 195-196): a real exo-estimator (1-DOF)
//     or exo-gait (HUALEX) SIGKILLed: passive (zero torque, enable off) within the 20 ms timeout
//     plus a stated margin, no enabled command until it is back, active / enabled again after its
//     restart; mode, reason and transitions in controller_status.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "dds/reader.hpp"
#include "dds/topics.hpp"
#include "dds/wait.hpp"
#include "support/scaled_waits.hpp"
#include "dds/writer.hpp"
#include "estimation/absolute_encoder.hpp"
#include "fault_process.hpp"
#include "learning/ddpg_agent.hpp"
#include "learning/policy_snapshot.hpp"
#include "learning/presets.hpp"

namespace exo::fault_test {
namespace {

using namespace std::chrono_literals;
namespace topics = dds::topics;
using Clock = std::chrono::steady_clock;

// One domain per test case: a controller left over from one case never meets the next.
constexpr std::uint32_t kWatchdogDomain = 170;
constexpr std::uint32_t kSnapshotDomain = 171;
constexpr std::uint32_t kRestartDomain = 172;
constexpr std::uint32_t kArgumentsDomain = 173;
constexpr std::uint32_t kEstimatorKillDomain = 195;
constexpr std::uint32_t kGaitKillDomain = 196;
constexpr std::uint32_t kFaultDomain = 197;

struct CommandRecord {
  std::uint64_t sample_index = 0;
  bool enable = false;
  double max_abs_torque = 0.0;  // over torque, sac_torque and pd_torque of every joint
  Clock::time_point received;
};

// The learner's side: a trained agent's snapshots (valid, versions > 0) and broken ones.
class SnapshotSource {
 public:
  SnapshotSource() : agent_(learning::ddpg_preset("1dof", 5)) { train(200); }
  // A valid blob of the current actor; its version is the agent's update count.
  std::vector<std::uint8_t> valid() { return agent_.snapshot(); }
  std::uint64_t version() const { return static_cast<std::uint64_t>(agent_.update_count()); }
  void train(int steps) {
    for (int i = 0; i < steps; ++i) {
      const double x = 0.01 * static_cast<double>(++step_);
      const Eigen::Vector3d state(0.3 * std::sin(x), 0.3 * std::cos(x), -0.3 * std::sin(x));
      const Eigen::VectorXd action = agent_.act(state, true);
      agent_.observe(state, action, -state[0] * state[0], state * 0.9);
      agent_.train(1);
    }
  }
  // The current actor with one weight byte flipped: the CRC-32 no longer matches.
  std::vector<std::uint8_t> bad_checksum() {
    std::vector<std::uint8_t> blob = valid();
    blob[blob.size() / 2] ^= 0x5A;
    return blob;
  }
  // A well-formed, correctly sealed snapshot of a network with 4 inputs: a joint-identity policy
  // (HUALEX's learner's), the wrong state size for the rig's controller (its learner's have 3).
  std::vector<std::uint8_t> wrong_shape() {
    learning::Mlp actor({4, 8, 3}, learning::Activation::kTanh);
    learning::DeterministicRng rng(3);
    actor.initialise(rng, 0.01);
    const auto& config = agent_.config();
    return learning::PolicySnapshot::encode(actor, Eigen::VectorXd::Ones(4), config.action_low, config.action_high,
                                            version() + 1000);
  }

 private:
  learning::DdpgAgent agent_;
  std::uint64_t step_ = 0;
};

// The estimator's side: joint states at ~1 kHz from a thread, while `streaming` is set.
class StateStream {
 public:
  explicit StateStream(dds::DdsContext& context) : writer_(context, topics::kJointState) {}
  ~StateStream() { stop(); }
  bool matched() { return exo::test::wait_for_matched(writer_, 1, 10s); }
  void start() {
    running_ = true;
    thread_ = std::thread([this] {
      msg::JointState st;
      st.joint_count(1);
      auto next = Clock::now();
      while (running_) {
        const std::uint64_t k = ++index_;
        st.sample_index(k);
        st.position()[0] = non_finite_ ? std::nan("") : 0.2 * std::sin(0.00628 * static_cast<double>(k));
        st.velocity()[0] = 1.2 * std::cos(0.00628 * static_cast<double>(k));
        writer_.publish(st);
        last_write_ns_ = Clock::now().time_since_epoch().count();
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
  // While set, every state's position is NaN (a corrupt estimator).
  void set_non_finite(bool on) { non_finite_ = on; }
  Clock::time_point last_write() const { return Clock::time_point(Clock::duration(last_write_ns_.load())); }

 private:
  dds::Writer<msg::JointState, msg::JointStatePubSubType> writer_;
  std::atomic<bool> running_{false}, non_finite_{false};
  std::atomic<std::uint64_t> index_{0};
  std::atomic<Clock::duration::rep> last_write_ns_{0};
  std::thread thread_;
};

CommandRecord to_command_record(const msg::JointCommand& c) {
  CommandRecord r;
  r.sample_index = c.sample_index();
  r.enable = c.enable();
  for (std::size_t j = 0; j < 4; ++j) {
    r.max_abs_torque = std::max({r.max_abs_torque, std::abs(c.torque()[j]),
                                 std::abs(c.sac_torque()[j]), std::abs(c.pd_torque()[j])});
  }
  return r;
}

// Every joint_command the controller publishes, as CommandRecords (what the gateway would get).
class CommandLog
    : public RecordingReader<msg::JointCommand, msg::JointCommandPubSubType, CommandRecord> {
 public:
  explicit CommandLog(dds::DdsContext& context)
      : RecordingReader(context, topics::kJointCommand.with_profile(dds::qos::kStream1kHzLog),
                        &to_command_record) {}
};

// The gateway's side: sensor frames at ~1 kHz from a thread (1 or 4 joints moving slowly, every
// node ok, plantar cells loaded heel and toe alternately per leg).
class SensorStream {
 public:
  SensorStream(dds::DdsContext& context, std::uint32_t joints) : writer_(context, topics::kSensorFrame), joints_(joints) {}
  ~SensorStream() { stop(); }
  bool matched(std::size_t readers) { return exo::test::wait_for_matched(writer_, readers, 10s); }
  void start() {
    running_ = true;
    thread_ = std::thread([this] {
      msg::SensorFrame frame;
      frame.joint_count(joints_);
      frame.node_ok_mask((1U << joints_) - 1U);
      auto next = Clock::now();
      while (running_) {
        const std::uint64_t k = ++index_;
        const double t = 0.001 * static_cast<double>(k);
        for (std::uint32_t j = 0; j < joints_; ++j) {
          frame.encoder_ticks()[j] = estimation::angle_to_ticks(0.3 + 0.1 * std::sin(6.28 * t + j),
                                                                estimation::kFeedbackTickBits);
        }
        const bool left_heel = static_cast<std::uint64_t>(t) % 2 == 0;
        frame.plantar_pressure({left_heel ? 3000.f : 300.f, left_heel ? 300.f : 3000.f,
                                left_heel ? 300.f : 3000.f, left_heel ? 3000.f : 300.f});
        frame.sample_index(k);
        writer_.publish(frame);
        next += 1ms;
        std::this_thread::sleep_until(next);
      }
    });
  }
  void stop() {
    running_ = false;
    if (thread_.joinable()) thread_.join();
  }

 private:
  dds::Writer<msg::SensorFrame, msg::SensorFramePubSubType> writer_;
  std::uint32_t joints_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> index_{0};
  std::thread thread_;
};

// The newest controller_status (fault_process.hpp).
class StatusWatch : public LatestReader<msg::ControllerStatus, msg::ControllerStatusPubSubType> {
 public:
  explicit StatusWatch(dds::DdsContext& context)
      : LatestReader(context, topics::kControllerStatus) {}
};

void publish_snapshot(dds::Writer<msg::PolicySnapshot, msg::PolicySnapshotPubSubType>& writer,
                      const std::vector<std::uint8_t>& blob, std::uint64_t version) {
  msg::PolicySnapshot snapshot;
  snapshot.version(version);
  snapshot.blob(blob);
  writer.publish(snapshot);
}

std::vector<std::string> controller_arguments(bool learning) {
  return {"--plant", "1dof", "--learning", learning ? "true" : "false", "--status-period-ms", "50",
          "--policy-timeout-s", "600", "--log-level", "debug"};
}

TEST(ControllerProcess, NoJointStateFor20MsCommandsZeroTorqueDisabledAndRecovers) {
  const std::string out = output_directory("controller_watchdog");
  ServiceProcess controller(EXO_CONTROLLER_EXE, controller_arguments(false), kWatchdogDomain, "watchdog",
                            out + "/controller");
  dds::DdsContext context(context_config(kWatchdogDomain, "watchdog", "controller-peers"));
  StateStream states(context);
  CommandLog command_log(context);
  ASSERT_TRUE(states.matched()) << controller.stderr_text();
  ASSERT_TRUE(command_log.matched()) << controller.stderr_text();

  // States until the controller answers one (discovery is per direction), then 1 s more.
  states.start();
  ASSERT_TRUE(command_log.wait_for(Clock::time_point{}, [](const CommandRecord& c) { return c.enable && c.sample_index > 0; },
                                   10s))
      << controller.stderr_text();
  std::this_thread::sleep_for(1s);
  states.stop();
  const Clock::time_point last_state = states.last_write();
  const std::uint64_t last_index = states.last_index();
  std::this_thread::sleep_for(400ms);  // silence: 20 watchdog periods
  states.start();  // the estimator is back
  ASSERT_TRUE(command_log.wait_for(
      last_state, [&](const CommandRecord& c) { return c.enable && c.sample_index > last_index; }, 5s))
      << controller.stderr_text();
  states.stop();

  const std::vector<CommandRecord> commands = command_log.copy();
  // The silence begins after the controller's answer to the last state it got (best effort: the
  // very last ones we sent may be lost) and ends with the first answer to a new state.
  const auto resumed = std::find_if(commands.begin(), commands.end(),
                                    [&](const CommandRecord& c) { return c.sample_index > last_index; });
  const auto last_answer = std::find_if(std::make_reverse_iterator(resumed), commands.rend(),
                                        [](const CommandRecord& c) { return c.enable; });
  ASSERT_NE(last_answer, commands.rend()) << "no enabled command before the silence";
  const std::uint64_t last_answered = last_answer->sample_index;
  EXPECT_LE(last_answered, last_index);
  EXPECT_GE(last_answered + 50, last_index) << "the controller fell far behind the states";
  ASSERT_NE(last_answer.base(), resumed) << "no command during the silence";
  // The disables name the last sample the controller had: the one it answered last (or, if that
  // answer was lost on its way to us, a later one we sent), never a newer one.
  const std::uint64_t disabled_for = last_answer.base()->sample_index;
  EXPECT_GE(disabled_for, last_answered);
  EXPECT_LE(disabled_for, last_index);
  std::size_t disabled = 0;
  for (auto it = last_answer.base(); it != resumed; ++it) {
    SCOPED_TRACE("command for sample " + std::to_string(it->sample_index));
    EXPECT_FALSE(it->enable) << "an enabled command during the silence";
    EXPECT_EQ(it->max_abs_torque, 0.0) << "torque while no joint state arrives";
    EXPECT_EQ(it->sample_index, disabled_for) << "every disable answers the same last sample";
    ++disabled;
  }
  // Not before the timeout: when the controller had our last state, its first disable comes 20 ms
  // or more after our write of it, less at most the moment between the state reaching it (inside
  // our write call: data-sharing) and our clock reading after the call. (When the last states
  // were lost its 20 ms started earlier; only reported then. Load only makes it later: no upper
  // bound is asserted.)
  const double first_disable_ms =
      std::chrono::duration<double, std::milli>(last_answer.base()->received - last_state).count();
  if (disabled_for == last_index) {
    EXPECT_GE(first_disable_ms, 19.5);
  }
  std::printf("first disabled command %.1f ms after our last joint state (sample %llu; the controller's last %llu); "
              "%zu disabled commands in 400 ms of silence\n",
              first_disable_ms,
              static_cast<unsigned long long>(last_index), static_cast<unsigned long long>(last_answered), disabled);
  // It keeps commanding disabled while the silence lasts (one per 20 ms: ~19 of them in 400 ms).
  EXPECT_GE(disabled, 5U);
  // Then the loop recovers: enabled commands for the new states.
  ASSERT_NE(resumed, commands.end());
  EXPECT_TRUE(commands.back().enable);

  EXPECT_EQ(controller.signal_and_wait(SIGTERM, 10s), 0) << controller.stderr_text();
  const std::string log = controller.stderr_text();
  // The configured timeout (20 ms) is what fired, after the last sample it had.
  EXPECT_NE(log.find("no joint state for 20 ms after sample " + std::to_string(disabled_for) + ": actuators disabled"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("actuators enabled"), std::string::npos) << log;
}

TEST(ControllerProcess, RejectedSnapshotsAreCountedInItsStatusAndNotUsed) {
  const std::string out = output_directory("controller_snapshots");
  ServiceProcess controller(EXO_CONTROLLER_EXE, controller_arguments(true), kSnapshotDomain, "snapshots",
                            out + "/controller");
  dds::DdsContext context(context_config(kSnapshotDomain, "snapshots", "controller-peers"));
  StateStream states(context);
  StatusWatch status(context);
  dds::Writer policy_writer(context, topics::kPolicySnapshot);
  ASSERT_TRUE(states.matched()) << controller.stderr_text();
  ASSERT_TRUE(exo::test::wait_for_matched(policy_writer, 1, 10s)) << controller.stderr_text();
  states.start();

  SnapshotSource learner;
  const std::uint64_t v_good = learner.version();
  ASSERT_GT(v_good, 0U);
  publish_snapshot(policy_writer, learner.valid(), v_good);
  auto st = status.wait_for(
      [&](const msg::ControllerStatus& s) { return s.policy_version() == v_good && s.policy_snapshots_accepted() == 1; },
      10s);
  ASSERT_TRUE(st) << controller.stderr_text();
  EXPECT_EQ(st->policy_source(), msg::POLICY_LEARNED);
  EXPECT_EQ(st->policy_snapshots_rejected(), 0U);

  // A newer snapshot whose checksum fails.
  learner.train(50);
  publish_snapshot(policy_writer, learner.bad_checksum(), learner.version());
  st = status.wait_for([&](const msg::ControllerStatus& s) { return s.policy_snapshots_rejected() == 1; }, 10s);
  ASSERT_TRUE(st) << controller.stderr_text();
  EXPECT_EQ(st->policy_version(), v_good) << "the corrupt snapshot must not be used";
  EXPECT_EQ(st->policy_snapshots_accepted(), 1U);
  EXPECT_EQ(st->policy_source(), msg::POLICY_LEARNED);

  // A sealed snapshot of the wrong state size for the rig (4 inputs: the joint's identity too).
  publish_snapshot(policy_writer, learner.wrong_shape(), learner.version() + 1000);
  st = status.wait_for([&](const msg::ControllerStatus& s) { return s.policy_snapshots_rejected() == 2; }, 10s);
  ASSERT_TRUE(st) << controller.stderr_text();
  EXPECT_EQ(st->policy_version(), v_good) << "the wrong-shape snapshot must not be used";
  EXPECT_EQ(st->policy_snapshots_accepted(), 1U);

  // And the next valid one is taken: the counters are live, the reader is not stuck.
  learner.train(50);
  const std::uint64_t v_next = learner.version();
  publish_snapshot(policy_writer, learner.valid(), v_next);
  st = status.wait_for([&](const msg::ControllerStatus& s) { return s.policy_version() == v_next; }, 10s);
  ASSERT_TRUE(st) << controller.stderr_text();
  EXPECT_EQ(st->policy_snapshots_accepted(), 2U);
  EXPECT_EQ(st->policy_snapshots_rejected(), 2U);
  states.stop();

  EXPECT_EQ(controller.signal_and_wait(SIGTERM, 10s), 0) << controller.stderr_text();
  const std::string log = controller.stderr_text();
  EXPECT_NE(log.find("policy snapshot rejected"), std::string::npos) << log;
  EXPECT_NE(log.find("the actor takes 4 inputs (the joint's state and identity), this controller's plant 3 inputs"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("2 rejected"), std::string::npos) << log;
}

TEST(ControllerProcess, ARestartedControllerGetsTheNewestPolicyAtOnce) {
  const std::string out = output_directory("controller_restart");
  dds::DdsContext context(context_config(kRestartDomain, "restart", "controller-peers"));
  StateStream states(context);
  StatusWatch status(context);
  dds::Writer policy_writer(context, topics::kPolicySnapshot);
  SnapshotSource learner;

  // Two policies before any controller exists: only the newest may arrive.
  const std::uint64_t v1 = learner.version();
  publish_snapshot(policy_writer, learner.valid(), v1);
  learner.train(50);
  const std::uint64_t v2 = learner.version();
  publish_snapshot(policy_writer, learner.valid(), v2);
  ASSERT_GT(v2, v1);
  states.start();
  {
    ServiceProcess first(EXO_CONTROLLER_EXE, controller_arguments(true), kRestartDomain, "restart", out + "/first");
    const auto st = status.wait_for([&](const msg::ControllerStatus& s) { return s.policy_source() == msg::POLICY_LEARNED; },
                                    15s);
    ASSERT_TRUE(st) << first.stderr_text();
    EXPECT_EQ(st->policy_version(), v2);
    EXPECT_EQ(st->policy_snapshots_accepted(), 1U) << "the older policy was delivered too";
    EXPECT_EQ(first.signal_and_wait(SIGKILL, 10s), -SIGKILL);
  }
  // While it is down the learner moves on.
  learner.train(50);
  const std::uint64_t v3 = learner.version();
  publish_snapshot(policy_writer, learner.valid(), v3);
  std::this_thread::sleep_for(200ms);  // anything the killed one sent is in by now
  status.forget();

  const auto restarted_at = Clock::now();
  ServiceProcess second(EXO_CONTROLLER_EXE, controller_arguments(true), kRestartDomain, "restart", out + "/second");
  // The first status that runs a learned policy runs the newest one.
  const auto st = status.wait_for([&](const msg::ControllerStatus& s) { return s.policy_source() == msg::POLICY_LEARNED; },
                                  15s);
  ASSERT_TRUE(st) << second.stderr_text();
  EXPECT_EQ(st->policy_version(), v3);
  EXPECT_EQ(st->policy_snapshots_accepted(), 1U);
  std::printf("restarted controller ran policy v%llu %.0f ms after its start\n",
              static_cast<unsigned long long>(st->policy_version()),
              std::chrono::duration<double, std::milli>(Clock::now() - restarted_at).count());
  states.stop();
  EXPECT_EQ(second.signal_and_wait(SIGTERM, 10s), 0) << second.stderr_text();
}

// The documented bound on the time from a peer's death to the controller's first passive command:
// the 20 ms timeout (joint state, or gait phase on HUALEX), plus 1 ms for the last message the
// peer got out before the kill, plus 14 ms for the controller's wake-up and the command's DDS hop
// on a loaded 2-vCPU machine (measured: see the printout and the README's fault table).
constexpr double kPassiveBoundMs = 35.0;

// The controller (already running, its peers' streams flowing) answers enabled and active; the
// peer is SIGKILLed: within kPassiveBoundMs every command is disabled with zero torque (SAC, PD),
// none is enabled until the peer is back, the status says passive with `reason`; the peer is
// restarted: enabled commands and an active status again.
void expect_passive_while_peer_is_down(ServiceProcess& controller, std::unique_ptr<ServiceProcess>& peer,
                                       const std::function<std::unique_ptr<ServiceProcess>(const std::string&)>& start_peer,
                                       CommandLog& commands, StatusWatch& status, const std::string& reason) {
  ASSERT_TRUE(commands.wait_for(Clock::time_point{}, [](const CommandRecord& c) { return c.enable; }, 20s))
      << controller.stderr_text() << peer->stderr_text();
  auto st = status.wait_for([](const msg::ControllerStatus& s) { return s.safety_mode() == msg::SAFETY_ACTIVE; }, 10s);
  ASSERT_TRUE(st) << controller.stderr_text();
  EXPECT_EQ(st->safety_reason(), "");
  const std::uint64_t transitions_before = st->safety_transitions();
  std::this_thread::sleep_for(500ms);

  const Clock::time_point killed = Clock::now();
  EXPECT_EQ(peer->signal_and_wait(SIGKILL, 5s), -SIGKILL);
  std::this_thread::sleep_for(400ms);
  status.forget();
  st = status.wait_for([](const msg::ControllerStatus& s) { return s.safety_mode() == msg::SAFETY_PASSIVE; }, 5s);
  ASSERT_TRUE(st) << controller.stderr_text();
  EXPECT_EQ(st->safety_reason(), reason);
  EXPECT_GT(st->safety_transitions(), transitions_before);

  const Clock::time_point restarted = Clock::now();
  peer = start_peer("restarted");
  ASSERT_TRUE(commands.wait_for(restarted, [](const CommandRecord& c) { return c.enable; }, 20s))
      << controller.stderr_text() << peer->stderr_text();
  const Clock::time_point enabled_again = Clock::now();
  status.forget();
  st = status.wait_for([](const msg::ControllerStatus& s) { return s.safety_mode() == msg::SAFETY_ACTIVE; }, 10s);
  ASSERT_TRUE(st) << controller.stderr_text();

  const std::vector<CommandRecord> all = commands.copy();
  const auto first_passive = std::find_if(all.begin(), all.end(), [&](const CommandRecord& c) {
    return c.received >= killed && !c.enable;
  });
  ASSERT_NE(first_passive, all.end()) << "no disabled command after the kill";
  const double to_passive_ms = std::chrono::duration<double, std::milli>(first_passive->received - killed).count();
  std::size_t enabled_before_passive = 0, while_down = 0, enabled_while_down = 0, torque_while_down = 0;
  for (const auto& c : all) {
    if (c.received >= killed && c.received < first_passive->received) enabled_before_passive += c.enable;
    if (c.received < first_passive->received || c.received >= restarted) continue;
    ++while_down;
    enabled_while_down += c.enable;
    torque_while_down += c.max_abs_torque != 0.0;
  }
  std::printf("peer SIGKILLed: first passive command %.1f ms later (bound %.0f ms), %zu enabled commands "
              "before it (answers to what the controller had), %zu commands while down: %zu enabled, %zu with "
              "torque; enabled again %.0f ms after the restart (process start and discovery)\n",
              to_passive_ms, kPassiveBoundMs, enabled_before_passive, while_down, enabled_while_down,
              torque_while_down, std::chrono::duration<double, std::milli>(enabled_again - restarted).count());
  EXPECT_LE(to_passive_ms, kPassiveBoundMs);
  EXPECT_GT(while_down, 0U);
  EXPECT_EQ(enabled_while_down, 0U);
  EXPECT_EQ(torque_while_down, 0U);
}

// The test plays the gateway (sensor frames of `joints` joints to `sensor_readers` services) and
// reads what the controller publishes; expect_passive_while_peer_is_down; the controller stops
// with SIGTERM, exit 0.
void run_peer_kill(std::uint32_t domain, const std::string& suite, std::uint32_t joints, std::size_t sensor_readers,
                   ServiceProcess& controller, std::unique_ptr<ServiceProcess>& peer,
                   const std::function<std::unique_ptr<ServiceProcess>(const std::string&)>& start_peer,
                   const std::string& reason) {
  dds::DdsContext context(context_config(domain, suite, "controller-peers"));
  SensorStream sensors(context, joints);
  CommandLog commands(context);
  StatusWatch status(context);
  ASSERT_TRUE(sensors.matched(sensor_readers)) << peer->stderr_text();
  ASSERT_TRUE(commands.matched()) << controller.stderr_text();
  sensors.start();
  expect_passive_while_peer_is_down(controller, peer, start_peer, commands, status, reason);
  sensors.stop();
  EXPECT_EQ(controller.signal_and_wait(SIGTERM, 10s), 0) << controller.stderr_text();
}

TEST(ControllerProcess, EstimatorKilledThePassiveControllerRecoversWhenItIsBack) {
  const std::string out = output_directory("controller_estimator_kill");
  auto start_estimator = [&](const std::string& stem) {
    return std::make_unique<ServiceProcess>(EXO_ESTIMATOR_EXE, std::vector<std::string>{"--joints", "1"},
                                            kEstimatorKillDomain, "estimator_kill", out + "/estimator_" + stem);
  };
  ServiceProcess controller(EXO_CONTROLLER_EXE, controller_arguments(true), kEstimatorKillDomain, "estimator_kill",
                            out + "/controller");
  std::unique_ptr<ServiceProcess> estimator = start_estimator("first");
  run_peer_kill(kEstimatorKillDomain, "estimator_kill", 1, 1, controller, estimator, start_estimator,
                "no joint state within the state timeout");
  EXPECT_NE(controller.stderr_text().find("safety: passive at sample"), std::string::npos) << controller.stderr_text();
}

TEST(ControllerProcess, GaitClassifierKilledTheHualexControllerIsPassiveUntilItIsBack) {
  const std::string out = output_directory("controller_gait_kill");
  auto start_gait = [&](const std::string& stem) {
    return std::make_unique<ServiceProcess>(EXO_GAIT_EXE, std::vector<std::string>{"--joints", "4"}, kGaitKillDomain,
                                            "gait_kill", out + "/gait_" + stem);
  };
  std::vector<std::string> arguments = controller_arguments(true);
  arguments[1] = "hualex";
  ServiceProcess controller(EXO_CONTROLLER_EXE, arguments, kGaitKillDomain, "gait_kill", out + "/controller");
  ServiceProcess estimator(EXO_ESTIMATOR_EXE, {"--joints", "4"}, kGaitKillDomain, "gait_kill", out + "/estimator");
  std::unique_ptr<ServiceProcess> gait = start_gait("first");
  run_peer_kill(kGaitKillDomain, "gait_kill", 4, 2, controller, gait, start_gait, "no gait phase within the gait timeout");
  EXPECT_TRUE(estimator.running()) << estimator.stderr_text();
}

// Non-finite joint states persisting for fault_persistence_ms (20) are a fault: disabled, zero
// torque, status fault with the reason; 500 ms of good states clear it (fault_clear_ms), not fewer.
TEST(ControllerProcess, NonFiniteStatesPersistingAreAFaultClearedByGoodStates) {
  const std::string out = output_directory("controller_fault");
  ServiceProcess controller(EXO_CONTROLLER_EXE, controller_arguments(true), kFaultDomain, "fault", out + "/controller");
  dds::DdsContext context(context_config(kFaultDomain, "fault", "controller-peers"));
  StateStream states(context);
  CommandLog commands(context);
  StatusWatch status(context);
  ASSERT_TRUE(states.matched()) << controller.stderr_text();
  ASSERT_TRUE(commands.matched()) << controller.stderr_text();
  states.start();
  ASSERT_TRUE(status.wait_for([](const msg::ControllerStatus& s) { return s.safety_mode() == msg::SAFETY_ACTIVE; }, 10s))
      << controller.stderr_text();

  states.set_non_finite(true);
  const Clock::time_point poisoned = Clock::now();
  std::this_thread::sleep_for(200ms);
  states.set_non_finite(false);
  const Clock::time_point healed = Clock::now();
  // The stream may send one more bad state after this index; every later one is good.
  const std::uint64_t healed_index = states.last_index();
  status.forget();
  auto st = status.wait_for([](const msg::ControllerStatus& s) { return s.safety_mode() == msg::SAFETY_FAULT; }, 2s);
  ASSERT_TRUE(st) << "no fault while good states came for 400 ms: " << controller.stderr_text();
  EXPECT_EQ(st->safety_reason(), "non-finite joint state");
  ASSERT_TRUE(status.wait_for([](const msg::ControllerStatus& s) { return s.safety_mode() == msg::SAFETY_ACTIVE; }, 5s))
      << controller.stderr_text();

  // From the first disabled command after the poison on: disabled with zero torque until the
  // fault cleared, i.e. for at least fault_clear_ms (500) good states after the last bad one (by
  // sample index: the stream may catch up in bursts on a loaded machine).
  const auto all = commands.copy();
  const auto first_disabled = std::find_if(all.begin(), all.end(), [&](const CommandRecord& c) {
    return c.received >= poisoned && !c.enable;
  });
  ASSERT_NE(first_disabled, all.end());
  const auto enabled_again = std::find_if(first_disabled, all.end(), [](const CommandRecord& c) { return c.enable; });
  ASSERT_NE(enabled_again, all.end());
  for (auto it = first_disabled; it != enabled_again; ++it) EXPECT_EQ(it->max_abs_torque, 0.0);
  const double disabled_after_heal_ms =
      std::chrono::duration<double, std::milli>(enabled_again->received - healed).count();
  std::printf("non-finite states for 200 ms: first disabled command %.1f ms after the first, enabled again %.0f ms "
              "after the last (fault_clear_ms 500)\n",
              std::chrono::duration<double, std::milli>(first_disabled->received - poisoned).count(),
              disabled_after_heal_ms);
  EXPECT_GE(enabled_again->sample_index, healed_index + 500) << "the fault cleared before 500 good states";
  states.stop();
  EXPECT_EQ(controller.signal_and_wait(SIGTERM, 10s), 0) << controller.stderr_text();
  EXPECT_NE(controller.stderr_text().find("safety: fault at sample"), std::string::npos) << controller.stderr_text();
}

TEST(ControllerProcess, BadArgumentsExitTwoWithOneLine) {
  const std::vector<std::string> base = {"--domain", std::to_string(kArgumentsDomain), "--qos-file", qos_file(),
                                         "--notify-systemd", "false", "--rt", "off"};
  // Rejected by the parser: nothing else on stderr.
  const std::vector<std::vector<std::string>> cases = {
      {"--plant", "3dof"},           {"--state-timeout-ms", "-1"}, {"--alpha", "0.5"},
      {"--status-period-ms", "abc"}, {"--no-such-option"},         {"--config", "/nonexistent/controller.yaml"},
  };
  for (const auto& bad : cases) {
    std::vector<std::string> args = base;
    args.insert(args.end(), bad.begin(), bad.end());
    std::string err;
    SCOPED_TRACE(bad[0] + (bad.size() > 1 ? " " + bad[1] : ""));
    EXPECT_EQ(run_to_completion(EXO_CONTROLLER_EXE, args, &err), 2) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_NE(err.find(bad[0]), std::string::npos) << err;
  }
  // Passes the parser, refused while the control law is built (before any DDS participant): the
  // start-up line of the node runtime, then one error line with the reason.
  std::vector<std::string> args = base;
  args.insert(args.end(), {"--plant", "hualex", "--deploy-dir", "/nonexistent"});
  std::string err;
  EXPECT_EQ(run_to_completion(EXO_CONTROLLER_EXE, args, &err), 2) << err;
  std::size_t errors = 0;
  for (std::size_t at = err.find("level=error"); at != std::string::npos; at = err.find("level=error", at + 1)) ++errors;
  EXPECT_EQ(errors, 1U) << err;
  EXPECT_NE(err.find("/nonexistent"), std::string::npos) << err;
  // Weights each in range but both 0: no reward to learn from, refused by the same check as the
  // core's, naming the keys.
  args = base;
  args.insert(args.end(), {"--reward-k1", "0", "--reward-k2", "0"});
  err.clear();
  EXPECT_EQ(run_to_completion(EXO_CONTROLLER_EXE, args, &err), 2) << err;
  EXPECT_NE(err.find("reward_k1"), std::string::npos) << err;
  EXPECT_NE(err.find("both 0"), std::string::npos) << err;
}

}  // namespace
}  // namespace exo::fault_test
