#include "controller/embedded_agents.hpp"

#include <cmath>
#include <stdexcept>

namespace exo::controller {
namespace {

void load(const TransitionRecord& t, Eigen::VectorXd& state, Eigen::VectorXd& action,
          Eigen::VectorXd& next) {
  state << t.state[0], t.state[1], t.state[2];
  action << t.action[0], t.action[1], t.action[2];
  next << t.next_state[0], t.next_state[1], t.next_state[2];
}

}  // namespace

DdpgRlAgent::DdpgRlAgent(learning::DdpgAgent& agent, int updates_per_rl_step, bool explore,
                         const JointFeature& joint_feature)
    : agent_(agent),
      updates_per_rl_step_(updates_per_rl_step),
      explore_(explore),
      joint_feature_(joint_feature) {
  if (updates_per_rl_step < 0)
    throw std::invalid_argument("actor-critic: updates per RL step must be >= 0");
  const auto states = agent.config().state_dim;
  if ((states != 3 && states != 4) || agent.config().action_dim != 3) {
    throw std::invalid_argument(
        "actor-critic: the agent must have 3 states (4 with the joint's identity) and 3 actions "
        "per joint");
  }
  for (const double f : joint_feature) {
    if (!std::isfinite(f)) throw std::invalid_argument("actor-critic: joint features must be finite");
  }
  state_ = Eigen::VectorXd::Zero(states);
  next_state_ = Eigen::VectorXd::Zero(states);
}

bool DdpgRlAgent::observe(const TransitionRecord& t) {
  if (t.joint >= joint_feature_.size()) return false;
  state_.head<3>() << t.state[0], t.state[1], t.state[2];
  action_ << t.action[0], t.action[1], t.action[2];
  next_state_.head<3>() << t.next_state[0], t.next_state[1], t.next_state[2];
  if (state_.size() == 4) {
    state_(3) = joint_feature_[t.joint];
    next_state_(3) = joint_feature_[t.joint];
  }
  agent_.observe(state_, action_, t.reward, next_state_);
  return true;
}

void DdpgRlAgent::end_of_transitions() { agent_.train(updates_per_rl_step_); }

bool DdpgRlAgent::act(int joint, const control::JointKinematics& s,
                      const control::MultiControllerGains&, double,
                      control::MultiControllerGains& gains) {
  if (joint < 0 || joint >= static_cast<int>(joint_feature_.size())) return false;
  state_.head<3>() << s.position, s.velocity, s.acceleration;
  if (state_.size() == 4) state_(3) = joint_feature_[static_cast<size_t>(joint)];
  agent_.act(state_, explore_, action_);
  gains = {action_(0), action_(1), action_(2)};
  return true;
}

JointRoutedRlAgent::JointRoutedRlAgent(const std::array<RlAgent*, 4>& agent_of_joint)
    : agent_of_joint_(agent_of_joint) {
  size_t n = 0;
  for (RlAgent* agent : agent_of_joint_) {
    if (agent == nullptr) continue;
    bool seen = false;
    for (size_t i = 0; i < n; ++i) seen = seen || distinct_[i] == agent;
    if (!seen) distinct_[n++] = agent;
  }
  if (n == 0) throw std::invalid_argument("joint-routed agent: no joint has an agent");
}

bool JointRoutedRlAgent::observe(const TransitionRecord& t) {
  if (t.joint >= agent_of_joint_.size() || agent_of_joint_[t.joint] == nullptr) return false;
  return agent_of_joint_[t.joint]->observe(t);
}

void JointRoutedRlAgent::end_of_transitions() {
  for (RlAgent* agent : distinct_) {
    if (agent != nullptr) agent->end_of_transitions();
  }
}

bool JointRoutedRlAgent::act(int joint, const control::JointKinematics& state,
                             const control::MultiControllerGains& defaults, double now_s,
                             control::MultiControllerGains& gains) {
  if (joint < 0 || joint >= static_cast<int>(agent_of_joint_.size())) return false;
  RlAgent* agent = agent_of_joint_[static_cast<size_t>(joint)];
  return agent != nullptr && agent->act(joint, state, defaults, now_s, gains);
}

DiscreteQRlAgent::DiscreteQRlAgent(learning::DiscreteQLearner& learner, bool explore)
    : learner_(learner), explore_(explore) {}

bool DiscreteQRlAgent::observe(const TransitionRecord& t) {
  load(t, state_, action_, next_state_);
  learner_.observe(state_, action_, t.reward, next_state_);
  return true;
}

bool DiscreteQRlAgent::act(int, const control::JointKinematics& s,
                           const control::MultiControllerGains&, double,
                           control::MultiControllerGains& gains) {
  state_ << s.position, s.velocity, s.acceleration;
  const Eigen::Vector3d a = learner_.act(state_, explore_);
  gains = {a(0), a(1), a(2)};
  return true;
}

}  // namespace exo::controller
