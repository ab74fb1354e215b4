#pragma once
// Learners that run inside the controller's process, trained synchronously at every RL step: the
// in-process experiments (Table B1/C1, exo-sim run --learn) and a single-computer deployment.
// They see exactly what the distributed learner sees: the core's transitions.
#include <Eigen/Core>

#include <array>

#include "controller/rl_agent.hpp"
#include "learning/ddpg_agent.hpp"
#include "learning/discrete_q.hpp"
#include "learning/presets.hpp"

namespace exo::controller {

// The DDPG actor-critic of common/learning. Every joint acts with the same shared policy on its
// own state and contributes its transition to the same replay buffer; `updates_per_rl_step`
// training updates run after each RL step's transitions. `explore` adds the agent's own
// (correlated, decaying) exploration noise.
//
// Joint identity: an agent with 4 states sees (theta, theta', theta'', f_j), f_j the joint's entry
// of `joint_feature` (HUALEX: learning::hualex_joint_features(), -1 for a hip, +1 for a knee), so
// one policy can act differently for the joints it serves; an agent with 3 states ignores
// `joint_feature`. The distributed path sees the same: the learner appends f_j to each
// transition's state (services/learner) and the controller passes it to the policy
// (SnapshotPolicyAgent).
class DdpgRlAgent final : public RlAgent {
 public:
  using JointFeature = learning::JointFeatures;
  DdpgRlAgent(learning::DdpgAgent& agent, int updates_per_rl_step, bool explore = true,
              const JointFeature& joint_feature = {});
  bool observe(const TransitionRecord& transition) override;
  void end_of_transitions() override;
  bool act(int joint, const control::JointKinematics& state,
           const control::MultiControllerGains& defaults, double now_s,
           control::MultiControllerGains& gains) override;

 private:
  learning::DdpgAgent& agent_;
  int updates_per_rl_step_;
  bool explore_;
  JointFeature joint_feature_;
  Eigen::VectorXd state_, action_ = Eigen::VectorXd::Zero(3), next_state_;
};

// Several learners, each serving some of the joints (e.g. one actor-critic for the hips, one for
// the knees): act() and observe() go to the joint's agent, end_of_transitions() to each agent
// once. Joints without an agent (nullptr) get no action: the core holds their defaults and drops
// their transitions (counted by the core).
class JointRoutedRlAgent final : public RlAgent {
 public:
  explicit JointRoutedRlAgent(const std::array<RlAgent*, 4>& agent_of_joint);
  bool observe(const TransitionRecord& transition) override;
  void end_of_transitions() override;
  bool act(int joint, const control::JointKinematics& state,
           const control::MultiControllerGains& defaults, double now_s,
           control::MultiControllerGains& gains) override;

 private:
  std::array<RlAgent*, 4> agent_of_joint_;
  std::array<RlAgent*, 4> distinct_{};  // each agent once, in joint order
};

// The paper's discrete comparator: tabular Q-learning of alpha (P, D fixed by its config).
class DiscreteQRlAgent final : public RlAgent {
 public:
  explicit DiscreteQRlAgent(learning::DiscreteQLearner& learner, bool explore = true);
  bool observe(const TransitionRecord& transition) override;
  bool act(int joint, const control::JointKinematics& state,
           const control::MultiControllerGains& defaults, double now_s,
           control::MultiControllerGains& gains) override;

 private:
  learning::DiscreteQLearner& learner_;
  bool explore_;
  Eigen::VectorXd state_ = Eigen::VectorXd::Zero(3), action_ = Eigen::VectorXd::Zero(3),
                  next_state_ = Eigen::VectorXd::Zero(3);
};

}  // namespace exo::controller
