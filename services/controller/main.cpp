// exo-controller: the 1 kHz multi-controller as a DDS service. Reacts to every JointState, runs
// the control law with the gains in force, evaluates the newest valid policy snapshot at the RL
// rate, and publishes JointCommand; transitions go to the learner in batches from another thread,
// so the control thread never waits on the learner or the network.
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <thread>

#include "controller/controller_core.hpp"
#include "controller/law_factory.hpp"
#include "controller/snapshot_policy_agent.hpp"
#include "dds/reader.hpp"
#include "dds/writer.hpp"
#include "exo_msgs/jointPubSubTypes.h"
#include "exo_msgs/learningPubSubTypes.h"
#include "exo_msgs/sensorsPubSubTypes.h"
#include "exo_msgs/statusPubSubTypes.h"
#include "learning/presets.hpp"
#include "service/service_options.hpp"
#include "service/service_runtime.hpp"
#include "transition_queue.hpp"

namespace {

using namespace exo;

struct Settings {
  std::string plant = "1dof";
  std::string pilot = "sine";  // 1dof: the rig's reference motion (the prediction th_d)
  double amplitude = 0.5, frequency = 1.0;
  double alpha = 2.0, p = 10.0, d = 0.5;  // default (conservative) gains
  bool learning = true;
  double policy_timeout_s = 5.0;
  double state_timeout_ms = 20.0;
  int batch_period_ms = 100;
  int status_period_ms = 1000;
  std::string mode = "realtime";  // realtime | lockstep (timing statistics only in realtime)
  double reward_k1 = 1.0, reward_k2 = 2.0;
  double exploration_std = 0.3;
  uint64_t seed = 1;
  std::string hualex_pilot = "B";
  std::string terrain = "flat";
  std::string deploy_dir;
};

// Newest JointState handed from the DDS thread to the control thread.
struct StateMailbox {
  std::mutex mutex;
  std::condition_variable ready;
  msg::JointState state;
  bool fresh = false;
};

// Recent simulator truth by sample index (reward only).
struct TruthRing {
  static constexpr size_t kSize = 64;
  std::mutex mutex;
  std::array<msg::SimTruth, kSize> slots{};
  std::array<bool, kSize> used{};
};

// Recent gait phases by the sample index they were computed from (see the control loop).
struct GaitRing {
  static constexpr size_t kSize = 64;
  std::mutex mutex;
  std::condition_variable arrived;
  std::array<msg::GaitPhase, kSize> slots{};
  std::array<bool, kSize> used{};
  msg::GaitPhase newest;
  bool any = false;
};

// Policies decoded on the DDS thread. The control thread reads `latest` and acknowledges what it
// uses; a policy is freed only when two newer ones exist and it is not acknowledged, so the control
// thread never frees (or touches freed) memory.
struct PolicyExchange {
  std::atomic<learning::Policy*> latest{nullptr};
  std::atomic<learning::Policy*> acknowledged{nullptr};
  std::mutex owner_mutex;  // DDS thread side only
  std::deque<std::unique_ptr<learning::Policy>> owned;
  std::atomic<uint64_t> received{0}, rejected{0};
  std::atomic<uint64_t> last_version{0};
};

}  // namespace

int main(int argc, char** argv) {
  service::ServiceOptions options("exo-controller",
                                  "1 kHz multi-controller (SAC + PD) with learned coefficients");
  Settings s;
  options.add("plant", s.plant, "1dof | hualex")->check(CLI::IsMember({"1dof", "hualex"}));
  options.add("pilot", s.pilot, "1dof reference motion: sine | variable");
  options.add("amplitude", s.amplitude, "1dof reference amplitude, rad");
  options.add("frequency", s.frequency, "1dof reference frequency, Hz");
  options.add("alpha", s.alpha, "default alpha (used without a valid policy)");
  options.add("p", s.p, "default P, N m/rad");
  options.add("d", s.d, "default D, N m s/rad");
  options.add("learning", s.learning, "evaluate policies, explore and publish transitions");
  options.add("policy_timeout_s", s.policy_timeout_s, "a policy not refreshed for this long is stale");
  options.add("state_timeout_ms", s.state_timeout_ms, "no joint state for this long: disable the actuators");
  options.add("batch_period_ms", s.batch_period_ms, "transition batch period");
  options.add("status_period_ms", s.status_period_ms, "status period");
  options.add("mode", s.mode, "realtime | lockstep")->check(CLI::IsMember({"realtime", "lockstep"}));
  options.add("reward_k1", s.reward_k1, "reward weight of e^2");
  options.add("reward_k2", s.reward_k2, "reward weight of e'^2");
  options.add("exploration_std", s.exploration_std, "initial exploration noise (unit action box)");
  options.add("seed", s.seed, "exploration seed");
  options.add("hualex_pilot", s.hualex_pilot, "HUALEX pilot A | B | C (sets the adjustable links)")
      ->check(CLI::IsMember({"A", "B", "C"}));
  options.add("terrain", s.terrain, "HUALEX terrain: flat | slope | stairs (selects the DMPs)")
      ->check(CLI::IsMember({"flat", "slope", "stairs"}));
  options.add("deploy_dir", s.deploy_dir, "folder with models/hualex.urdf and data/ (default: found)");
  if (!options.parse(argc, argv)) return options.exit_code();
  auto log = service::make_logger("exo-controller", options.common().log_level);

  controller::ControllerCoreConfig core_config;
  core_config.default_gains = controller::ControllerCoreConfig::uniform_gains({s.alpha, s.p, s.d});
  core_config.reward_k1 = s.reward_k1;
  core_config.reward_k2 = s.reward_k2;
  controller::SnapshotPolicyAgentConfig agent_config;
  agent_config.policy_timeout_s = s.policy_timeout_s;
  agent_config.exploration_std_initial = s.exploration_std;
  agent_config.seed = s.seed;

  std::unique_ptr<controller::ControllerCore> core;
  std::unique_ptr<controller::SnapshotPolicyAgent> agent;
  controller::TransitionQueue transitions(8192);
  try {
    if (!control::gains_are_valid(core_config.default_gains[0])) {
      throw std::invalid_argument("default gains need alpha >= 1, p >= 0, d >= 0");
    }
    if (!(s.state_timeout_ms > 0) || s.batch_period_ms < 1 || s.status_period_ms < 10) {
      throw std::invalid_argument("state_timeout_ms > 0, batch_period_ms >= 1, status_period_ms >= 10");
    }
    // Exploration before the first snapshot stays in the learner's action box.
    const auto preset = learning::actor_critic_preset(s.plant, s.seed);
    for (int i = 0; i < 3; ++i) {
      agent_config.action_low[static_cast<size_t>(i)] = preset.action_low(i);
      agent_config.action_high[static_cast<size_t>(i)] = preset.action_high(i);
    }
    controller::LawSettings law;
    law.plant = s.plant;
    law.reference.pattern = rig::parse_motion_pattern(s.pilot);
    law.reference.amplitude_rad = s.amplitude;
    law.reference.frequency_hz = s.frequency;
    law.hualex.pilot = hualex::parse_pilot_id(s.hualex_pilot);
    law.hualex.terrain = gait::parse_terrain(s.terrain);
    law.deploy_dir = s.deploy_dir;
    if (s.learning) agent = std::make_unique<controller::SnapshotPolicyAgent>(agent_config, transitions);
    core = std::make_unique<controller::ControllerCore>(core_config, controller::make_control_law(law), agent.get());
  } catch (const std::exception& e) {
    log->error("bad configuration: {}", e.what());
    log->flush();
    return service::kExitConfig;
  }
  const int joints = core->joint_count();

  service::install_shutdown_handlers();
  service::SystemdNotifier notifier(options.common().notify_systemd);
  try {
    dds::DdsContext ctx(options.common().dds_config("exo-controller"));
    StateMailbox mailbox;
    TruthRing truths;
    PolicyExchange policies;
    // Recent gait phases by the sample index they were computed from. Real time: the newest. Lock
    // step: the one of the joint state's own sample (it exists before the next step can), so the
    // run does not depend on which of the estimator and the classifier answered first.
    GaitRing gaits;
    const bool match_gait_by_sample = s.mode == "lockstep" && s.plant == "hualex";
    uint64_t gait_mismatches = 0;

    dds::Reader<msg::JointState, msg::JointStatePubSubType> state_reader(
        ctx, "joint_state", "stream_1khz", [&](const msg::JointState& st, const dds::SampleMeta&) {
          {
            std::lock_guard<std::mutex> lock(mailbox.mutex);
            mailbox.state = st;
            mailbox.fresh = true;
          }
          mailbox.ready.notify_one();
        });
    dds::Reader<msg::GaitPhase, msg::GaitPhasePubSubType> gait_reader(
        ctx, "gait_phase", "stream_1khz", [&](const msg::GaitPhase& g, const dds::SampleMeta&) {
          {
            std::lock_guard<std::mutex> lock(gaits.mutex);
            const size_t slot = g.sample_index() % GaitRing::kSize;
            gaits.slots[slot] = g;
            gaits.used[slot] = true;
            gaits.newest = g;
            gaits.any = true;
          }
          if (match_gait_by_sample) gaits.arrived.notify_all();
        });
    dds::Reader<msg::SimTruth, msg::SimTruthPubSubType> truth_reader(
        ctx, "sim_truth", "stream_1khz", [&](const msg::SimTruth& t, const dds::SampleMeta&) {
          std::lock_guard<std::mutex> lock(truths.mutex);
          const size_t slot = t.sample_index() % TruthRing::kSize;
          truths.slots[slot] = t;
          truths.used[slot] = true;
        });
    dds::Reader<msg::PolicySnapshot, msg::PolicySnapshotPubSubType> policy_reader(
        ctx, "policy_snapshot", "policy", [&](const msg::PolicySnapshot& snap, const dds::SampleMeta&) {
          try {
            auto policy = std::make_unique<learning::Policy>(learning::PolicySnapshot::decode(snap.blob()));
            // The newest arrival wins (one learner writer, reliable and ordered); a learner
            // restarted without its checkpoint starts again at low versions, and that is fine.
            std::lock_guard<std::mutex> lock(policies.owner_mutex);
            policies.last_version = policy->policy_version();
            policies.latest.store(policy.get());
            policies.owned.push_back(std::move(policy));
            while (policies.owned.size() > 2 && policies.owned.front().get() != policies.acknowledged.load()) {
              policies.owned.pop_front();
            }
            ++policies.received;
          } catch (const std::exception& e) {
            ++policies.rejected;
            spdlog::warn("policy snapshot rejected, keeping the policy in force: {}", e.what());
          }
        });
    dds::Writer<msg::JointCommand, msg::JointCommandPubSubType> command_writer(ctx, "joint_command", "stream_1khz");
    dds::Writer<msg::TransitionBatch, msg::TransitionBatchPubSubType> batch_writer(ctx, "transition_batch", "batch");
    dds::Writer<msg::ControllerStatus, msg::ControllerStatusPubSubType> status_writer(ctx, "controller_status", "status");

    // Shared with the publisher thread (plain counters written by the control thread only).
    std::atomic<uint64_t> deadline_misses{0}, commands{0}, disabled_commands{0};
    std::atomic<double> period_mean_us{0.0}, period_jitter_us{0.0};
    std::atomic<uint64_t> policy_version{0};
    std::atomic<int> policy_state{0};

    std::thread publisher([&] {
      msg::TransitionBatch batch;
      batch.transitions().reserve(512);
      auto next_status = std::chrono::steady_clock::now();
      controller::TransitionRecord rec;
      while (!service::shutdown_requested()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(s.batch_period_ms));
        batch.transitions().clear();
        while (transitions.pop(rec)) {
          msg::Transition t;
          t.joint(rec.joint);
          // The wire carries floats.
          auto to_float = [](const std::array<double, 3>& v) {
            return std::array<float, 3>{static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
          };
          t.state(to_float(rec.state));
          t.action(to_float(rec.action));
          t.reward(static_cast<float>(rec.reward));
          t.next_state(to_float(rec.next_state));
          batch.transitions().push_back(t);
          if (batch.transitions().size() == 512) {
            batch_writer.publish(batch);
            batch.transitions().clear();
          }
        }
        if (!batch.transitions().empty()) batch_writer.publish(batch);
        if (std::chrono::steady_clock::now() >= next_status) {
          next_status += std::chrono::milliseconds(s.status_period_ms);
          msg::ControllerStatus st;
          const auto ps = static_cast<controller::PolicyState>(policy_state.load());
          st.policy_source(ps == controller::PolicyState::kLearned ? msg::POLICY_LEARNED : msg::POLICY_DEFAULT_GAINS);
          st.policy_version(policy_version.load());
          st.deadline_misses(deadline_misses.load());
          st.loop_period_mean_us(period_mean_us.load());
          st.loop_jitter_us(period_jitter_us.load());
          st.reason(!s.learning ? "learning disabled: fixed default gains"
                    : ps == controller::PolicyState::kLearned ? "" : controller::to_string(ps));
          status_writer.publish(st);
          notifier.status("commands " + std::to_string(commands.load()) + ", policy v" +
                          std::to_string(policy_version.load()));
        }
      }
    });

    log->info("running: plant {} ({} joint(s)), mode {}, learning {}, default gains alpha {} P {} D {}",
              s.plant, joints, s.mode, s.learning ? "on" : "off", s.alpha, s.p, s.d);
    notifier.ready("waiting for joint states");

    // The control loop (this thread).
    msg::JointState state;
    msg::JointCommand command;
    controller::JointStateInput input;
    controller::GaitInput gait;
    controller::TruthInput truth;
    learning::Policy* current_policy = nullptr;
    uint64_t last_sample = 0, samples = 0;
    uint64_t last_arrival_ns = 0;
    double mean = 0, m2 = 0;
    uint64_t periods = 0;
    bool disabled = true;
    const auto timeout = std::chrono::microseconds(static_cast<int64_t>(s.state_timeout_ms * 1000));
    while (!service::shutdown_requested()) {
      bool got = false;
      {
        std::unique_lock<std::mutex> lock(mailbox.mutex);
        got = mailbox.ready.wait_for(lock, timeout, [&] { return mailbox.fresh; });
        if (got) {
          state = mailbox.state;
          mailbox.fresh = false;
        }
      }
      notifier.watchdog();
      const uint64_t now_ns = service::monotonic_ns();
      if (!got) {
        // Lock-step before the first state: the nodes take any command as the answer to their
        // first sample, so a "disable" now would shift the whole run by one step.
        if (s.mode == "lockstep" && samples == 0) continue;
        // No state: the estimator or the bus is gone. Command zero torque, disabled.
        if (!disabled) log->warn("no joint state for {} ms: actuators disabled", s.state_timeout_ms);
        disabled = true;
        command = {};
        command.enable(false);
        command.joint_count(static_cast<uint32_t>(joints));
        command.sample_index(last_sample);
        command_writer.publish(command);
        ++disabled_commands;
        continue;
      }
      if (disabled && samples > 0) log->info("joint states back: actuators enabled");
      disabled = false;

      if (auto* p = policies.latest.load(); p != current_policy) {
        current_policy = p;
        policies.acknowledged.store(p);
        if (agent) agent->set_policy(p, static_cast<double>(now_ns) * 1e-9);
      }

      input.sample_index = state.sample_index();
      input.joint_count = joints;
      for (int j = 0; j < joints; ++j) {
        input.joints[static_cast<size_t>(j)] = {state.position()[static_cast<size_t>(j)], state.velocity()[static_cast<size_t>(j)],
                                                state.acceleration()[static_cast<size_t>(j)]};
      }
      {
        auto to_input = [&gait](const msg::GaitPhase& g) {
          auto phase = [](msg::LegPhase ph) {
            return ph == msg::PHASE_STANCE ? controller::LegPhaseInput::kStance
                   : ph == msg::PHASE_SWING ? controller::LegPhaseInput::kSwing
                                            : controller::LegPhaseInput::kUnknown;
          };
          gait.valid = true;
          gait.phase = {phase(g.left()), phase(g.right())};
          gait.progress = {g.left_progress(), g.right_progress()};
          gait.progress_valid = {g.left_progress_valid(), g.right_progress_valid()};
          gait.cycle_frequency_hz = {g.left_cycle_frequency_hz(), g.right_cycle_frequency_hz()};
        };
        const size_t slot = input.sample_index % GaitRing::kSize;
        auto matches = [&] { return gaits.used[slot] && gaits.slots[slot].sample_index() == input.sample_index; };
        if (match_gait_by_sample) {
          std::unique_lock<std::mutex> lock(gaits.mutex);
          if (gaits.arrived.wait_for(lock, timeout, matches)) {
            to_input(gaits.slots[slot]);
          } else {
            if (gait_mismatches++ == 0) {
              log->warn("lock-step: no gait phase for sample {}; using the newest", input.sample_index);
            }
            if (gaits.any) to_input(gaits.newest);
          }
        } else {
          std::unique_lock<std::mutex> lock(gaits.mutex, std::try_to_lock);
          if (lock.owns_lock() && gaits.any) to_input(gaits.newest);
        }
      }
      truth.valid = false;
      {
        std::unique_lock<std::mutex> lock(truths.mutex, std::try_to_lock);
        const size_t slot = input.sample_index % TruthRing::kSize;
        if (lock.owns_lock() && truths.used[slot] && truths.slots[slot].sample_index() == input.sample_index) {
          const auto& t = truths.slots[slot];
          truth.valid = true;
          truth.sample_index = t.sample_index();
          for (size_t j = 0; j < controller::kMaxJoints; ++j) {
            truth.pilot_position[j] = t.pilot_position()[j];
            truth.pilot_velocity[j] = t.pilot_velocity()[j];
            truth.exo_position[j] = t.exo_position()[j];
            truth.exo_velocity[j] = t.exo_velocity()[j];
          }
        }
      }

      const auto out = core->step(input, gait, truth, static_cast<double>(now_ns) * 1e-9);

      command.joint_count(static_cast<uint32_t>(joints));
      for (size_t j = 0; j < controller::kMaxJoints; ++j) {
        command.torque()[j] = out.torques.torque[j];
        command.sac_torque()[j] = out.torques.sac[j];
        command.pd_torque()[j] = out.torques.pd[j];
        command.gains()[j].alpha(out.gains[j].alpha);
        command.gains()[j].p(out.gains[j].p);
        command.gains()[j].d(out.gains[j].d);
      }
      command.enable(!out.torques.state_invalid);
      command.sample_index(state.sample_index());
      command_writer.publish(command, state.header().stamp_ns());
      ++commands;

      // Loop timing over new samples (real-time mode): period between state arrivals.
      if (state.sample_index() != last_sample || samples == 0) {
        if (s.mode == "realtime" && last_arrival_ns != 0) {
          const double period_us = static_cast<double>(now_ns - last_arrival_ns) / 1e3;
          ++periods;
          const double delta = period_us - mean;
          mean += delta / static_cast<double>(periods);
          m2 += delta * (period_us - mean);
          if (period_us > 1500.0) deadline_misses += static_cast<uint64_t>(period_us / 1000.0 - 0.5);
          period_mean_us = mean;
          period_jitter_us = periods > 1 ? std::sqrt(m2 / static_cast<double>(periods - 1)) : 0.0;
        }
        last_arrival_ns = now_ns;
        last_sample = state.sample_index();
        ++samples;
      }
      policy_version = agent ? agent->policy_version() : 0;
      policy_state = static_cast<int>(agent ? agent->policy_state() : controller::PolicyState::kMissing);
    }

    notifier.stopping();
    publisher.join();
    const auto& c = core->counters();
    log->info("stopped: {} commands ({} disabled), {} samples, {} RL steps, {} transitions queued ({} dropped), "
              "{} deadline misses, period {:.1f} us jitter {:.1f} us, policy v{} ({} snapshots, {} rejected), "
              "{} invalid states, {} gait phases not matched",
              commands.load(), disabled_commands.load(), samples, c.rl_steps, c.transitions_queued,
              c.transitions_dropped, deadline_misses.load(), period_mean_us.load(), period_jitter_us.load(),
              policy_version.load(), policies.received.load(), policies.rejected.load(), c.invalid_states,
              gait_mismatches);
  } catch (const std::exception& e) {
    log->error("{}", e.what());
    log->flush();
    return service::kExitFailure;
  }
  log->flush();
  return service::kExitOk;
}
