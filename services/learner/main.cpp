// exo-learner: trains the actor-critic of all joints on the controller's transition batches and
// publishes policy snapshots. May run on another machine: it only needs the DDS topics. HUALEX's
// preset sees each joint's identity as a fourth state (learning::hualex_ddpg_config): the core
// appends it from each transition's joint index, and its snapshots are 4-input policies.
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "checkpoint_file.hpp"
#include "controller/controller_core.hpp"
#include "controller/default_gains.hpp"
#include "dds/topics.hpp"
#include "learner_core.hpp"
#include "learning/presets.hpp"
#include "rt/bounded_queue.hpp"
#include "service/node.hpp"
#include "service/option_checks.hpp"

namespace {

using namespace exo;
namespace topics = dds::topics;

// Transitions from the batch reader's listener to the training loop: 16384 = ~40 s of a 4-joint
// controller at the 100 Hz RL rate; a training loop that far behind drops (counted).
constexpr size_t kInboxCapacity = 16384;

struct Settings {
  std::string plant = "1dof";    // selects the learner preset the in-process tables use
  int joints = 1;
  double updates_per_second = -1;  // < 0: the preset's (the experiments' updates per RL step)
  int policy_period_ms = 500;
  int status_period_ms = 1000;
  std::string checkpoint;        // file; resumed from at start when it exists
  double checkpoint_period_s = 10.0;
  bool fresh = false;            // ignore an existing checkpoint
  uint64_t seed = 1;
  double actor_learning_rate = -1, critic_learning_rate = -1;  // < 0: the preset's
  double discount = -1, target_mix = -1;          // < 0: the preset's (paper: 0.9, 0.9)
  double alpha_max = -1, p_max = -1, d_max = -1;  // < 0: the preset's action box
  int batch_size = 0;                             // 0: the preset's
  // Any preset setting as FIELD=VALUE (learning::apply_ddpg_setting), after the keys above.
  std::vector<std::string> learner_set;
  // The actor's feasibility term (DdpgConfig::feasibility_weight): 0 off. The projection it pulls
  // towards is exo-controller's stability projection, from these defaults (the controller's
  // alpha, p, d) with this margin (its stability_margin_min): keep them equal to the controller's.
  double feasibility_weight = 0.0;
  double default_alpha = controller::kServiceDefaultGains.alpha;
  double default_p = controller::kServiceDefaultGains.p;
  double default_d = controller::kServiceDefaultGains.d;
  double stability_margin_min = 0.0;
};

// "3 states (theta, theta', theta'')" or "4 states (theta, theta', theta'' and the joint's
// identity)".
std::string describe_state(Eigen::Index states) {
  const std::string n = std::to_string(states) + " states";
  if (states == 3) return n + " (theta, theta', theta'')";
  if (states == 4) return n + " (theta, theta', theta'' and the joint's identity)";
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  service::ServiceOptions options("exo-learner", "Actor-critic learner of the multi-controller coefficients");
  Settings s;
  options.add("plant", s.plant, "1dof | hualex: the learner preset (network, scales, bounds)")
      ->check(CLI::IsMember({"1dof", "hualex"}));
  options.add("joints", s.joints, "joints whose transitions are learned (1 rig, 4 HUALEX)")->check(CLI::Range(1, 4));
  options.add("updates_per_second", s.updates_per_second,
              "training updates per second (< 0: preset; 0: frozen, the initial actor published "
              "and never updated)");
  options.add("policy_period_ms", s.policy_period_ms, "policy snapshot period")->check(CLI::Range(10, 3600000));
  options.add("status_period_ms", s.status_period_ms, "status period")->check(CLI::Range(10, 3600000));
  options.add("checkpoint", s.checkpoint, "checkpoint file (resumed from when it exists)");
  options.add("checkpoint_period_s", s.checkpoint_period_s, "checkpoint period")->check(service::positive());
  options.add_flag("fresh", s.fresh, "start from random weights even if a checkpoint exists");
  options.add("seed", s.seed, "initialisation seed");
  options.add("actor_learning_rate", s.actor_learning_rate, "actor Adam step, > 0 (< 0: preset)");
  options.add("critic_learning_rate", s.critic_learning_rate,
              "critic Adam step, > 0 (< 0: preset)");
  options.add("discount", s.discount, "discount factor (< 0: preset, paper 0.9)");
  options.add("target_mix", s.target_mix, "target soft-update step (< 0: preset, paper 0.9)");
  options.add("alpha_max", s.alpha_max, "upper bound of alpha (< 0: preset)");
  options.add("p_max", s.p_max, "upper bound of P, N m/rad (< 0: preset)");
  options.add("d_max", s.d_max, "upper bound of D, N m s/rad (< 0: preset)");
  options.add("batch_size", s.batch_size, "minibatch size (0: preset)")->check(service::non_negative());
  options.add("learner_set", s.learner_set,
              "one preset setting changed, FIELD=VALUE (repeatable, applied after the keys above; "
              "as exo-sim's --learner-set): " +
                  learning::ddpg_setting_list());
  options
      .add("feasibility_weight", s.feasibility_weight,
           "weight of the actor's feasibility term: the distance of its gains from the "
           "controller's stability projection of them (0: off; 1dof only)")
      ->check(service::non_negative());
  options
      .add("default_alpha", s.default_alpha,
           "feasibility term: the controller's default alpha (its alpha option)")
      ->check(CLI::Range(1.0, 100.0));
  options.add("default_p", s.default_p, "feasibility term: the controller's default P, N m/rad")
      ->check(service::non_negative());
  options.add("default_d", s.default_d, "feasibility term: the controller's default D, N m s/rad")
      ->check(service::non_negative());
  options.add("stability_margin_min", s.stability_margin_min,
              "feasibility term: the controller's stability_margin_min");
  // The learner's configuration, checked before real time, security or DDS (one line, exit 2).
  struct Configured {
    learning::DdpgConfig preset, config;
    std::unique_ptr<learner::LearnerCore> core;
  };
  const auto configure = [&] {
    Configured c;
    c.preset = learning::ddpg_preset(s.plant, s.seed);
    learning::DdpgConfig& config = c.config;
    config = c.preset;
    // The preset's fields these keys change, by the name mapping `exo-sim experiment
    // table-c1 --learner-set` uses; each change is validated on its own.
    const std::pair<const char*, double> changes[] = {
        {"discount", s.discount},
        {"target_mix", s.target_mix},
        {"actor_learning_rate", s.actor_learning_rate},
        {"critic_learning_rate", s.critic_learning_rate},
        {"alpha_max", s.alpha_max},
        {"p_max", s.p_max},
        {"d_max", s.d_max},
        {"batch_size", s.batch_size > 0 ? s.batch_size : -1.0},
    };
    for (const auto& [field, value] : changes) {
      if (value >= 0) learning::apply_ddpg_setting(config, field, value);
    }
    for (const std::string& assignment : s.learner_set)
      learning::apply_ddpg_setting(config, assignment);
    if (s.updates_per_second < 0)
      s.updates_per_second = learning::learner_updates_per_second(s.plant);
    if (!(s.updates_per_second >= 0) || !std::isfinite(s.updates_per_second) ||
        s.policy_period_ms < 10 || s.status_period_ms < 10 || !(s.checkpoint_period_s > 0)) {
      throw std::invalid_argument(
          "updates_per_second >= 0, policy/status periods >= 10 ms, checkpoint period > 0");
    }
    config.feasibility_weight = s.feasibility_weight;
    config.validate();
    auto learner_core =
        std::make_unique<learner::LearnerCore>(config, s.joints, learning::joint_features(s.plant));
    if (s.feasibility_weight > 0.0) {
      if (s.plant != "1dof") {
        throw std::invalid_argument(
            "feasibility_weight > 0 needs --plant 1dof: on HUALEX the default gains fail the "
            "small-gain check themselves, so there is no projection to pull towards");
      }
      // stability_projector throws when the defaults fail the check.
      learner_core->set_action_projector(controller::stability_projector(
          controller::stability_models_for(s.plant.c_str())[0],
          {s.default_alpha, s.default_p, s.default_d}, s.stability_margin_min));
    }
    c.core = std::move(learner_core);
    return c;
  };
  return service::run_node(
      options, argc, argv, configure, [&](service::Node& node, Configured& configured) {
        auto& log = node.log();
        const learning::DdpgConfig& preset = configured.preset;
        const learning::DdpgConfig& config = configured.config;
        std::unique_ptr<learner::LearnerCore>& core = configured.core;
        if (!s.checkpoint.empty() && std::filesystem::exists(s.checkpoint) && !s.fresh) {
          try {
            core->resume(learner::read_checkpoint(s.checkpoint));
            log.info("resumed from checkpoint {}: {} updates, {} transitions", s.checkpoint,
                     core->agent().update_count(), core->agent().transitions_observed());
          } catch (const learner::CheckpointStateSizeMismatch& e) {
            // A configuration error (exit 2, and systemd does not restart it): the checkpoint was
            // written by a learner of another state size, e.g. HUALEX's before it learned with the
            // joint's identity. Its networks would see the joint's identity where they learned
            // nothing, or miss it: never reinterpreted.
            throw service::ConfigError(
                "checkpoint " + s.checkpoint + " holds an actor-critic of " +
                describe_state(e.stored()) + ", this learner (--plant " + s.plant +
                ") builds one of " + describe_state(e.expected()) +
                "; it is not reinterpreted: pass --fresh to start from random "
                "weights (or move the file away)");
          } catch (const std::exception& e) {
            log.error("checkpoint {} unusable ({}); move it away or pass --fresh", s.checkpoint,
                      e.what());
            return service::kExitFailure;
          }
        }

        rt::BoundedQueue<learner::TransitionSample> inbox(kInboxCapacity);
        std::vector<learner::TransitionSample> work;
        work.reserve(kInboxCapacity);
        std::atomic<uint64_t> batches{0};
        dds::Reader batch_reader(node.dds(), topics::kTransitionBatch,
                                 [&](const msg::TransitionBatch& b, const dds::SampleMeta&) {
                                   batches.fetch_add(1, std::memory_order_relaxed);
                                   for (const auto& t : b.transitions()) {
                                     learner::TransitionSample x;
                                     x.joint = t.joint();
                                     for (int i = 0; i < 3; ++i) {
                                       x.state[i] = t.state()[static_cast<size_t>(i)];
                                       x.action[i] = t.action()[static_cast<size_t>(i)];
                                       x.next_state[i] = t.next_state()[static_cast<size_t>(i)];
                                     }
                                     x.reward = t.reward();
                                     inbox.push(x);  // full: dropped and counted
                                   }
                                 });
        dds::Writer policy_writer(node.dds(), topics::kPolicySnapshot);
        dds::Writer status_writer(node.dds(), topics::kLearnerStatus);
        // Which learner this is, last on the line (exo-demo copies it into summary.json's
        // learner_run): every setting that differs from the plant's preset, or none.
        std::string changes_text = learning::ddpg_setting_changes_text(preset, config);
        if (config.feasibility_weight > 0.0) {
          const std::string feasibility =
              "feasibility_weight=" + learning::ddpg_setting_text(config.feasibility_weight);
          changes_text = changes_text == "none" ? feasibility : changes_text + " " + feasibility;
        }
        log.info(
            "running: {} joint(s), {} updates/s{}, {}, snapshot every {} ms{}, preset {} changes: "
            "{}",
            s.joints, s.updates_per_second,
            s.updates_per_second == 0 ? " (frozen: the initial actor, never updated)" : "",
            describe_state(core->state_size()), s.policy_period_ms,
            s.checkpoint.empty() ? "" : ", checkpoint " + s.checkpoint, s.plant, changes_text);
        node.ready("waiting for transitions");

        using clock = std::chrono::steady_clock;
        const auto start = clock::now();
        auto next_policy = start + std::chrono::milliseconds(s.policy_period_ms);
        auto next_status = start + std::chrono::milliseconds(s.status_period_ms);
        auto next_checkpoint = start + std::chrono::duration_cast<clock::duration>(
                                           std::chrono::duration<double>(s.checkpoint_period_s));
        double update_credit = 0;
        auto last = start;
        uint64_t last_published_version = 0;
        const bool frozen = s.updates_per_second == 0;
        msg::PolicySnapshot snapshot_msg;
        auto save_checkpoint = [&] {
          if (s.checkpoint.empty()) return;
          try {
            learner::write_checkpoint_atomic(s.checkpoint, core->checkpoint());
          } catch (const std::exception& e) {
            log.warn("checkpoint not written: {}", e.what());
          }
        };
        while (node.running()) {
          inbox.drain(work);
          if (!work.empty()) {
            const uint64_t rejected_before = core->counters().transitions_rejected;
            core->add(work);
            const uint64_t rejected = core->counters().transitions_rejected;
            // The first rejection, then each time the total passes a power of two: a broken
            // controller sending nothing but bad transitions must not flood the log.
            if (rejected != rejected_before &&
                (rejected_before == 0 || (rejected ^ rejected_before) > rejected_before)) {
              log.warn(
                  "transitions rejected (non-finite, joint index out of range or action outside "
                  "the box): {} "
                  "so far, {} in this inbox drain of {}",
                  rejected, rejected - rejected_before, work.size());
            }
            work.clear();
          }
          const auto now = clock::now();
          update_credit += s.updates_per_second * std::chrono::duration<double>(now - last).count();
          last = now;
          const int due = static_cast<int>(std::min(update_credit, 50.0));
          if (due > 0) {
            const int done = core->train(due);
            update_credit -= due;
            if (done == 0) update_credit = 0;  // replay not ready: no backlog of updates
          }
          if (now >= next_policy) {
            next_policy += std::chrono::milliseconds(s.policy_period_ms);
            // Learning: each new version after updates. Frozen (--updates-per-second 0, the control
            // run of a learning claim): the initial actor, from when a learning run would publish
            // its first snapshot (the replay holds min_replay_size transitions, so updates could
            // start), every period like a learning run's (a snapshot not refreshed goes stale in
            // the controller); the controller explores around it with the same noise schedule as
            // around a learned one.
            const bool frozen_ready = frozen && core->counters().transitions_received >=
                                                    static_cast<uint64_t>(config.min_replay_size);
            if (frozen_ready || (core->policy_version() != last_published_version &&
                                 core->counters().updates > 0)) {
              const auto blob = core->snapshot();
              snapshot_msg.version(core->policy_version());
              snapshot_msg.blob(blob);
              policy_writer.publish(snapshot_msg);
              last_published_version = core->policy_version();
            }
          }
          if (now >= next_status) {
            next_status += std::chrono::milliseconds(s.status_period_ms);
            double actor = NAN, critic = NAN;
            core->recent_losses(actor, critic);
            msg::LearnerStatus st;
            st.transitions_received(core->counters().transitions_received);
            st.updates(core->counters().updates);
            st.policy_version(last_published_version);
            st.actor_loss(actor);
            st.critic_loss(critic);
            st.transitions_rejected(core->counters().transitions_rejected);
            status_writer.publish(st);
            node.status("updates " + std::to_string(core->counters().updates));
          }
          if (now >= next_checkpoint) {
            next_checkpoint += std::chrono::duration_cast<clock::duration>(
                std::chrono::duration<double>(s.checkpoint_period_s));
            save_checkpoint();
          }
          node.watchdog();
          std::this_thread::sleep_for(std::chrono::milliseconds(2));
        }
        node.stopping();
        save_checkpoint();
        log.info(
            "stopped: {} batches, {} transitions ({} rejected, {} dropped in the inbox), {} "
            "updates, policy v{}{}",
            batches.load(), core->counters().transitions_received,
            core->counters().transitions_rejected, inbox.dropped(), core->counters().updates,
            last_published_version, s.checkpoint.empty() ? "" : ", checkpoint saved");
        return service::kExitOk;
      });
}
