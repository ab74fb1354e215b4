#include "learning/ddpg_losses.hpp"

#include <cmath>
#include <stdexcept>

namespace exo::learning {

DdpgLossWorkspace::DdpgLossWorkspace(const Mlp& actor_network, const Mlp& critic_network,
                                     Eigen::Index batch)
    : target_actor(actor_network, batch),
      target_critic(critic_network, batch),
      critic(critic_network, batch),
      actor(actor_network, batch),
      critic_of_actor(critic_network, batch),
      actor_next(actor_network, batch),
      td_targets(Eigen::VectorXd::Zero(batch)),
      output_gradient_critic(Eigen::MatrixXd::Zero(1, batch)),
      output_gradient_actor(Eigen::MatrixXd::Zero(actor_network.output_size(), batch)),
      output_gradient_actor_next(Eigen::MatrixXd::Zero(actor_network.output_size(), batch)),
      smoothness_gradient(Eigen::VectorXd::Zero(actor_network.parameter_count())),
      action(Eigen::VectorXd::Zero(actor_network.output_size())),
      projected(Eigen::VectorXd::Zero(actor_network.output_size())),
      projected_unit(Eigen::VectorXd::Zero(actor_network.output_size())) {
  if (critic_network.input_size() != actor_network.input_size() + actor_network.output_size() ||
      critic_network.output_size() != 1) {
    throw std::invalid_argument("DdpgLossWorkspace: the critic must map (state, action) to one value");
  }
}

double critic_loss_and_gradient(const Mlp& critic, const Mlp& target_actor,
                                const Mlp& target_critic, const ReplayBatch& batch, double discount,
                                DdpgLossWorkspace& workspace, Eigen::VectorXd* gradient,
                                const Eigen::MatrixXd* target_action_noise, double huber_delta) {
  if (batch.size() != workspace.batch_size()) {
    throw std::invalid_argument("critic_loss_and_gradient: batch and workspace sizes differ");
  }
  if (target_action_noise != nullptr && (target_action_noise->rows() != batch.actions.rows() ||
                                         target_action_noise->cols() != batch.size())) {
    throw std::invalid_argument(
        "critic_loss_and_gradient: target_action_noise is not action_dim x batch");
  }
  const Eigen::Index state_dim = batch.states.rows();
  const Eigen::Index action_dim = batch.actions.rows();
  const auto batch_size = static_cast<double>(batch.size());

  workspace.target_actor.input() = batch.next_states;
  target_actor.forward(workspace.target_actor);
  workspace.target_critic.input().topRows(state_dim) = batch.next_states;
  workspace.target_critic.input().bottomRows(action_dim) = workspace.target_actor.output().array().tanh().matrix();
  if (target_action_noise != nullptr) {
    workspace.target_critic.input().bottomRows(action_dim) =
        (workspace.target_critic.input().bottomRows(action_dim) + *target_action_noise)
            .cwiseMax(-1.0)
            .cwiseMin(1.0);
  }
  target_critic.forward(workspace.target_critic);
  workspace.td_targets = batch.rewards + discount * workspace.target_critic.output().row(0).transpose();

  workspace.critic.input().topRows(state_dim) = batch.states;
  workspace.critic.input().bottomRows(action_dim) = batch.actions;
  critic.forward(workspace.critic);
  workspace.output_gradient_critic = workspace.critic.output() - workspace.td_targets.transpose();
  double loss = 0.0;
  if (huber_delta > 0.0) {
    for (Eigen::Index i = 0; i < workspace.output_gradient_critic.size(); ++i) {
      double& d = workspace.output_gradient_critic.data()[i];
      const double a = std::abs(d);
      if (a <= huber_delta) {
        loss += d * d;
      } else {
        loss += 2.0 * huber_delta * a - huber_delta * huber_delta;
        d = std::copysign(huber_delta, d);  // the capped error the gradient uses
      }
    }
    loss /= batch_size;
  } else {
    loss = workspace.output_gradient_critic.squaredNorm() / batch_size;
  }
  if (gradient != nullptr) {
    workspace.output_gradient_critic *= 2.0 / batch_size;
    critic.backward(workspace.critic, workspace.output_gradient_critic, gradient, false);
  }
  return loss;
}

double actor_loss_and_gradient(const Mlp& actor, const Mlp& critic, const Eigen::MatrixXd& states,
                               double saturation_penalty, DdpgLossWorkspace& workspace, Eigen::VectorXd* gradient) {
  if (states.cols() != workspace.batch_size()) {
    throw std::invalid_argument("actor_loss_and_gradient: batch and workspace sizes differ");
  }
  const Eigen::Index state_dim = states.rows();
  const Eigen::Index action_dim = actor.output_size();
  const auto batch_size = static_cast<double>(states.cols());

  workspace.actor.input() = states;
  actor.forward(workspace.actor);
  const Eigen::MatrixXd& pre_squash = workspace.actor.output();
  workspace.critic_of_actor.input().topRows(state_dim) = states;
  workspace.critic_of_actor.input().bottomRows(action_dim) = pre_squash.array().tanh().matrix();
  critic.forward(workspace.critic_of_actor);
  const double loss = -workspace.critic_of_actor.output().sum() / batch_size +
                      saturation_penalty * pre_squash.squaredNorm() / batch_size;
  if (gradient != nullptr) {
    workspace.output_gradient_critic.setConstant(-1.0 / batch_size);
    critic.backward(workspace.critic_of_actor, workspace.output_gradient_critic, nullptr, true);
    const auto unit_action = workspace.critic_of_actor.input().bottomRows(action_dim).array();
    workspace.output_gradient_actor =
        (workspace.critic_of_actor.input_gradient().bottomRows(action_dim).array() * (1.0 - unit_action.square()) +
         (2.0 * saturation_penalty / batch_size) * pre_squash.array())
            .matrix();
    actor.backward(workspace.actor, workspace.output_gradient_actor, gradient, false);
  }
  return loss;
}

double action_smoothness_loss_and_gradient(const Mlp& actor, const Eigen::MatrixXd& states,
                                           const Eigen::MatrixXd& next_states, double weight,
                                           DdpgLossWorkspace& workspace, Eigen::VectorXd* gradient) {
  if (states.cols() != workspace.batch_size() || next_states.cols() != workspace.batch_size()) {
    throw std::invalid_argument("action_smoothness_loss_and_gradient: batch and workspace sizes differ");
  }
  if (gradient != nullptr && gradient->size() != actor.parameter_count()) {
    throw std::invalid_argument("action_smoothness_loss_and_gradient: the gradient to add to has the wrong size");
  }
  const auto batch_size = static_cast<double>(states.cols());
  workspace.actor.input() = states;
  actor.forward(workspace.actor);
  workspace.actor_next.input() = next_states;
  actor.forward(workspace.actor_next);
  // Unit actions into the output-gradient buffers first (reused below, no temporaries).
  workspace.output_gradient_actor = workspace.actor.output().array().tanh().matrix();
  workspace.output_gradient_actor_next = workspace.actor_next.output().array().tanh().matrix();
  const double loss =
      weight * (workspace.output_gradient_actor - workspace.output_gradient_actor_next).squaredNorm() / batch_size;
  if (gradient != nullptr) {
    const double factor = 2.0 * weight / batch_size;
    // Order matters: the difference uses both unit actions before either buffer is overwritten.
    auto unit = workspace.output_gradient_actor.array();
    auto unit_next = workspace.output_gradient_actor_next.array();
    for (Eigen::Index j = 0; j < unit.cols(); ++j) {
      for (Eigen::Index i = 0; i < unit.rows(); ++i) {
        const double a = unit(i, j), a_next = unit_next(i, j);
        unit(i, j) = factor * (a - a_next) * (1.0 - a * a);
        unit_next(i, j) = -factor * (a - a_next) * (1.0 - a_next * a_next);
      }
    }
    actor.backward(workspace.actor, workspace.output_gradient_actor, &workspace.smoothness_gradient, false);
    *gradient += workspace.smoothness_gradient;
    actor.backward(workspace.actor_next, workspace.output_gradient_actor_next, &workspace.smoothness_gradient, false);
    *gradient += workspace.smoothness_gradient;
  }
  return loss;
}

double feasibility_loss_and_gradient(const Mlp& actor, const Eigen::MatrixXd& states,
                                     const ActionScaling& scaling, const ActionProjector& project,
                                     double weight, DdpgLossWorkspace& workspace,
                                     Eigen::VectorXd* gradient) {
  if (states.cols() != workspace.batch_size()) {
    throw std::invalid_argument("feasibility_loss_and_gradient: batch and workspace sizes differ");
  }
  if (gradient != nullptr && gradient->size() != actor.parameter_count()) {
    throw std::invalid_argument(
        "feasibility_loss_and_gradient: the gradient to add to has the wrong size");
  }
  if (!project) throw std::invalid_argument("feasibility_loss_and_gradient: no projector");
  const auto batch_size = static_cast<double>(states.cols());
  workspace.actor.input() = states;
  actor.forward(workspace.actor);
  auto unit = workspace.output_gradient_actor.array();
  unit = workspace.actor.output().array().tanh();
  double loss = 0.0;
  const double factor = 2.0 * weight / batch_size;
  for (Eigen::Index j = 0; j < unit.cols(); ++j) {
    scaling.unit_to_action(workspace.output_gradient_actor.col(j), workspace.action);
    workspace.projected = workspace.action;
    project(workspace.projected);
    if (workspace.projected == workspace.action) {
      unit.col(j).setZero();  // runs as chosen: exactly no loss and no gradient
      continue;
    }
    scaling.action_to_unit(workspace.projected, workspace.projected_unit);
    for (Eigen::Index i = 0; i < unit.rows(); ++i) {
      const double a = unit(i, j), d = a - workspace.projected_unit(i);
      loss += weight * d * d / batch_size;
      unit(i, j) = factor * d * (1.0 - a * a);  // the unit action is used up: now dL/du
    }
  }
  if (gradient != nullptr) {
    actor.backward(workspace.actor, workspace.output_gradient_actor, &workspace.smoothness_gradient,
                   false);
    *gradient += workspace.smoothness_gradient;
  }
  return loss;
}

}  // namespace exo::learning
