#include "controller/embedded_agents.hpp"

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

DdpgRlAgent::DdpgRlAgent(learning::DdpgAgent& agent, int updates_per_rl_step, bool explore)
    : agent_(agent), updates_per_rl_step_(updates_per_rl_step), explore_(explore) {
  if (updates_per_rl_step < 0)
    throw std::invalid_argument("actor-critic: updates per RL step must be >= 0");
  if (agent.config().state_dim != 3 || agent.config().action_dim != 3) {
    throw std::invalid_argument(
        "actor-critic: the agent must have 3 states and 3 actions per joint");
  }
}

bool DdpgRlAgent::observe(const TransitionRecord& t) {
  load(t, state_, action_, next_state_);
  agent_.observe(state_, action_, t.reward, next_state_);
  return true;
}

void DdpgRlAgent::end_of_transitions() { agent_.train(updates_per_rl_step_); }

bool DdpgRlAgent::act(int, const control::JointKinematics& s, const control::MultiControllerGains&,
                      double, control::MultiControllerGains& gains) {
  state_ << s.position, s.velocity, s.acceleration;
  agent_.act(state_, explore_, action_);
  gains = {action_(0), action_(1), action_(2)};
  return true;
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
