#pragma once
// The controller's side of the distributed actor/learner split (DESIGN.md): evaluates the newest
// valid policy snapshot from the learner for every joint at the RL rate (on the joint's state, and
// on its identity feature when the policy has four inputs), adds exploration noise,
// and hands the transitions to a sink (the shell's ring to the DDS batch publisher). Before the
// first snapshot it explores around the default gains (the learner needs varied actions to learn
// from); a snapshot not refreshed for policy_timeout_s is stale: default gains, no noise, and the
// state says why. Never allocates or blocks; the policy is handed over by pointer (decoding
// happens in the shell's DDS thread; the shell keeps it alive while it is set here).
#include <array>
#include <cstdint>

#include "controller/rl_agent.hpp"
#include "learning/policy_snapshot.hpp"
#include "learning/presets.hpp"
#include "learning/random.hpp"

namespace exo::controller {

struct SnapshotPolicyAgentConfig {
  double policy_timeout_s = 5.0;  // a policy not refreshed for this long is stale
  // The learner's action box (alpha, P, D): exploration before the first snapshot stays in it.
  std::array<double, 3> action_low{1.0, 0.0, 0.0};
  std::array<double, 3> action_high{10.0, 100.0, 10.0};
  // Exploration in the unit action box [-1, 1], the in-process learner's (learning::DdpgAgent):
  // k = explorative act() calls so far (one per joint per RL step), one AR(1) process
  //   n_k = c n_{k-1} + sqrt(1 - c^2) std(k) N(0, 1),
  //   std(k) = final + (initial - final) exp(-k / decay_steps),
  // c = exploration_correlation (0: white noise). The controller service takes all four from the
  // learner preset (learning::ddpg_preset), so a cluster run explores as the in-process one does.
  double exploration_std_initial = 0.3;
  double exploration_std_final = 0.05;
  double exploration_decay_steps = 2000.0;
  double exploration_correlation = 0.0;
  uint64_t seed = 1;
  // Each joint's identity feature (learning::joint_features(plant): HUALEX's -1 hip, +1 knee),
  // the fourth input of a policy that has four (what the learner appended to the joint's
  // transitions); a 3-input policy does not use them.
  learning::JointFeatures joint_features{};
};

enum class PolicyState : uint8_t { kMissing, kLearned, kStale };
const char* to_string(PolicyState state);

class SnapshotPolicyAgent final : public RlAgent {
 public:
  // Throws std::invalid_argument for an empty action box, a negative noise, a correlation outside
  // [0, 1), a timeout <= 0 or a non-finite joint feature.
  SnapshotPolicyAgent(const SnapshotPolicyAgentConfig& config, TransitionSink& sink);

  // Hands over a decoded policy (null: none), fresh as of received_at_s: policy_state() is
  // kLearned (kMissing for null) from here on until an act() finds it stale. Called on the
  // control thread between steps.
  void set_policy(learning::Policy* policy, double received_at_s);

  bool observe(const TransitionRecord& transition) override { return sink_.push(transition); }
  void end_of_transitions() override { ++rl_steps_; }
  bool act(int joint, const control::JointKinematics& state,
           const control::MultiControllerGains& defaults, double now_s,
           control::MultiControllerGains& gains) override;

  PolicyState policy_state() const { return policy_state_; }
  uint64_t policy_version() const { return policy_ != nullptr ? policy_->policy_version() : 0; }
  uint64_t invalid_policy_actions() const { return invalid_policy_actions_; }
  const SnapshotPolicyAgentConfig& config() const { return config_; }

 private:
  double exploration_std() const;

  SnapshotPolicyAgentConfig config_;
  TransitionSink& sink_;
  learning::Policy* policy_ = nullptr;
  double policy_received_s_ = 0.0;
  PolicyState policy_state_ = PolicyState::kMissing;
  learning::DeterministicRng rng_;  // exploration noise, identical on every standard library
  uint64_t rl_steps_ = 0;
  uint64_t exploration_steps_ = 0;             // explorative act() calls (k above)
  std::array<double, 3> exploration_noise_{};  // n_k
  uint64_t invalid_policy_actions_ = 0;  // a policy produced a non-finite action: default gains
};

}  // namespace exo::controller
