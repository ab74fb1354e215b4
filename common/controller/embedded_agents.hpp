#pragma once
// Learners that run inside the controller's process, trained synchronously at every RL step: the
// in-process experiments (Table B1/C1, exo-sim run --learn) and a single-computer deployment.
// They see exactly what the distributed learner sees: the core's transitions.
#include <Eigen/Core>

#include "controller/rl_agent.hpp"
#include "learning/ddpg_agent.hpp"
#include "learning/discrete_q.hpp"

namespace exo::controller {

// The DDPG actor-critic of common/learning. Every joint acts with the same shared policy on its
// own state and contributes its transition to the same replay buffer; `updates_per_rl_step`
// training updates run after each RL step's transitions. `explore` adds the agent's own
// (correlated, decaying) exploration noise.
class DdpgRlAgent final : public RlAgent {
 public:
  DdpgRlAgent(learning::DdpgAgent& agent, int updates_per_rl_step, bool explore = true);
  bool observe(const TransitionRecord& transition) override;
  void end_of_transitions() override;
  bool act(int joint, const control::JointKinematics& state,
           const control::MultiControllerGains& defaults, double now_s,
           control::MultiControllerGains& gains) override;

 private:
  learning::DdpgAgent& agent_;
  int updates_per_rl_step_;
  bool explore_;
  Eigen::VectorXd state_ = Eigen::VectorXd::Zero(3), action_ = Eigen::VectorXd::Zero(3),
                  next_state_ = Eigen::VectorXd::Zero(3);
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
