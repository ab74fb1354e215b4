#pragma once
#include <functional>

#include <Eigen/Core>

#include "learning/action_scaling.hpp"
#include "learning/mlp.hpp"
#include "learning/replay_buffer.hpp"

namespace exo::learning {

// Scratch space for the DDPG losses on one batch size: every network evaluation has its own
// workspace, so forward activations survive until their backward pass.
struct DdpgLossWorkspace {
  DdpgLossWorkspace(const Mlp& actor, const Mlp& critic, Eigen::Index batch_size);

  Eigen::Index batch_size() const { return td_targets.size(); }

  MlpWorkspace target_actor;      // mu'(s')
  MlpWorkspace target_critic;     // Q'(s', tanh(mu'(s')))
  MlpWorkspace critic;            // Q(s, a) on replayed actions
  MlpWorkspace actor;             // mu(s)
  MlpWorkspace critic_of_actor;   // Q(s, tanh(mu(s)))
  MlpWorkspace actor_next;        // mu(s') for the action-smoothness term
  Eigen::VectorXd td_targets;     // y
  Eigen::MatrixXd output_gradient_critic;  // 1 x batch
  Eigen::MatrixXd output_gradient_actor;   // action_dim x batch
  Eigen::MatrixXd output_gradient_actor_next;  // action_dim x batch
  Eigen::VectorXd smoothness_gradient;         // actor parameter count
  Eigen::VectorXd action, projected, projected_unit;  // action_dim: the feasibility term's scratch
};

// Critic loss L_c = (1/B) sum_i (Q(s_i, a_i) - y_i)^2 with the TD target
// y_i = r_i + discount * Q'(s'_i, tanh(mu'(s'_i))) from the target networks, held constant
// (no gradient through y). Writes dL_c/dtheta_critic into *gradient when non-null. With
// target_action_noise (action_dim x batch, non-null: target policy smoothing) the target action
// is clip(tanh(mu'(s'_i)) + noise_i, -1, 1). With huber_delta > 0 each squared TD error d^2 with
// |d| > huber_delta becomes 2 huber_delta |d| - huber_delta^2 (Huber's loss, scaled to equal d^2
// inside the band): the gradient of a TD error is capped at that of +-huber_delta, so a few large
// errors (a reward spike) move the critic no more than a TD error of huber_delta does. 0: squared.
double critic_loss_and_gradient(const Mlp& critic, const Mlp& target_actor,
                                const Mlp& target_critic, const ReplayBatch& batch, double discount,
                                DdpgLossWorkspace& workspace, Eigen::VectorXd* gradient,
                                const Eigen::MatrixXd* target_action_noise = nullptr,
                                double huber_delta = 0.0);

// Actor loss L_a = -(1/B) sum_i Q(s_i, tanh(u_i)) + saturation_penalty * (1/B) sum_i |u_i|^2,
// u_i = mu(s_i) the pre-squash output. The penalty keeps u out of the flat tails of tanh, where the
// deterministic policy gradient vanishes. dL_a/dtheta_actor goes through dQ/da (the critic's input
// gradient) and the tanh squash: dL/du = -(1/B) dQ/da .* (1 - tanh(u)^2) + (2 penalty / B) u.
double actor_loss_and_gradient(const Mlp& actor, const Mlp& critic, const Eigen::MatrixXd& states,
                               double saturation_penalty, DdpgLossWorkspace& workspace, Eigen::VectorXd* gradient);

// Temporal action smoothness (the "CAPS" regulariser of Mysore et al., ICRA 2021):
//   L_T = weight * (1/B) sum_i |tanh(mu(s_i)) - tanh(mu(s'_i))|^2,
// the squared change of the unit action between consecutive replayed states. The DDPG actor loss
// alone leaves the policy free wherever the critic's dQ/da is flat or noisy, and on the rig the
// estimated theta_ddot carries a few rad/s^2 of noise from step to step: the actor then turns
// that noise into gains jumping every RL step. L_T makes state dependence cost something, so the
// policy varies with the state only where the critic says it pays. Both consecutive states pass
// through the actor and the gradient is
//   dL_T/du_i  =  (2 weight / B) (a_i - a'_i) .* (1 - a_i^2),
//   dL_T/du'_i = -(2 weight / B) (a_i - a'_i) .* (1 - a'_i^2),   a = tanh(u), a' = tanh(u').
// ADDS dL_T/dtheta_actor to *gradient when non-null (so it composes with the actor loss); returns
// L_T. Allocation-free.
double action_smoothness_loss_and_gradient(const Mlp& actor, const Eigen::MatrixXd& states,
                                           const Eigen::MatrixXd& next_states, double weight,
                                           DdpgLossWorkspace& workspace, Eigen::VectorXd* gradient);

// The gains a controller would run for a raw action (raw units, in place), e.g. its stability
// projection (controller/controller_core.hpp): what the feasibility term pulls the actor towards.
using ActionProjector = std::function<void(Eigen::Ref<Eigen::VectorXd> action)>;

// Feasibility term L_f = weight * (1/B) sum_i |tanh(u_i) - t_i|^2 on the unit actions of the
// batch's states, t_i = unit(project(raw(tanh(u_i)))) the unit action the controller would run,
// held constant: dL_f/du = (2 weight / B) (tanh(u) - t) .* (1 - tanh(u)^2). Zero where the actor's
// action runs unchanged. Without it the critic learns the projected actions the transitions
// record, but the actor's gradient is taken at its own output outside the set, and nothing pulls
// an actor that drifted out back in (README, "Safety"). Adds dL_f/dtheta_actor to *gradient when
// non-null. No allocation (the projector's own aside).
double feasibility_loss_and_gradient(const Mlp& actor, const Eigen::MatrixXd& states,
                                     const ActionScaling& scaling, const ActionProjector& project,
                                     double weight, DdpgLossWorkspace& workspace,
                                     Eigen::VectorXd* gradient);

}  // namespace exo::learning
