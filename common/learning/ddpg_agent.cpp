#include "learning/ddpg_agent.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "learning/byte_codec.hpp"

namespace exo::learning {
namespace {

constexpr std::array<std::uint8_t, 4> kCheckpointMagic{{'E', 'X', 'A', 'C'}};
// 2: the exploration noise has a random stream of its own (version 1 checkpoints still load;
// their noise stream restarts from the seed).
constexpr std::uint16_t kCheckpointVersion = 2;
// The exploration noise's seed is the agent's seed with these bits flipped (another stream).
constexpr std::uint64_t kNoiseSeedSalt = 0x9e3779b97f4a7c15ULL;

std::vector<int> layer_sizes(Eigen::Index inputs, const std::vector<int>& hidden, Eigen::Index outputs) {
  std::vector<int> sizes;
  sizes.push_back(static_cast<int>(inputs));
  sizes.insert(sizes.end(), hidden.begin(), hidden.end());
  sizes.push_back(static_cast<int>(outputs));
  return sizes;
}

const DdpgConfig& validated(const DdpgConfig& config) {
  config.validate();
  return config;
}

void require(bool condition, const std::string& message) {
  if (!condition) {
    throw std::invalid_argument("DdpgConfig: " + message);
  }
}

bool all_finite(const Eigen::Ref<const Eigen::VectorXd>& values) { return values.allFinite(); }

void write_network(ByteWriter& writer, const Mlp& network) { writer.f64_vector(network.parameters()); }

void read_network(ByteReader& reader, Mlp& network) { network.set_parameters(reader.f64_vector(network.parameter_count())); }

void write_optimizer(ByteWriter& writer, const AdamOptimizer& optimizer) {
  writer.f64_vector(optimizer.first_moment());
  writer.f64_vector(optimizer.second_moment());
  writer.i64(optimizer.step_count());
}

void read_optimizer(ByteReader& reader, AdamOptimizer& optimizer) {
  const Eigen::VectorXd first = reader.f64_vector(optimizer.first_moment().size());
  const Eigen::VectorXd second = reader.f64_vector(optimizer.second_moment().size());
  optimizer.restore(first, second, reader.i64());
}

}  // namespace

void DdpgConfig::validate() const {
  require(state_dim > 0 && action_dim > 0, "state_dim and action_dim must be positive");
  for (int size : actor_hidden_sizes) require(size > 0, "actor_hidden_sizes must be positive");
  for (int size : critic_hidden_sizes) require(size > 0, "critic_hidden_sizes must be positive");
  require(std::isfinite(output_layer_init_limit) && output_layer_init_limit >= 0.0,
          "output_layer_init_limit must be finite and >= 0");
  require(discount >= 0.0 && discount < 1.0, "discount must be in [0, 1)");
  require(target_mix > 0.0 && target_mix <= 1.0, "target_mix must be in (0, 1]");
  require(actor_update_interval >= 1, "actor_update_interval must be >= 1");
  require(std::isfinite(critic_huber_delta) && critic_huber_delta >= 0.0,
          "critic_huber_delta must be finite and >= 0 (0: squared TD errors)");
  require(std::isfinite(target_policy_noise) && target_policy_noise >= 0.0,
          "target_policy_noise must be finite and >= 0");
  require(std::isfinite(target_noise_clip) && target_noise_clip > 0.0,
          "target_noise_clip must be finite and positive");
  require(actor_learning_rate > 0.0 && critic_learning_rate > 0.0, "learning rates must be positive");
  require(std::isfinite(actor_learning_rate_decay_steps) && actor_learning_rate_decay_steps >= 0.0,
          "actor_learning_rate_decay_steps must be finite and >= 0 (0: constant)");
  require(actor_learning_rate_decay_steps == 0.0 ||
              (actor_learning_rate_final > 0.0 && actor_learning_rate_final <= actor_learning_rate),
          "actor_learning_rate_final must be in (0, actor_learning_rate] when the rate decays");
  require(gradient_clip_norm > 0.0, "gradient_clip_norm must be positive (use infinity to disable clipping)");
  require(std::isfinite(actor_saturation_penalty) && actor_saturation_penalty >= 0.0,
          "actor_saturation_penalty must be finite and >= 0");
  require(std::isfinite(action_smoothness_weight) && action_smoothness_weight >= 0.0,
          "action_smoothness_weight must be finite and >= 0");
  require(std::isfinite(feasibility_weight) && feasibility_weight >= 0.0,
          "feasibility_weight must be finite and >= 0");
  require(std::isfinite(reward_scale) && reward_scale > 0.0, "reward_scale must be finite and positive");
  require(replay_capacity > 0 && batch_size > 0, "replay_capacity and batch_size must be positive");
  require(min_replay_size >= 1 && min_replay_size <= replay_capacity, "min_replay_size must be in [1, replay_capacity]");
  require(exploration_std_initial >= 0.0 && exploration_std_final >= 0.0, "exploration stds must be >= 0");
  require(exploration_decay_steps > 0.0, "exploration_decay_steps must be positive");
  require(exploration_correlation >= 0.0 && exploration_correlation < 1.0, "exploration_correlation must be in [0, 1)");
  require(state_scale.size() == state_dim, "state_scale needs state_dim entries");
  for (Eigen::Index i = 0; i < state_scale.size(); ++i) {
    require(std::isfinite(state_scale[i]) && state_scale[i] > 0.0, "state_scale entries must be finite and positive");
  }
  require(action_low.size() == action_dim && action_high.size() == action_dim,
          "action_low and action_high need action_dim entries");
  for (Eigen::Index i = 0; i < action_dim; ++i) {
    require(std::isfinite(action_low[i]) && std::isfinite(action_high[i]) && action_low[i] < action_high[i],
            "action " + std::to_string(i) + " needs finite bounds with action_low < action_high");
  }
  require(!first_action_is_alpha || action_low[0] >= 1.0,
          "action_low[0] is the sensitivity factor alpha and must be >= 1 (set first_action_is_alpha = false "
          "for other action layouts)");
}

DdpgAgent::DdpgAgent(DdpgConfig config)
    : config_(validated(config)),
      scaling_(config_.action_low, config_.action_high),
      rng_(config_.seed),
      // Its own stream, so a run without updates (the frozen-actor control) explores with exactly
      // the noise of the learning run of the same seed; training draws only from rng_.
      noise_rng_(config_.seed ^ kNoiseSeedSalt),
      actor_(layer_sizes(config_.state_dim, config_.actor_hidden_sizes, config_.action_dim),
             config_.hidden_activation),
      critic_(layer_sizes(config_.state_dim + config_.action_dim, config_.critic_hidden_sizes, 1),
              config_.hidden_activation),
      target_actor_(actor_),
      target_critic_(critic_),
      actor_optimizer_(actor_.parameter_count(),
                       AdamConfig{config_.actor_learning_rate, 0.9, 0.999, 1e-8}),
      critic_optimizer_(critic_.parameter_count(),
                        AdamConfig{config_.critic_learning_rate, 0.9, 0.999, 1e-8}),
      replay_(config_.state_dim, config_.action_dim, config_.replay_capacity),
      act_workspace_(actor_, 1),
      batch_(config_.state_dim, config_.action_dim, config_.batch_size),
      loss_workspace_(actor_, critic_, config_.batch_size),
      actor_gradient_(Eigen::VectorXd::Zero(actor_.parameter_count())),
      critic_gradient_(Eigen::VectorXd::Zero(critic_.parameter_count())),
      unit_action_(Eigen::VectorXd::Zero(config_.action_dim)),
      normalised_state_(Eigen::VectorXd::Zero(config_.state_dim)),
      normalised_next_state_(Eigen::VectorXd::Zero(config_.state_dim)),
      clamped_action_(Eigen::VectorXd::Zero(config_.action_dim)),
      exploration_noise_(Eigen::VectorXd::Zero(config_.action_dim)),
      target_action_noise_(Eigen::MatrixXd::Zero(config_.action_dim, config_.batch_size)) {
  actor_.initialise(rng_, config_.output_layer_init_limit);
  critic_.initialise(rng_, config_.output_layer_init_limit);
  // Targets start as exact copies of the online networks.
  target_actor_ = actor_;
  target_critic_ = critic_;
}

double DdpgAgent::exploration_std() const {
  return config_.exploration_std_final + (config_.exploration_std_initial - config_.exploration_std_final) *
                                             std::exp(-static_cast<double>(exploration_steps_) /
                                                      config_.exploration_decay_steps);
}

Eigen::VectorXd DdpgAgent::act(const Eigen::Ref<const Eigen::VectorXd>& state, bool explore) {
  Eigen::VectorXd action(config_.action_dim);
  act(state, explore, action);
  return action;
}

void DdpgAgent::act(const Eigen::Ref<const Eigen::VectorXd>& state, bool explore,
                           Eigen::Ref<Eigen::VectorXd> action) {
  if (state.size() != config_.state_dim || action.size() != config_.action_dim) {
    throw std::invalid_argument("DdpgAgent::act: expected a state of size " + std::to_string(config_.state_dim) +
                                " and an action of size " + std::to_string(config_.action_dim));
  }
  if (!all_finite(state)) {
    throw std::invalid_argument("DdpgAgent::act: the state is not finite");
  }
  evaluate_deterministic_policy(actor_, act_workspace_, config_.state_scale, scaling_, state, unit_action_, action);
  if (!explore) {
    return;
  }
  const double noise_std = exploration_std();
  const double c = config_.exploration_correlation;
  const double innovation_gain = std::sqrt(1.0 - c * c) * noise_std;
  for (Eigen::Index i = 0; i < config_.action_dim; ++i) {
    exploration_noise_[i] = c * exploration_noise_[i] + innovation_gain * noise_rng_.standard_normal();
    double noisy = unit_action_[i] + exploration_noise_[i];
    if (noisy > 1.0 || noisy < -1.0) {
      noisy = noisy > 1.0 ? 1.0 : -1.0;
      ++exploration_clip_count_;
    }
    unit_action_[i] = noisy;
  }
  ++exploration_steps_;
  scaling_.unit_to_action(unit_action_, action);
}

void DdpgAgent::observe(const Eigen::Ref<const Eigen::VectorXd>& state,
                               const Eigen::Ref<const Eigen::VectorXd>& action, double reward,
                               const Eigen::Ref<const Eigen::VectorXd>& next_state) {
  if (state.size() != config_.state_dim || next_state.size() != config_.state_dim ||
      action.size() != config_.action_dim) {
    throw std::invalid_argument("DdpgAgent::observe: transition sizes do not match the config");
  }
  if (!all_finite(state) || !all_finite(next_state) || !all_finite(action) || !std::isfinite(reward)) {
    throw std::invalid_argument("DdpgAgent::observe: the transition contains a non-finite value");
  }
  clamped_action_ = action.cwiseMax(config_.action_low).cwiseMin(config_.action_high);
  if (clamped_action_ != action) {
    ++observed_action_clamp_count_;
  }
  scaling_.action_to_unit(clamped_action_, unit_action_);
  normalised_state_ = state.cwiseQuotient(config_.state_scale);
  normalised_next_state_ = next_state.cwiseQuotient(config_.state_scale);
  replay_.push(normalised_state_, unit_action_, config_.reward_scale * reward, normalised_next_state_);
}

void DdpgAgent::update_once(double& actor_loss, double& critic_loss) {
  replay_.sample(rng_, batch_);

  const bool smooth_target = config_.target_policy_noise > 0.0;
  if (smooth_target) {
    const double clip = config_.target_noise_clip;
    for (Eigen::Index col = 0; col < target_action_noise_.cols(); ++col) {
      for (Eigen::Index row = 0; row < target_action_noise_.rows(); ++row) {
        target_action_noise_(row, col) =
            std::clamp(config_.target_policy_noise * rng_.standard_normal(), -clip, clip);
      }
    }
  }
  critic_loss = critic_loss_and_gradient(critic_, target_actor_, target_critic_, batch_,
                                         config_.discount, loss_workspace_, &critic_gradient_,
                                         smooth_target ? &target_action_noise_ : nullptr,
                                         config_.critic_huber_delta);
  if (clip_by_global_norm(critic_gradient_, config_.gradient_clip_norm) > config_.gradient_clip_norm) {
    ++critic_gradient_clip_count_;
  }
  critic_optimizer_.step(critic_.mutable_parameters(), critic_gradient_);

  actor_loss = actor_loss_and_gradient(actor_, critic_, batch_.states, config_.actor_saturation_penalty,
                                       loss_workspace_, &actor_gradient_);
  if (config_.action_smoothness_weight > 0.0) {
    actor_loss += action_smoothness_loss_and_gradient(actor_, batch_.states, batch_.next_states,
                                                      config_.action_smoothness_weight, loss_workspace_,
                                                      &actor_gradient_);
  }
  if (config_.feasibility_weight > 0.0) {
    actor_loss += feasibility_loss_and_gradient(actor_, batch_.states, scaling_, projector_,
                                                config_.feasibility_weight, loss_workspace_,
                                                &actor_gradient_);
  }
  // Delayed policy updates: the actor and the targets on every actor_update_interval-th update.
  if (update_count_ % config_.actor_update_interval == 0) {
    if (clip_by_global_norm(actor_gradient_, config_.gradient_clip_norm) >
        config_.gradient_clip_norm) {
      ++actor_gradient_clip_count_;
    }
    if (config_.actor_learning_rate_decay_steps > 0.0) {
      const double k = static_cast<double>(actor_optimizer_.step_count());
      actor_optimizer_.set_learning_rate(
          config_.actor_learning_rate_final +
          (config_.actor_learning_rate - config_.actor_learning_rate_final) *
              std::exp(-k / config_.actor_learning_rate_decay_steps));
    }
    actor_optimizer_.step(actor_.mutable_parameters(), actor_gradient_);
    target_critic_.blend_towards(critic_, config_.target_mix);
    target_actor_.blend_towards(actor_, config_.target_mix);
  }
  ++update_count_;
}

TrainingResult DdpgAgent::train(int updates) {
  TrainingResult result;
  if (config_.feasibility_weight > 0.0 && !projector_) {
    throw std::logic_error(
        "DdpgAgent::train: feasibility_weight > 0 needs an action projector "
        "(set_action_projector)");
  }
  if (updates <= 0 || replay_.size() < config_.min_replay_size) {
    return result;
  }
  for (int i = 0; i < updates; ++i) {
    double actor_loss = 0.0;
    double critic_loss = 0.0;
    update_once(actor_loss, critic_loss);
    if (!std::isfinite(actor_loss) || !std::isfinite(critic_loss)) {
      throw std::runtime_error("DdpgAgent::train: the losses diverged to a non-finite value at update " +
                               std::to_string(update_count_) + "; lower the learning rates or the reward scale");
    }
    loss_history_.push_back(LossRecord{update_count_, replay_.total_pushed(), actor_loss, critic_loss});
    result.mean_actor_loss += actor_loss;
    result.mean_critic_loss += critic_loss;
    ++result.updates_performed;
  }
  result.mean_actor_loss /= result.updates_performed;
  result.mean_critic_loss /= result.updates_performed;
  return result;
}

std::vector<LossSample> DdpgAgent::actor_loss_series(double rl_step_s) const {
  std::vector<LossSample> series;
  series.reserve(loss_history_.size());
  for (const LossRecord& record : loss_history_) {
    series.push_back({static_cast<double>(record.transitions_observed) * rl_step_s, record.actor_loss});
  }
  return series;
}

std::vector<LossSample> DdpgAgent::critic_loss_series(double rl_step_s) const {
  std::vector<LossSample> series;
  series.reserve(loss_history_.size());
  for (const LossRecord& record : loss_history_) {
    series.push_back({static_cast<double>(record.transitions_observed) * rl_step_s, record.critic_loss});
  }
  return series;
}

std::vector<std::uint8_t> DdpgAgent::snapshot(WeightEncoding encoding) const {
  return PolicySnapshot::encode(actor_, config_.state_scale, config_.action_low, config_.action_high,
                                static_cast<std::uint64_t>(update_count_), encoding);
}

std::vector<std::uint8_t> DdpgAgent::save_checkpoint(bool include_replay) const {
  ByteWriter writer;
  writer.raw(kCheckpointMagic.data(), kCheckpointMagic.size());
  writer.u16(kCheckpointVersion);
  // Shape fingerprint, checked on load.
  writer.u32(static_cast<std::uint32_t>(actor_.layer_sizes().size()));
  for (int size : actor_.layer_sizes()) writer.u32(static_cast<std::uint32_t>(size));
  writer.u32(static_cast<std::uint32_t>(critic_.layer_sizes().size()));
  for (int size : critic_.layer_sizes()) writer.u32(static_cast<std::uint32_t>(size));
  writer.u8(static_cast<std::uint8_t>(config_.hidden_activation));
  writer.f64_vector(config_.state_scale);
  writer.f64_vector(config_.action_low);
  writer.f64_vector(config_.action_high);

  write_network(writer, actor_);
  write_network(writer, critic_);
  write_network(writer, target_actor_);
  write_network(writer, target_critic_);
  write_optimizer(writer, actor_optimizer_);
  write_optimizer(writer, critic_optimizer_);
  writer.string(rng_.serialise_state());
  writer.string(noise_rng_.serialise_state());
  writer.f64_vector(exploration_noise_);
  writer.i64(exploration_steps_);
  writer.i64(update_count_);
  writer.i64(exploration_clip_count_);
  writer.i64(observed_action_clamp_count_);
  writer.i64(actor_gradient_clip_count_);
  writer.i64(critic_gradient_clip_count_);
  writer.u64(loss_history_.size());
  for (const LossRecord& record : loss_history_) {
    writer.i64(record.update_index);
    writer.i64(record.transitions_observed);
    writer.f64(record.actor_loss);
    writer.f64(record.critic_loss);
  }
  writer.u8(include_replay ? 1 : 0);
  if (include_replay) {
    replay_.write(writer);
  }
  writer.u32(crc32(writer.bytes().data(), writer.size()));
  return writer.take();
}

void DdpgAgent::load_checkpoint(const std::vector<std::uint8_t>& bytes) {
  const std::string what = "actor-critic checkpoint";
  if (bytes.size() < kCheckpointMagic.size() + 2 + 4) {
    throw std::runtime_error(what + " is truncated (" + std::to_string(bytes.size()) + " bytes)");
  }
  if (!std::equal(kCheckpointMagic.begin(), kCheckpointMagic.end(), bytes.begin())) {
    throw std::runtime_error(what + ": bad magic, this is not an actor-critic checkpoint");
  }
  std::uint32_t stored_crc = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    stored_crc |= static_cast<std::uint32_t>(bytes[bytes.size() - 4 + i]) << (8 * i);
  }
  if (stored_crc != crc32(bytes.data(), bytes.size() - 4)) {
    throw std::runtime_error(what + ": checksum mismatch, the checkpoint is corrupted");
  }
  ByteReader reader(bytes.data() + kCheckpointMagic.size(), bytes.size() - kCheckpointMagic.size() - 4, what);
  const std::uint16_t version = reader.u16();
  if (version != kCheckpointVersion && version != 1) {
    throw std::runtime_error(what + ": format version " + std::to_string(version) + ", this build reads 1 and " +
                             std::to_string(kCheckpointVersion));
  }
  const auto read_sizes = [&reader]() {
    std::vector<int> sizes(reader.u32());
    for (int& size : sizes) size = static_cast<int>(reader.u32());
    return sizes;
  };
  const std::vector<int> actor_sizes = read_sizes();
  const std::vector<int> critic_sizes = read_sizes();
  const auto activation = static_cast<Activation>(reader.u8());
  if (actor_sizes != actor_.layer_sizes() || critic_sizes != critic_.layer_sizes() ||
      activation != config_.hidden_activation) {
    throw std::runtime_error(what + ": the stored networks have other layer sizes or activation than this agent's config");
  }
  const Eigen::VectorXd state_scale = reader.f64_vector(config_.state_dim);
  const Eigen::VectorXd action_low = reader.f64_vector(config_.action_dim);
  const Eigen::VectorXd action_high = reader.f64_vector(config_.action_dim);
  if (state_scale != config_.state_scale || action_low != config_.action_low || action_high != config_.action_high) {
    throw std::runtime_error(what + ": the stored state scales or action bounds differ from this agent's config; "
                                    "the networks would be evaluated in other units");
  }

  // Decode into copies so that a failure leaves this agent untouched.
  Mlp actor = actor_, critic = critic_, target_actor = target_actor_, target_critic = target_critic_;
  AdamOptimizer actor_optimizer = actor_optimizer_, critic_optimizer = critic_optimizer_;
  DeterministicRng rng = rng_;
  DeterministicRng noise_rng(config_.seed ^ kNoiseSeedSalt);
  ReplayBuffer replay = replay_;
  read_network(reader, actor);
  read_network(reader, critic);
  read_network(reader, target_actor);
  read_network(reader, target_critic);
  read_optimizer(reader, actor_optimizer);
  read_optimizer(reader, critic_optimizer);
  rng.restore_state(reader.string());
  if (version >= 2) noise_rng.restore_state(reader.string());
  const Eigen::VectorXd noise = reader.f64_vector(config_.action_dim);
  const std::int64_t exploration_steps = reader.i64();
  const std::int64_t update_count = reader.i64();
  const std::int64_t exploration_clips = reader.i64();
  const std::int64_t action_clamps = reader.i64();
  const std::int64_t actor_clips = reader.i64();
  const std::int64_t critic_clips = reader.i64();
  const std::uint64_t history_size = reader.u64();
  if (history_size > reader.remaining() / 32) {
    throw std::runtime_error(what + ": the loss history length exceeds the checkpoint size");
  }
  std::vector<LossRecord> history;
  history.reserve(history_size);
  for (std::uint64_t i = 0; i < history_size; ++i) {
    LossRecord record{};
    record.update_index = reader.i64();
    record.transitions_observed = reader.i64();
    record.actor_loss = reader.f64();
    record.critic_loss = reader.f64();
    history.push_back(record);
  }
  const bool has_replay = reader.u8() != 0;
  if (has_replay) {
    replay.read(reader);
  } else {
    replay = ReplayBuffer(config_.state_dim, config_.action_dim, config_.replay_capacity);
  }
  if (reader.remaining() != 0) {
    throw std::runtime_error(what + ": " + std::to_string(reader.remaining()) + " unexpected trailing bytes");
  }

  actor_ = std::move(actor);
  critic_ = std::move(critic);
  target_actor_ = std::move(target_actor);
  target_critic_ = std::move(target_critic);
  actor_optimizer_ = std::move(actor_optimizer);
  critic_optimizer_ = std::move(critic_optimizer);
  rng_ = rng;
  noise_rng_ = noise_rng;
  replay_ = std::move(replay);
  exploration_noise_ = noise;
  exploration_steps_ = exploration_steps;
  update_count_ = update_count;
  exploration_clip_count_ = exploration_clips;
  observed_action_clamp_count_ = action_clamps;
  actor_gradient_clip_count_ = actor_clips;
  critic_gradient_clip_count_ = critic_clips;
  loss_history_ = std::move(history);
}

Eigen::Index checkpoint_state_dim(const std::vector<std::uint8_t>& bytes) {
  const std::string what = "actor-critic checkpoint";
  if (bytes.size() < kCheckpointMagic.size() ||
      !std::equal(kCheckpointMagic.begin(), kCheckpointMagic.end(), bytes.begin())) {
    throw std::runtime_error(what + ": bad magic, this is not an actor-critic checkpoint");
  }
  ByteReader reader(bytes.data() + kCheckpointMagic.size(), bytes.size() - kCheckpointMagic.size(), what);
  const std::uint16_t version = reader.u16();
  if (version != kCheckpointVersion && version != 1) {
    throw std::runtime_error(what + ": format version " + std::to_string(version) + ", this build reads 1 and " +
                             std::to_string(kCheckpointVersion));
  }
  // The actor's layer sizes (input first) lead the shape fingerprint in both versions.
  if (reader.u32() == 0) throw std::runtime_error(what + ": the actor has no layers");
  return static_cast<Eigen::Index>(reader.u32());
}

}  // namespace exo::learning
