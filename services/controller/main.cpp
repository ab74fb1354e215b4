// exo-controller: the 1 kHz multi-controller as a DDS service. Reacts to every JointState, runs
// the control law with the gains in force, evaluates the newest valid policy snapshot at the RL
// rate, and publishes JointCommand; transitions go to the learner in batches from another thread,
// so the control thread never waits on the learner or the network.
//
// Threads and hand-overs (common/rt; nothing on the control thread locks, allocates or frees):
//   DDS listener  joint_state     -> rt::Mailbox<StateSample>      -> control loop (waits <= 20 ms)
//   DDS listener  gait_phase      -> rt::Mailbox<GaitInput>        -> control loop (newest)
//                                 -> rt::SampleIndexRing<GaitInput> -> control loop (lock-step)
//   DDS listener  sim_truth       -> rt::SampleIndexRing<TruthInput> -> control loop (reward)
//   DDS listener  policy_snapshot -> PolicyHandover (decode there)  -> control loop (pointer)
//   control loop  transitions     -> TransitionQueue (rt::SpscRing) -> publisher thread (batches)
//   control loop  events          -> RtEventLog (rt::SpscRing)      -> publisher thread (logs)
//   control loop  heartbeat       -> LoopHeartbeat (atomic)         -> publisher thread (watchdog)
//
// Real time (--rt, service/realtime_setup.hpp): the control loop is the main thread, SCHED_FIFO
// at --rt-priority (default 50) when permitted, like the DDS threads created after it; the
// publisher thread runs SCHED_OTHER. The loop neither logs nor calls into systemd: its events go
// through the ring, its liveness through the heartbeat. --count-allocations counts the heap
// allocations of the loop thread from its 1000th command on (1 s of the loop: every allocation
// that warms up the normal cycle -- the first writes, takes and core steps -- is behind it) and
// reports them in controller_status and the final summary line (the call stacks of the first
// few, if any, follow that line).
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <thread>

#include "can/protocol.hpp"
#include "controller/controller_core.hpp"
#include "controller/default_gains.hpp"
#include "controller/law_factory.hpp"
#include "controller/snapshot_policy_agent.hpp"
#include "controller_main.hpp"
#include "dds/topics.hpp"
#include "learning/presets.hpp"
#include "loop_timing.hpp"
#include "policy_handover.hpp"
#include "rig/one_dof_plant.hpp"
#include "rt/allocation_counter.hpp"
#include "rt/mailbox.hpp"
#include "rt/realtime.hpp"
#include "rt/sample_index_ring.hpp"
#include "service/loop_heartbeat.hpp"
#include "service/node.hpp"
#include "service/option_checks.hpp"
#include "service/rt_event_log.hpp"
#include "state_watchdog.hpp"
#include "transition_queue.hpp"

namespace {

using namespace exo;

// The policy the control loop runs, its version and state in one word (version << 8 | state) that
// the loop stores once per cycle: the status thread's one load then never pairs one cycle's version
// with another's state (two atomics did: a status with the new snapshot's version but "default
// gains", seen once in the ASan tree). 56 bits of version: an update every millisecond for two
// million years.
constexpr uint64_t pack_policy(uint64_t version, controller::PolicyState state) {
  return version << 8 | static_cast<uint8_t>(state);
}
constexpr uint64_t policy_version_of(uint64_t word) { return word >> 8; }
constexpr controller::PolicyState policy_state_of(uint64_t word) {
  return static_cast<controller::PolicyState>(word & 0xFF);
}
static_assert(policy_version_of(pack_policy(123456789, controller::PolicyState::kStale)) ==
              123456789);
static_assert(policy_state_of(pack_policy(123456789, controller::PolicyState::kStale)) ==
              controller::PolicyState::kStale);

struct Settings {
  std::string plant = "1dof";
  std::string pilot = "sine";  // 1dof: the rig's reference motion (the prediction th_d)
  double amplitude = 0.5, frequency = 1.0;
  double alpha = controller::kServiceDefaultGains.alpha, p = controller::kServiceDefaultGains.p,
         d = controller::kServiceDefaultGains.d;  // default (conservative) gains
  bool learning = true;
  double policy_timeout_s = 5.0;
  double state_timeout_ms = 20.0;
  int batch_period_ms = 100;
  int status_period_ms = 1000;
  std::string mode = "realtime";  // realtime | lockstep (timing statistics only in realtime)
  double reward_k1 = controller::kPaperRewardK1, reward_k2 = controller::kPaperRewardK2;
  // prediction | skip | auto. Default prediction: in the simulated cluster most samples' truth can
  // fail to match (README, "HUALEX"), and skip then leaves the learner almost no transitions.
  std::string reward_without_truth = "prediction";
  double exploration_std = -1;  // < 0: the learner preset's (learning::ddpg_preset)
  uint64_t seed = 1;
  std::string hualex_pilot = "B";
  std::string terrain = "flat";
  std::string deploy_dir;
  bool count_allocations = false;
  // Safety supervisor (common/controller/safety_supervisor.hpp). The per-joint limits take one
  // value (every joint) or one per joint in the order of common.idl (per_joint()). 0: the
  // plant's (1dof: 100 N m, 20 N m per ms; hualex: from its hydraulic actuators,
  // controller::hualex_safety_limits).
  std::vector<double> torque_limit_nm{0.0};
  double torque_rate_limit_nm_per_s = 0.0;
  std::vector<double> joint_min_rad{-2.0}, joint_max_rad{2.0};
  double soft_stop_margin_rad = 0.05;
  std::vector<double> velocity_limit_rad_s{15.0};
  double range_fault_margin_rad = 0.2;
  int fault_persistence_ms = 20;
  int fault_clear_ms = 500;
  double gait_timeout_ms = 20.0;  // hualex, realtime only
  std::string stability_check = "auto";  // auto (1dof: enforce, hualex: report) | enforce | report
  double stability_margin_min = 0.0;
};

// The joints of a plant, in the order of common.idl.
const char* joint_names(int joints) {
  return joints == 1 ? "the rig's joint" : "left hip, left knee, right hip, right knee";
}

// A per-joint limit: one value for every joint, or one per joint. Throws ConfigError naming the
// key otherwise.
std::array<double, controller::kMaxJoints> per_joint(const char* key, const std::vector<double>& values, int joints) {
  if (values.size() != 1 && values.size() != static_cast<size_t>(joints)) {
    throw service::ConfigError(std::string("config key '") + key + "': " + std::to_string(values.size()) +
                               " values, expected 1 (every joint) or " + std::to_string(joints) + " (" +
                               joint_names(joints) + ")");
  }
  std::array<double, controller::kMaxJoints> out{};
  for (size_t j = 0; j < out.size(); ++j) out[j] = values[std::min(j, values.size() - 1)];
  return out;
}

// A joint state the control loop must not see: null when it may (non-finite values go on to the
// supervisor, which commands zero torque for them and latches a fault when they persist).
// `joints`: the controller's. A stamp more than kFutureStampLimit_ns ahead of this host's
// CLOCK_MONOTONIC (the estimator runs on the same host: the 1 kHz path) is a broken peer.
constexpr uint64_t kFutureStampLimit_ns = 1'000'000'000ULL;
const char* joint_state_problem(const msg::JointState& st, int joints, uint64_t now_ns) {
  if (st.joint_count() != static_cast<uint32_t>(joints)) return "joint_count is not the controller's";
  if (st.header().stamp_ns() > now_ns + kFutureStampLimit_ns) return "stamped more than 1 s in the future";
  return nullptr;
}

// A gait phase the control loop must not see: null when it may.
const char* gait_phase_problem(const msg::GaitPhase& g) {
  auto leg_ok = [](msg::LegPhase p) {
    return p == msg::PHASE_UNKNOWN || p == msg::PHASE_STANCE || p == msg::PHASE_SWING;
  };
  if (!leg_ok(g.left()) || !leg_ok(g.right())) return "unknown leg phase";
  auto progress_ok = [](double p) { return p >= 0.0 && p < 1.0; };  // false for NaN
  if (!progress_ok(g.left_progress()) || !progress_ok(g.right_progress())) return "progress not in [0, 1)";
  // The classifier measures stride periods of 0.3-4 s only (<= 3.3 Hz, gait_phase_classifier.hpp);
  // 0 while unknown.
  auto frequency_ok = [](double f) { return f >= 0.0 && f <= 5.0; };
  if (!frequency_ok(g.left_cycle_frequency_hz()) || !frequency_ok(g.right_cycle_frequency_hz())) {
    return "cycle frequency not in [0, 5] Hz";
  }
  return nullptr;
}

// Logs the 1st, 2nd, 4th, 8th, ... rejection of a kind (a flood of bad samples must not flood the log).
bool log_this_rejection(uint64_t count) { return (count & (count - 1)) == 0; }

// Allocation counting starts after this many commands: 1 s of the 1 kHz loop.
constexpr std::uint64_t kCountAllocationsAfterCommands = 1000;

// What the control loop has to say, logged by the publisher thread (RtEventLog).
struct ControlLoopEvent {
  enum class Kind : std::uint8_t { kStateLost, kStateResumed, kGaitNotMatched, kSafetyMode };
  Kind kind = Kind::kStateLost;
  std::uint64_t sample_index = 0;
  double timeout_ms = 0.0;
  controller::SafetyMode mode = controller::SafetyMode::kPassive;  // kSafetyMode
  controller::SafetyReason reason = controller::SafetyReason::kNone;
};

void log_control_loop_event(spdlog::logger& log, const ControlLoopEvent& e) {
  switch (e.kind) {
    case ControlLoopEvent::Kind::kStateLost:
      log.warn("no joint state for {} ms after sample {}: actuators disabled", e.timeout_ms,
               e.sample_index);
      break;
    case ControlLoopEvent::Kind::kStateResumed:
      log.info("joint states back at sample {}: actuators enabled", e.sample_index);
      break;
    case ControlLoopEvent::Kind::kGaitNotMatched:
      log.warn("lock-step: no gait phase for sample {}; using the newest (first of such samples)",
               e.sample_index);
      break;
    case ControlLoopEvent::Kind::kSafetyMode:
      if (e.mode == controller::SafetyMode::kActive) {
        log.info("safety: active at sample {}", e.sample_index);
      } else {
        log.warn("safety: {} at sample {}: {}", controller::to_string(e.mode), e.sample_index,
                 controller::to_string(e.reason));
      }
      break;
  }
}

namespace topics = dds::topics;

// A joint state as the control loop needs it, converted on the DDS thread (trivially copyable:
// the mailbox copies it without allocating).
struct StateSample {
  controller::JointStateInput input;
  uint64_t stamp_ns = 0;
};

StateSample to_state_sample(const msg::JointState& st, int joints) {
  StateSample s;
  s.input.sample_index = st.sample_index();
  s.input.joint_count = joints;
  for (int j = 0; j < joints; ++j) {
    const auto k = static_cast<size_t>(j);
    s.input.joints[k] = {st.position()[k], st.velocity()[k], st.acceleration()[k]};
  }
  s.stamp_ns = st.header().stamp_ns();
  return s;
}

// A gait phase with the time it arrived here (the supervisor's gait timeout).
struct GaitSample {
  controller::GaitInput input;
  uint64_t received_ns = 0;
};

msg::SafetyMode to_message(controller::SafetyMode mode) {
  switch (mode) {
    case controller::SafetyMode::kActive:
      return msg::SAFETY_ACTIVE;
    case controller::SafetyMode::kDegraded:
      return msg::SAFETY_DEGRADED;
    case controller::SafetyMode::kPassive:
      return msg::SAFETY_PASSIVE;
    case controller::SafetyMode::kFault:
      break;
  }
  return msg::SAFETY_FAULT;
}

controller::GaitInput to_gait_input(const msg::GaitPhase& g) {
  auto phase = [](msg::LegPhase ph) {
    return ph == msg::PHASE_STANCE ? controller::LegPhaseInput::kStance
           : ph == msg::PHASE_SWING ? controller::LegPhaseInput::kSwing
                                    : controller::LegPhaseInput::kUnknown;
  };
  controller::GaitInput gait;
  gait.valid = true;
  gait.phase = {phase(g.left()), phase(g.right())};
  gait.progress = {g.left_progress(), g.right_progress()};
  gait.progress_valid = {g.left_progress_valid(), g.right_progress_valid()};
  gait.cycle_frequency_hz = {g.left_cycle_frequency_hz(), g.right_cycle_frequency_hz()};
  gait.load_fraction = {g.left_load_fraction(), g.right_load_fraction()};
  return gait;
}

controller::TruthInput to_truth_input(const msg::SimTruth& t) {
  controller::TruthInput truth;
  truth.valid = true;
  truth.sample_index = t.sample_index();
  for (size_t j = 0; j < controller::kMaxJoints; ++j) {
    truth.pilot_position[j] = t.pilot_position()[j];
    truth.pilot_velocity[j] = t.pilot_velocity()[j];
    truth.exo_position[j] = t.exo_position()[j];
    truth.exo_velocity[j] = t.exo_velocity()[j];
  }
  return truth;
}

void to_message(const controller::ControllerStepOutput& out, int joints, msg::JointCommand& command) {
  command.joint_count(static_cast<uint32_t>(joints));
  for (size_t j = 0; j < controller::kMaxJoints; ++j) {
    command.torque()[j] = out.torques.torque[j];
    command.sac_torque()[j] = out.torques.sac[j];
    command.pd_torque()[j] = out.torques.pd[j];
    command.gains()[j].alpha(out.gains[j].alpha);
    command.gains()[j].p(out.gains[j].p);
    command.gains()[j].d(out.gains[j].d);
  }
  command.enable(out.enable);
}

void to_message(const controller::TransitionRecord& rec, msg::Transition& t) {
  // The wire carries floats.
  auto to_float = [](const std::array<double, 3>& v) {
    return std::array<float, 3>{static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
  };
  t.joint(rec.joint);
  t.state(to_float(rec.state));
  t.action(to_float(rec.action));
  t.reward(static_cast<float>(rec.reward));
  t.next_state(to_float(rec.next_state));
}

}  // namespace

int exo::services::controller_main(int argc, char** argv) {
  service::ServiceOptions options("exo-controller",
                                  "1 kHz multi-controller (SAC + PD) with learned coefficients");
  Settings s;
  options.add("plant", s.plant, "1dof | hualex")->check(CLI::IsMember({"1dof", "hualex"}));
  options.add("pilot", s.pilot, "1dof reference motion: sine | variable")
      ->check(CLI::IsMember({"sine", "variable"}));
  options.add("amplitude", s.amplitude, "1dof reference amplitude, rad")->check(service::non_negative());
  options.add("frequency", s.frequency, "1dof reference frequency, Hz")->check(service::positive());
  options.add("alpha", s.alpha, "default alpha (used without a valid policy), >= 1")
      ->check(service::at_least(1.0));
  options.add("p", s.p, "default P, N m/rad")->check(service::non_negative());
  options.add("d", s.d, "default D, N m s/rad")->check(service::non_negative());
  options.add("learning", s.learning, "evaluate policies, explore and publish transitions");
  options.add("policy_timeout_s", s.policy_timeout_s, "a policy not refreshed for this long is stale")
      ->check(service::positive());
  options.add("state_timeout_ms", s.state_timeout_ms, "no joint state for this long: disable the actuators")
      ->check(service::positive());
  options.add("batch_period_ms", s.batch_period_ms, "transition batch period")->check(CLI::Range(1, 60000));
  options.add("status_period_ms", s.status_period_ms, "status period")->check(CLI::Range(10, 3600000));
  options.add("mode", s.mode, "realtime | lockstep")->check(CLI::IsMember({"realtime", "lockstep"}));
  options.add("reward_k1", s.reward_k1, "reward weight of e^2")->check(service::non_negative());
  options.add("reward_k2", s.reward_k2, "reward weight of e'^2 (with reward_k1 not both 0)")
      ->check(service::non_negative());
  options
      .add("reward_without_truth", s.reward_without_truth,
           "a sample without truth (sim_truth): prediction (reward from th_d - th_e) | skip (left "
           "out of the RL step's reward) | auto (skip once any truth arrived)")
      ->check(CLI::IsMember({"auto", "prediction", "skip"}));
  options.add(
      "exploration_std", s.exploration_std,
      "initial exploration noise (unit action box; < 0: the learner preset's, whose decay and "
      "correlation are always used)");
  options.add("seed", s.seed, "exploration seed");
  options.add("hualex_pilot", s.hualex_pilot, "HUALEX pilot A | B | C (sets the adjustable links)")
      ->check(CLI::IsMember({"A", "B", "C"}));
  options.add("terrain", s.terrain, "HUALEX terrain: flat | slope | stairs (selects the DMPs)")
      ->check(CLI::IsMember({"flat", "slope", "stairs"}));
  options.add("deploy_dir", s.deploy_dir, "folder with models/hualex.urdf and data/ (default: found)");
  options.add("count_allocations", s.count_allocations,
              "count heap allocations of the 1 kHz loop thread from its 1000th command on (in "
              "controller_status and the final summary; must stay 0)");
  options.add("torque_limit_nm", s.torque_limit_nm,
              "safety: |torque| limit, N m: one value (every joint) or one per joint (hualex: left hip, "
              "left knee, right hip, right knee); 0: the plant's (hualex: per joint from its hydraulic "
              "actuator)")
      ->check(service::non_negative());
  options.add("torque_rate_limit_nm_per_s", s.torque_rate_limit_nm_per_s,
              "safety: |torque change| limit, N m/s, ramps from 0 after passive (0: the plant's; "
              "hualex: its hydraulic actuators' fastest)")
      ->check(service::non_negative());
  options.add("joint_min_rad", s.joint_min_rad, "safety: joint range, lower end, rad (one value or one per joint)");
  options.add("joint_max_rad", s.joint_max_rad, "safety: joint range, upper end, rad (one value or one per joint)");
  options.add("soft_stop_margin_rad", s.soft_stop_margin_rad,
              "safety: this close to a range end, torque pushing outward is cut")
      ->check(service::non_negative());
  options.add("velocity_limit_rad_s", s.velocity_limit_rad_s,
              "safety: faster than this, rad/s, torque accelerating the joint further is cut (one value "
              "or one per joint)")
      ->check(service::positive());
  options.add("range_fault_margin_rad", s.range_fault_margin_rad,
              "safety: beyond the range by this (or faster than 1.5 x the velocity limit), "
              "persisting: fault")
      ->check(service::non_negative());
  options.add("fault_persistence_ms", s.fault_persistence_ms,
              "safety: a non-finite, out-of-range or too fast state for this long: fault")
      ->check(CLI::Range(1, 60000));
  options.add("fault_clear_ms", s.fault_clear_ms, "safety: good states for this long clear a fault")
      ->check(CLI::Range(1, 3600000));
  options.add("gait_timeout_ms", s.gait_timeout_ms,
              "safety (hualex, realtime): no gait phase for this long: passive")
      ->check(service::positive());
  options.add("stability_check", s.stability_check,
              "small-gain check of the chosen gains: auto (1dof enforce, hualex report) | enforce "
              "(violated: default gains) | project (violated: the gains nearest the choice, on the "
              "way from the defaults, that pass) | report")
      ->check(CLI::IsMember({"auto", "enforce", "project", "report"}));
  options.add("stability_margin_min", s.stability_margin_min,
              "the small-gain margin below which the check is violated");
  return service::run_node(options, argc, argv, [&](service::Node& node) {
    auto& log = node.log();
    controller::ControllerCoreConfig core_config;
    core_config.default_gains = controller::ControllerCoreConfig::uniform_gains({s.alpha, s.p, s.d});
    core_config.reward_k1 = s.reward_k1;
    core_config.reward_k2 = s.reward_k2;
    auto& limits = core_config.safety.limits;
    limits.torque_rate_limit_nm_per_s =
        s.torque_rate_limit_nm_per_s > 0 ? s.torque_rate_limit_nm_per_s : 20000.0;
    limits.soft_stop_margin_rad = s.soft_stop_margin_rad;
    limits.range_fault_margin_rad = s.range_fault_margin_rad;
    service::validate_config([&] {
      if (const std::string why = controller::reward_weights_error(s.reward_k1, s.reward_k2);
          !why.empty())
        throw service::ConfigError("config keys 'reward_k1' / 'reward_k2': " + why);
      const int plant_joints = s.plant == "hualex" ? static_cast<int>(controller::kMaxJoints) : 1;
      limits.torque_limit_nm = per_joint("torque_limit_nm", s.torque_limit_nm, plant_joints);
      limits.position_min_rad = per_joint("joint_min_rad", s.joint_min_rad, plant_joints);
      limits.position_max_rad = per_joint("joint_max_rad", s.joint_max_rad, plant_joints);
      limits.velocity_limit_rad_s = per_joint("velocity_limit_rad_s", s.velocity_limit_rad_s, plant_joints);
      for (int j = 0; j < plant_joints; ++j) {
        const auto k = static_cast<size_t>(j);
        if (!(limits.position_max_rad[k] - limits.position_min_rad[k] > 2 * s.soft_stop_margin_rad)) {
          throw service::ConfigError("config keys 'joint_min_rad' / 'joint_max_rad': joint " + std::to_string(j) +
                                     ": [" + std::to_string(limits.position_min_rad[k]) + ", " +
                                     std::to_string(limits.position_max_rad[k]) +
                                     "] rad is not wider than twice soft_stop_margin_rad");
        }
      }
      return 0;
    });
    core_config.safety.fault_persistence_samples = s.fault_persistence_ms;  // 1 sample = 1 ms
    core_config.safety.fault_clear_samples = s.fault_clear_ms;
    // Lock-step is not paced: a slow classifier is not a missing one (gaits are matched by sample).
    core_config.safety.gait_timeout_s =
        s.plant == "hualex" && s.mode == "realtime" ? s.gait_timeout_ms * 1e-3 : 0.0;
    if (s.reward_without_truth == "skip")
      core_config.reward_without_truth = controller::RewardWithoutTruth::kSkip;
    // auto: enforced on the rig, reported on HUALEX (whose defaults fail the check).
    const std::string check = s.stability_check == "auto"
                                  ? (s.plant == "1dof" ? "enforce" : "report")
                                  : s.stability_check;
    core_config.stability_check =
        *controller::stability_check_from_name(check);  // CLI::IsMember above
    core_config.stability_margin_min = s.stability_margin_min;
    core_config.stability_models = controller::stability_models_for(s.plant.c_str());
    controller::SnapshotPolicyAgentConfig agent_config;
    agent_config.policy_timeout_s = s.policy_timeout_s;
    agent_config.seed = s.seed;

    int policy_state_size = learning::Policy::kJointStateDim;  // the plant's learner preset's
    controller::TransitionQueue transitions(8192);
    std::unique_ptr<controller::SnapshotPolicyAgent> agent;  // null: learning off, fixed default gains
    std::unique_ptr<controller::ControllerCore> core;
    controller::StateWatchdog watchdog = service::validate_config([&] {
      if (!control::gains_are_valid(core_config.default_gains[0])) {
        throw std::invalid_argument("default gains need alpha >= 1, p >= 0, d >= 0");
      }
      if (!(s.state_timeout_ms > 0) || s.batch_period_ms < 1 || s.status_period_ms < 10) {
        throw std::invalid_argument("state_timeout_ms > 0, batch_period_ms >= 1, status_period_ms >= 10");
      }
      // Exploration before the first snapshot stays in the learner's action box.
      const auto preset = learning::ddpg_preset(s.plant, s.seed);
      for (int i = 0; i < 3; ++i) {
        agent_config.action_low[static_cast<size_t>(i)] = preset.action_low(i);
        agent_config.action_high[static_cast<size_t>(i)] = preset.action_high(i);
      }
      // The in-process learner's exploration schedule (std, decay per act() call, AR(1)
      // correlation): white noise with its own decay here made the cluster explore unlike the
      // runs the preset was tuned on (presets.cpp: white exploration gives the critic almost no
      // action signal).
      agent_config.exploration_std_initial =
          s.exploration_std >= 0 ? s.exploration_std : preset.exploration_std_initial;
      agent_config.exploration_std_final = preset.exploration_std_final;
      agent_config.exploration_decay_steps = preset.exploration_decay_steps;
      agent_config.exploration_correlation = preset.exploration_correlation;
      // What the plant's learner builds: HUALEX's policies also see the joint's identity, passed
      // per joint as the learner appended it to the joint's transitions.
      agent_config.joint_features = learning::joint_features(s.plant);
      policy_state_size = static_cast<int>(preset.state_dim);
      controller::LawSettings law;
      law.plant = s.plant;
      law.reference.pattern = rig::parse_motion_pattern(s.pilot);
      law.reference.amplitude_rad = s.amplitude;
      law.reference.frequency_hz = s.frequency;
      law.hualex.pilot = hualex::parse_pilot_id(s.hualex_pilot);
      law.hualex.terrain = gait::parse_terrain(s.terrain);
      law.deploy_dir = s.deploy_dir;
      if (s.learning) agent = std::make_unique<controller::SnapshotPolicyAgent>(agent_config, transitions);
      auto control_law = controller::make_control_law(law);
      // A set limit may only tighten the plant's actuator limit (as exo-gateway's): looser, the
      // supervisor would send commands the gateway rejects, all joints disabled.
      auto check_tightens = [&](size_t joint, double plant_limit_nm) {
        if (limits.torque_limit_nm[joint] > plant_limit_nm) {
          char text[200];
          std::snprintf(text, sizeof text,
                        "config key 'torque_limit_nm': %g N m for joint %zu is above the plant's "
                        "actuator limit %g N m (a limit may only tighten it; 0: the plant's)",
                        limits.torque_limit_nm[joint], joint, plant_limit_nm);
          throw service::ConfigError(text);
        }
      };
      if (const auto* hualex_law = dynamic_cast<const controller::HualexJointController*>(control_law.get())) {
        // What HUALEX's actuators can do, unless the configuration sets a limit itself.
        const auto actuator = controller::hualex_safety_limits(hualex_law->controller().config());
        // The command frames carry +-can::kMaxTorque_Nm (300 N m), more than the actuators'
        // peak (243 N m): the limit is the actuators' own. Were it ever beyond the frame's range
        // the gateway would disable the joint, so that is a configuration error, not a clip.
        for (size_t j = 0; j < limits.torque_limit_nm.size(); ++j) {
          if (actuator.torque_limit_nm[j] > can::kMaxTorque_Nm) {
            throw std::invalid_argument("the HUALEX actuator limit of joint " + std::to_string(j) +
                                        " exceeds the CAN command frame's range");
          }
          check_tightens(j, actuator.torque_limit_nm[j]);
          if (!(limits.torque_limit_nm[j] > 0)) limits.torque_limit_nm[j] = actuator.torque_limit_nm[j];
        }
        if (!(s.torque_rate_limit_nm_per_s > 0)) {
          limits.torque_rate_limit_nm_per_s = actuator.torque_rate_limit_nm_per_s;
        }
      }
      for (size_t j = 0; j < limits.torque_limit_nm.size(); ++j) {
        // 0 on the rig (and unused joints): its actuator's (as exo-gateway's torque check)
        const double rig_limit = rig::OneDofParameters{}.torque_limit_nm;
        if (!(limits.torque_limit_nm[j] > 0)) limits.torque_limit_nm[j] = rig_limit;
        if (s.plant != "hualex") check_tightens(j, rig_limit);
      }
      core = std::make_unique<controller::ControllerCore>(core_config, std::move(control_law),
                                                          agent.get());
      return controller::StateWatchdog(s.state_timeout_ms);
    });
    const int joints = core->joint_count();

    rt::Mailbox<StateSample> states;
    rt::Mailbox<GaitSample> gaits;
    // Lock-step (HUALEX): the gait phase of the joint state's own sample, not the newest, so the
    // run does not depend on which of the estimator and the classifier answered first. It exists
    // before the nodes can take the next step (they wait for this sample's command).
    const bool match_gait_by_sample = s.mode == "lockstep" && s.plant == "hualex";
    rt::SampleIndexRing<controller::GaitInput> gaits_by_sample(64);
    uint64_t gait_mismatches = 0;
    rt::SampleIndexRing<controller::TruthInput> truths(64);  // recent truth by sample (reward only)
    // --reward_without_truth auto: once a truth sample arrived this is a simulation (or an
    // instrumented rig), and a sample whose truth is missing is left out of the reward instead of
    // scored against the prediction (controller_core.hpp, RewardWithoutTruth).
    std::atomic<bool> truth_seen{false};
    bool reward_skip_set = false;
    controller::PolicyHandover policies;

    // The learner's box: a snapshot with wider action bounds is rejected (policy_handover.hpp).
    policies.set_action_box(agent_config.action_low, agent_config.action_high);
    // And its state size: a snapshot for another plant's learner (or an older learner) is rejected.
    policies.set_state_size(policy_state_size);

    dds::DdsContext& ctx = node.dds();
    // Input checks on the DDS threads (a buggy or compromised peer): a rejected sample never
    // reaches the control loop (no fresh state: the watchdog goes passive after state_timeout_ms).
    std::atomic<uint64_t> states_rejected{0}, gaits_rejected{0};
    dds::Reader state_reader(ctx, topics::kJointState, [&](const msg::JointState& st, const dds::SampleMeta&) {
      if (const char* problem = joint_state_problem(st, joints, service::monotonic_ns())) {
        const uint64_t n = ++states_rejected;
        if (log_this_rejection(n)) {
          spdlog::warn("joint state rejected (sample {}, joint_count {}, stamp {} ns): {} ({} rejected so far)",
                       st.sample_index(), st.joint_count(), st.header().stamp_ns(), problem, n);
        }
        return;
      }
      states.write(to_state_sample(st, joints));
    });
    dds::Reader gait_reader(ctx, topics::kGaitPhase, [&](const msg::GaitPhase& g, const dds::SampleMeta&) {
      if (const char* problem = gait_phase_problem(g)) {
        const uint64_t n = ++gaits_rejected;
        if (log_this_rejection(n)) {
          spdlog::warn("gait phase rejected (sample {}): {} ({} rejected so far)", g.sample_index(), problem, n);
        }
        return;
      }
      const auto input = to_gait_input(g);
      gaits.write({input, service::monotonic_ns()});
      if (match_gait_by_sample) gaits_by_sample.push(g.sample_index(), input);
    });
    dds::Reader truth_reader(ctx, topics::kSimTruth, [&](const msg::SimTruth& t, const dds::SampleMeta&) {
      truths.push(t.sample_index(), to_truth_input(t));
      truth_seen.store(true, std::memory_order_relaxed);
    });
    // One learner at a time (dds/writer_binding.hpp): a second writer's snapshots are never used.
    dds::WriterBinding policy_binding;
    std::atomic<uint64_t> policy_foreign{0};
    std::atomic<uint32_t> policy_foreign_writers{0};
    dds::Reader<msg::PolicySnapshot, msg::PolicySnapshotPubSubType> policy_reader(ctx, topics::kPolicySnapshot, [&](const msg::PolicySnapshot& snap, const dds::SampleMeta& meta) {
      const auto source = policy_binding.check(meta.writer, [&](const dds::WriterId& bound) {
        return policy_reader.writer_presence(bound);
      });
      policy_foreign = policy_binding.rejected_samples();
      policy_foreign_writers = policy_binding.foreign_writers();
      if (source == dds::WriterBinding::Verdict::kForeignFirst) {
        spdlog::warn("policy snapshot from a second writer rejected: policies are taken from the bound "
                     "learner writer only (until it is gone)");
      } else if (source == dds::WriterBinding::Verdict::kRebound) {
        spdlog::warn("the bound learner writer is gone: policy snapshots now taken from another writer");
      }
      if (!dds::WriterBinding::accepted(source)) return;
      const std::string error = policies.on_snapshot(snap.blob().data(), snap.blob().size());
      if (!error.empty()) spdlog::warn("policy snapshot rejected, keeping the policy in force: {}", error);
    });
    dds::Writer command_writer(ctx, topics::kJointCommand);
    dds::Writer batch_writer(ctx, topics::kTransitionBatch);
    dds::Writer status_writer(ctx, topics::kControllerStatus);

    // Shared with the publisher thread (written by the control thread only).
    std::atomic<uint64_t> deadline_misses{0}, commands{0}, disabled_commands{0};
    std::atomic<double> period_mean_us{0.0}, period_jitter_us{0.0};
    std::atomic<uint64_t> policy{pack_policy(0, controller::PolicyState::kMissing)};
    std::atomic<bool> loop_fifo{false}, allocations_counted{false};
    std::atomic<int> safety_mode{static_cast<int>(controller::SafetyMode::kPassive)};
    std::atomic<int> safety_reason{static_cast<int>(controller::SafetyReason::kStarting)};
    std::atomic<double> stability_margin{0.0};
    std::atomic<uint64_t> safety_transitions{0}, stability_violations{0}, soft_stop_cuts{0},
        velocity_cuts{0}, torque_clips{0}, rate_clips{0}, invalid_states{0};
    std::atomic<int> loop_priority{0};
    service::RtEventLog<ControlLoopEvent> events(log, &log_control_loop_event);
    service::LoopHeartbeat heartbeat;
    if (s.count_allocations) {
      if (rt::allocation_counter::available()) {
        rt::allocation_counter::prepare();
      } else {
        log.warn("--count-allocations: not available in this build (sanitizers own the allocator)");
      }
    }

    service::BackgroundThread publisher([&] {
      msg::TransitionBatch batch;
      batch.transitions().reserve(512);
      service::PeriodicSchedule status_schedule(static_cast<uint64_t>(s.status_period_ms) * 1'000'000ULL, 0);
      controller::TransitionRecord rec;
      msg::Transition t;
      while (node.running()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(s.batch_period_ms));
        events.drain();
        if (heartbeat.advanced()) node.watchdog();
        batch.transitions().clear();
        while (transitions.pop(rec)) {
          to_message(rec, t);
          batch.transitions().push_back(t);
          if (batch.transitions().size() == 512) {
            batch_writer.publish(batch);
            batch.transitions().clear();
          }
        }
        if (!batch.transitions().empty()) batch_writer.publish(batch);
        if (status_schedule.due()) {
          msg::ControllerStatus st;
          const uint64_t policy_now = policy.load();
          const controller::PolicyState ps = policy_state_of(policy_now);
          st.policy_source(ps == controller::PolicyState::kLearned ? msg::POLICY_LEARNED : msg::POLICY_DEFAULT_GAINS);
          st.policy_version(policy_version_of(policy_now));
          st.deadline_misses(deadline_misses.load());
          st.loop_period_mean_us(period_mean_us.load());
          st.loop_jitter_us(period_jitter_us.load());
          st.policy_snapshots_foreign(policy_foreign.load());
          st.policy_foreign_writers(policy_foreign_writers.load());
          st.policy_snapshots_accepted(policies.received());
          st.policy_snapshots_rejected(policies.rejected());
          st.reason(!s.learning ? "learning disabled: fixed default gains"
                    : ps == controller::PolicyState::kLearned ? "" : controller::to_string(ps));
          st.realtime(loop_fifo.load());
          st.rt_priority(loop_priority.load());
          st.allocation_counting(allocations_counted.load());
          st.rt_thread_allocations(rt::allocation_counter::allocations());
          st.safety_mode(to_message(static_cast<controller::SafetyMode>(safety_mode.load())));
          st.safety_reason(controller::to_string(static_cast<controller::SafetyReason>(safety_reason.load())));
          st.safety_transitions(safety_transitions.load());
          st.stability_margin(stability_margin.load());
          st.stability_violations(stability_violations.load());
          st.soft_stop_cuts(soft_stop_cuts.load());
          st.velocity_cuts(velocity_cuts.load());
          st.torque_clips(torque_clips.load());
          st.rate_clips(rate_clips.load());
          st.joint_states_rejected(states_rejected.load());
          st.joint_states_invalid(invalid_states.load());
          st.gait_phases_rejected(gaits_rejected.load());
          st.policy_snapshots_out_of_box(policies.out_of_box());
          status_writer.publish(st);
          node.status("commands " + std::to_string(commands.load()) + ", policy v" +
                      std::to_string(policy_version_of(policy_now)));
        }
      }
    });

    log.info("running: plant {} ({} joint(s)), mode {}, learning {}{}, default gains alpha {} P {} D {}, "
             "allocation counting {}",
             s.plant, joints, s.mode, s.learning ? "on" : "off",
             !s.learning                  ? ""
             : policy_state_size == learning::Policy::kJointIdentityStateDim
                 ? " (policies of 4 inputs: the joint's state and identity)"
                 : " (policies of 3 inputs: the joint's state)",
             s.alpha, s.p, s.d, s.count_allocations ? "from command 1000" : "off");
    node.ready("waiting for joint states");

    // The control loop runs on this thread: what the kernel says it runs with (status).
    const rt::ThreadScheduling loop_scheduling = rt::current_thread_scheduling();
    loop_fifo = loop_scheduling.policy == SCHED_FIFO;
    loop_priority = loop_fifo ? loop_scheduling.priority : 0;

    // The control loop (this thread).
    StateSample state;
    msg::JointCommand command;
    controller::GaitInput gait;
    GaitSample gait_sample;
    bool have_gait = false;
    controller::SafetyMode reported_mode = controller::SafetyMode::kPassive;
    controller::SafetyReason reported_reason = controller::SafetyReason::kStarting;
    // The supervisor's state for the status (and a log line per change of mode or reason).
    auto publish_safety = [&](const controller::ControllerStepOutput& out, uint64_t sample) {
      if (out.mode != reported_mode || out.reason != reported_reason) {
        reported_mode = out.mode;
        reported_reason = out.reason;
        events.post({ControlLoopEvent::Kind::kSafetyMode, sample, 0.0, out.mode, out.reason});
      }
      const auto& sc = core->safety().counters();
      safety_mode = static_cast<int>(out.mode);
      safety_reason = static_cast<int>(out.reason);
      stability_margin = out.stability_margin;
      safety_transitions = sc.transitions;
      stability_violations = core->counters().stability_violations;
      soft_stop_cuts = sc.soft_stop_cuts;
      velocity_cuts = sc.velocity_cuts;
      torque_clips = sc.torque_clips;
      rate_clips = sc.rate_clips;
      invalid_states = core->counters().invalid_states;
    };
    controller::TruthInput truth;
    controller::LoopTiming timing(s.mode == "realtime");
    while (node.running()) {
      const bool got = states.wait_take(state, watchdog.timeout());
      heartbeat.beat();
      const uint64_t now_ns = service::monotonic_ns();
      if (!got) {
        // Lock-step: nothing is paced, so silence is a pause, not a dead estimator; and the nodes
        // do not move until the answer to their current sample arrives, so waiting is safe. (A
        // disable before the first state would even be taken as the answer to sample 0.)
        if (s.mode == "lockstep") continue;
        // No state: the estimator or the bus is gone. Command zero torque, disabled.
        if (watchdog.on_silence() == controller::StateWatchdog::Change::kLost) {
          events.post({ControlLoopEvent::Kind::kStateLost, timing.last_sample(), s.state_timeout_ms});
        }
        // The supervisor: passive, zero torque (SAC and PD parts too), enable off.
        const auto& passive = core->on_state_timeout();
        to_message(passive, joints, command);
        command.sample_index(timing.last_sample());
        command_writer.publish(command);
        ++disabled_commands;
        publish_safety(passive, timing.last_sample());
        continue;
      }
      if (watchdog.on_state() == controller::StateWatchdog::Change::kResumed) {
        events.post({ControlLoopEvent::Kind::kStateResumed, state.input.sample_index, 0.0});
      }

      if (learning::Policy* p = policies.take_newest(); p != nullptr && agent) {
        agent->set_policy(p, static_cast<double>(now_ns) * 1e-9);
      }
      if (gaits.take(gait_sample)) have_gait = true;  // keeps the last phase when none arrived
      gait = gait_sample.input;
      if (match_gait_by_sample) {
        // Not real time: poll every 20 us (on the absolute clock) for this sample's phase (it is
        // on its way).
        // Bounded by a fixed 5 s, not by the state watchdog: lock-step is not paced, and a busy
        // machine can delay the classifier by more than 20 ms (the newest phase would then make
        // the run depend on timing).
        constexpr uint64_t kLockstepGaitWait_ns = 5'000'000'000ULL;
        const uint64_t deadline_ns = now_ns + kLockstepGaitWait_ns;
        const controller::GaitInput* g = gaits_by_sample.find(state.input.sample_index);
        for (uint64_t poll_ns = now_ns + 20'000; g == nullptr && poll_ns < deadline_ns && node.running();
             poll_ns += 20'000) {
          rt::sleep_until_ns(poll_ns);
          g = gaits_by_sample.find(state.input.sample_index);
        }
        if (g != nullptr) {
          gait = *g;
        } else if (gait_mismatches++ == 0) {
          events.post({ControlLoopEvent::Kind::kGaitNotMatched, state.input.sample_index, 0.0});
        }
      }
      if (!reward_skip_set && s.reward_without_truth == "auto" &&
          truth_seen.load(std::memory_order_relaxed)) {
        core->set_reward_without_truth(controller::RewardWithoutTruth::kSkip);
        reward_skip_set = true;
      }
      const controller::TruthInput* t = truths.find(state.input.sample_index);
      truth = t != nullptr ? *t : controller::TruthInput{};

      const double gait_age_s =
          have_gait ? static_cast<double>(now_ns - std::min(now_ns, gait_sample.received_ns)) * 1e-9 : -1.0;
      const auto out = core->step(state.input, gait, truth, static_cast<double>(now_ns) * 1e-9, gait_age_s);
      if (!out.enable) ++disabled_commands;
      publish_safety(out, state.input.sample_index);

      to_message(out, joints, command);
      command.sample_index(state.input.sample_index);
      command_writer.publish(command, state.stamp_ns);
      if (++commands == kCountAllocationsAfterCommands && s.count_allocations &&
          rt::allocation_counter::available()) {
        rt::allocation_counter::count_this_thread(true);
        allocations_counted = true;
      }

      if (timing.on_state(state.input.sample_index, now_ns)) {
        deadline_misses = timing.deadline_misses();
        period_mean_us = timing.mean_period_us();
        period_jitter_us = timing.jitter_us();
      }
      policy = agent ? pack_policy(agent->policy_version(), agent->policy_state())
                     : pack_policy(0, controller::PolicyState::kMissing);
    }

    rt::allocation_counter::count_this_thread(false);
    node.stopping();
    publisher.join();
    events.drain();  // the publisher is gone: this thread is the ring's consumer now
    const auto& c = core->counters();
    log.info(
        "stopped: {} commands ({} disabled), {} samples, {} RL steps, {} transitions queued ({} "
        "dropped), "
        "{} deadline misses, period {:.1f} us jitter {:.1f} us, policy v{} ({} snapshots, {} "
        "rejected), "
        "{} invalid states, {} gait phases not matched by sample, realtime={} rt_priority={} "
        "allocation_counting={} rt_thread_allocations={} rt_thread_frees={} events_dropped={}, "
        "{} foreign snapshots from {} writer(s), safety {} ({} transitions), {} RL steps without a "
        "transition (passive or fault samples), {} stability violations ({} joint gains "
        "projected), cuts: {} soft stop {} velocity "
        "{} torque {} rate, rejected inputs: {} joint states, {} gait phases, {} snapshots outside "
        "the action box, "
        "rewards: {} samples from the truth, {} from the prediction, {} without truth skipped, {} "
        "RL steps without a reward",
        commands.load(), disabled_commands.load(), timing.samples(), c.rl_steps,
        c.transitions_queued, c.transitions_dropped, deadline_misses.load(), period_mean_us.load(),
        period_jitter_us.load(), policy_version_of(policy.load()), policies.received(),
        policies.rejected(), c.invalid_states, gait_mismatches, loop_fifo.load(),
        loop_priority.load(), allocations_counted.load(), rt::allocation_counter::allocations(),
        rt::allocation_counter::deallocations(), events.dropped(), policy_foreign.load(),
        policy_foreign_writers.load(), controller::to_string(core->safety().mode()),
        core->safety().counters().transitions, c.unsafe_rl_steps, c.stability_violations,
        c.stability_projections, core->safety().counters().soft_stop_cuts,
        core->safety().counters().velocity_cuts, core->safety().counters().torque_clips,
        core->safety().counters().rate_clips, states_rejected.load(), gaits_rejected.load(),
        policies.out_of_box(), c.truth_rewards, c.fallback_rewards, c.skipped_rewards,
        c.rewardless_rl_steps);
    if (rt::allocation_counter::backtraces_recorded() > 0) {
      log.flush();
      rt::allocation_counter::print_backtraces(STDERR_FILENO);
    }
    return service::kExitOk;
  });
}
