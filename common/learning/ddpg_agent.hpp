#pragma once
// The continuous learner of the multi-controller's coefficients: a DDPG actor-critic (deterministic
// policy gradient; the paper's "actor-critic"). Not to be confused with SAC, which here is the
// sensitivity amplification controller (control/sensitivity_amplification_controller.hpp).

#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "learning/action_scaling.hpp"
#include "learning/adam.hpp"
#include "learning/convergence.hpp"
#include "learning/ddpg_losses.hpp"
#include "learning/mlp.hpp"
#include "learning/policy_snapshot.hpp"
#include "learning/random.hpp"
#include "learning/replay_buffer.hpp"

namespace exo::learning {

// Defaults are the paper's where it gives them (discount 0.9, target step 0.9) and small, fast
// choices elsewhere. The exoskeleton's state is s = (theta [rad], theta_dot [rad/s],
// theta_ddot [rad/s^2]) and its action a = (alpha [-], P [N m/rad], D [N m s/rad]).
struct DdpgConfig {
  Eigen::Index state_dim = 3;
  Eigen::Index action_dim = 3;
  std::vector<int> actor_hidden_sizes{32, 32};
  std::vector<int> critic_hidden_sizes{32, 32};
  Activation hidden_activation = Activation::kTanh;
  // Output-layer weights start uniform in +-this (keeps the first actions near mid-range).
  double output_layer_init_limit = 3e-3;

  double discount = 0.9;
  // Target soft update after every training update: target <- target_mix * online +
  // (1 - target_mix) * target. The paper's "0.9" is read as the step TOWARDS the online network
  // (Lillicrap et al.'s tau; their own default is 0.001), so 0.9 makes the targets lag one update
  // by only 10 %. For the other reading (targets keep 90 % of themselves) set target_mix = 0.1.
  double target_mix = 0.9;
  // Two of TD3's stabilisers of the actor (Fujimoto, van Hoof and Meger, "Addressing Function
  // Approximation Error in Actor-Critic Methods", ICML 2018), both off by default (plain DDPG, as
  // the presets):
  // - Delayed policy updates: the actor and both target networks step on every
  //   actor_update_interval-th update only, the critic on every one, so the actor follows a
  //   critic that had a few steps to absorb the newest transitions. The actor's loss is computed
  //   (and recorded) on every update. 1: every update.
  // - Target policy smoothing: the target actor's unit action in the TD target gets Gaussian noise
  //   of standard deviation target_policy_noise, clipped to +-target_noise_clip, the noisy action
  //   clipped to [-1, 1]: the critic's target values a neighbourhood of actions rather than a
  //   sharp peak of its own error the actor could climb. 0: off (nothing is drawn).
  int actor_update_interval = 1;
  double target_policy_noise = 0.0;
  double target_noise_clip = 0.5;
  // The critic's loss on each TD error d: d^2 within +-critic_huber_delta, linear beyond it
  // (Huber's; critic_loss_and_gradient). The recorded critic loss is this loss. 0: squared, the
  // paper's and the presets'.
  double critic_huber_delta = 0.0;

  double actor_learning_rate = 1e-3;
  double critic_learning_rate = 1e-3;
  // The actor's step size decays once learned: after k actor steps it is
  //   final + (actor_learning_rate - final) * exp(-k / actor_learning_rate_decay_steps),
  // final = actor_learning_rate_final (<= actor_learning_rate), so gains that were found stop
  // wandering with each minibatch. 0 decay steps: constant (the presets).
  double actor_learning_rate_decay_steps = 0.0;
  double actor_learning_rate_final = 1e-4;
  // Global-norm clipping of each network's gradient (each clip is counted).
  double gradient_clip_norm = 1.0;
  // Weight of the (1/B) sum |u|^2 penalty on the actor's pre-squash output (see ddpg_losses.hpp).
  double actor_saturation_penalty = 1e-3;
  // Weight of the temporal action-smoothness term (1/B) sum |a(s) - a(s')|^2 on the unit actions
  // of consecutive replayed states (see action_smoothness_loss_and_gradient); 0 disables it. The
  // recorded actor loss includes it.
  double action_smoothness_weight = 0.0;
  // Weight of the feasibility term (feasibility_loss_and_gradient): the distance of the actor's
  // actions from what the controller would run for them (set_action_projector()); 0 disables it,
  // and a weight > 0 needs a projector (train() throws without one). The recorded actor loss
  // includes it.
  double feasibility_weight = 0.0;
  // Rewards are multiplied by this before they are stored.
  double reward_scale = 1.0;

  Eigen::Index replay_capacity = 100000;
  Eigen::Index batch_size = 64;
  // train() does nothing until this many transitions were observed.
  Eigen::Index min_replay_size = 64;

  // Exploration noise, in the unit action box [-1, 1] (so 0.3 is 15 % of each action's range).
  // Its standard deviation decays as
  //   std(k) = final + (initial - final) * exp(-k / decay_steps),
  // k = number of explorative act() calls so far. The noise is the AR(1) process
  //   n_k = c * n_{k-1} + sqrt(1 - c^2) * std(k) * N(0, 1),  c = exploration_correlation,
  // white Gaussian for c = 0, a discretised Ornstein-Uhlenbeck process for 0 < c < 1; in both
  // cases its stationary standard deviation is std(k). Noisy unit actions are clipped to [-1, 1]
  // (counted in exploration_clip_count()).
  double exploration_std_initial = 0.3;
  double exploration_std_final = 0.05;
  double exploration_decay_steps = 2000.0;
  double exploration_correlation = 0.0;

  // The state is divided by these fixed scales before the networks see it (theta, theta_dot,
  // theta_ddot: roughly the amplitudes of a 0.5 rad, 2 pi rad/s sine).
  Eigen::VectorXd state_scale = (Eigen::VectorXd(3) << 0.5, 3.2, 20.0).finished();
  // Action bounds per dimension; index 0 is alpha and must stay >= 1 for the exoskeleton.
  Eigen::VectorXd action_low = (Eigen::VectorXd(3) << 1.0, 0.0, 0.0).finished();
  Eigen::VectorXd action_high = (Eigen::VectorXd(3) << 10.0, 100.0, 10.0).finished();
  // When true (the exoskeleton layout), validate() requires action_low[0] >= 1: alpha < 1 would
  // flip the sign of the SAC torque (1 - 1/alpha) and make the exoskeleton oppose its pilot.
  bool first_action_is_alpha = true;

  std::uint64_t seed = 1;

  // Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

// One training update's losses. transitions_observed maps the update onto time (RL step 10 ms:
// time_s = transitions_observed * 0.01).
struct LossRecord {
  std::int64_t update_index;          // 1-based count of updates
  std::int64_t transitions_observed;  // observe() calls before this update
  double actor_loss;
  double critic_loss;
};

struct TrainingResult {
  int updates_performed = 0;  // 0 while the replay buffer is below min_replay_size
  double mean_actor_loss = 0.0;
  double mean_critic_loss = 0.0;
};

// DDPG (Lillicrap et al. 2016) with tanh-squashed bounded actions, as a pure core: no I/O, no
// clocks, deterministic given config.seed and the call sequence.
//
// Per update: sample a batch from the replay buffer; one Adam step on the critic's TD loss; one
// Adam step on the actor's deterministic-policy-gradient loss through the updated critic; then
// soft-update both targets. See ddpg_losses.hpp for the losses.
class DdpgAgent {
 public:
  explicit DdpgAgent(DdpgConfig config);

  // The action to apply, within [action_low, action_high]. With explore = false this is the
  // deterministic policy, equal bit-for-bit to a Policy decoded from snapshot(). The three-argument
  // form is allocation-free.
  Eigen::VectorXd act(const Eigen::Ref<const Eigen::VectorXd>& state, bool explore);
  void act(const Eigen::Ref<const Eigen::VectorXd>& state, bool explore, Eigen::Ref<Eigen::VectorXd> action);

  // Stores a transition (raw units: the action as applied). Allocation-free. Actions outside the
  // bounds (e.g. safe default gains) are clamped into them for learning and counted. Throws
  // std::invalid_argument on wrong sizes or non-finite values.
  void observe(const Eigen::Ref<const Eigen::VectorXd>& state, const Eigen::Ref<const Eigen::VectorXd>& action,
               double reward, const Eigen::Ref<const Eigen::VectorXd>& next_state);

  // What the controller runs for a raw action (e.g. controller::stability_projector()), for the
  // feasibility term; an empty function removes it.
  void set_action_projector(ActionProjector projector) { projector_ = std::move(projector); }
  bool has_action_projector() const { return static_cast<bool>(projector_); }
  // Runs up to `updates` updates (none until min_replay_size transitions were observed). Throws
  // std::logic_error when feasibility_weight > 0 and no projector is set.
  TrainingResult train(int updates);

  const std::vector<LossRecord>& loss_history() const { return loss_history_; }
  // The loss histories as time series for convergence_time_s(): time_s = transitions_observed *
  // rl_step_s (0.01 s at the paper's 100 Hz RL rate).
  std::vector<LossSample> actor_loss_series(double rl_step_s) const;
  std::vector<LossSample> critic_loss_series(double rl_step_s) const;

  // A policy snapshot of the current actor (policy version = update_count()).
  std::vector<std::uint8_t> snapshot(WeightEncoding encoding = WeightEncoding::kFloat64) const;

  // Everything needed to continue the run bit-identically: the four networks, both Adam states,
  // the random engine, exploration state, counters, loss history and (optionally) the replay
  // buffer. The loading agent must have been built with the same dimensions, layer sizes,
  // activation, state scales, action bounds and replay capacity (else std::runtime_error);
  // hyperparameters such as learning rates come from the loading agent's own config. A checkpoint
  // saved without the replay buffer loads with an empty buffer.
  std::vector<std::uint8_t> save_checkpoint(bool include_replay = true) const;
  void load_checkpoint(const std::vector<std::uint8_t>& bytes);

  const DdpgConfig& config() const { return config_; }
  const Mlp& actor() const { return actor_; }
  const Mlp& critic() const { return critic_; }
  const Mlp& target_actor() const { return target_actor_; }
  const Mlp& target_critic() const { return target_critic_; }
  const ReplayBuffer& replay() const { return replay_; }

  std::int64_t update_count() const { return update_count_; }
  // The step size of the actor's last step (actor_learning_rate_decay_steps > 0: decayed), and
  // how many steps the actor took (fewer than updates with actor_update_interval > 1).
  double actor_learning_rate_now() const { return actor_optimizer_.config().learning_rate; }
  std::int64_t actor_step_count() const { return actor_optimizer_.step_count(); }
  std::int64_t transitions_observed() const { return replay_.total_pushed(); }
  double exploration_std() const;
  std::int64_t exploration_clip_count() const { return exploration_clip_count_; }
  std::int64_t observed_action_clamp_count() const { return observed_action_clamp_count_; }
  std::int64_t actor_gradient_clip_count() const { return actor_gradient_clip_count_; }
  std::int64_t critic_gradient_clip_count() const { return critic_gradient_clip_count_; }

 private:
  void update_once(double& actor_loss, double& critic_loss);

  DdpgConfig config_;
  ActionScaling scaling_;
  DeterministicRng rng_;        // initial weights, minibatch sampling
  DeterministicRng noise_rng_;  // exploration noise only: the same draws with or without updates
  Mlp actor_;
  Mlp critic_;
  Mlp target_actor_;
  Mlp target_critic_;
  AdamOptimizer actor_optimizer_;
  AdamOptimizer critic_optimizer_;
  ReplayBuffer replay_;
  ActionProjector projector_;

  // Preallocated scratch.
  MlpWorkspace act_workspace_;
  ReplayBatch batch_;
  DdpgLossWorkspace loss_workspace_;
  Eigen::VectorXd actor_gradient_;
  Eigen::VectorXd critic_gradient_;
  Eigen::VectorXd unit_action_;
  Eigen::VectorXd normalised_state_;
  Eigen::VectorXd normalised_next_state_;
  Eigen::VectorXd clamped_action_;

  Eigen::VectorXd exploration_noise_;
  Eigen::MatrixXd target_action_noise_;  // action_dim x batch_size: target policy smoothing
  std::int64_t exploration_steps_ = 0;
  std::int64_t update_count_ = 0;
  std::int64_t exploration_clip_count_ = 0;
  std::int64_t observed_action_clamp_count_ = 0;
  std::int64_t actor_gradient_clip_count_ = 0;
  std::int64_t critic_gradient_clip_count_ = 0;
  std::vector<LossRecord> loss_history_;
};

// The state size of the actor-critic a checkpoint holds (its actor's input layer), from the
// checkpoint's shape header, so a caller can refuse a checkpoint of another state size with its
// own words before load_checkpoint(). Throws std::runtime_error when the bytes do not start like
// an actor-critic checkpoint.
Eigen::Index checkpoint_state_dim(const std::vector<std::uint8_t>& bytes);

}  // namespace exo::learning
