#include "learner_core.hpp"

#include <cmath>
#include <limits>
#include <string>

namespace exo::learner {

CheckpointStateSizeMismatch::CheckpointStateSizeMismatch(Eigen::Index stored, Eigen::Index expected)
    : std::runtime_error("the checkpoint's actor-critic has " + std::to_string(stored) + " states, this learner's " +
                         std::to_string(expected)),
      stored_(stored),
      expected_(expected) {}

LearnerCore::LearnerCore(const learning::DdpgConfig& config, int joint_count,
                         const learning::JointFeatures& joint_features)
    : agent_(config),
      joint_count_(joint_count),
      joint_features_(joint_features),
      s_(Eigen::VectorXd::Zero(config.state_dim)),
      a_(3),
      s2_(Eigen::VectorXd::Zero(config.state_dim)) {
  if (joint_count < 1 || joint_count > static_cast<int>(joint_features.size())) {
    throw std::invalid_argument("learner: joints must be 1..4");
  }
  if ((config.state_dim != 3 && config.state_dim != 4) || config.action_dim != 3) {
    throw std::invalid_argument("learner: the actor-critic must have 3 states (4 with the joint's identity) and 3 "
                                "actions, got " + std::to_string(config.state_dim) + " and " +
                                std::to_string(config.action_dim));
  }
  for (const double f : joint_features) {
    if (!std::isfinite(f)) throw std::invalid_argument("learner: joint features must be finite");
  }
}

void LearnerCore::resume(const std::vector<uint8_t>& bytes) {
  const Eigen::Index stored = learning::checkpoint_state_dim(bytes);
  if (stored != state_size()) throw CheckpointStateSizeMismatch(stored, state_size());
  agent_.load_checkpoint(bytes);
}

size_t LearnerCore::add(const std::vector<TransitionSample>& batch) {
  size_t accepted = 0;
  for (const auto& t : batch) {
    bool ok = t.joint < static_cast<uint32_t>(joint_count_) && std::isfinite(t.reward);
    const auto& low = agent_.config().action_low;
    const auto& high = agent_.config().action_high;
    for (int i = 0; i < 3; ++i) {
      ok = ok && std::isfinite(t.state[i]) && std::isfinite(t.action[i]) && std::isfinite(t.next_state[i]);
      // An action the actor cannot take (outside its box: absurd gains from a broken controller)
      // would teach the critic about actions that never happen.
      ok = ok && t.action[i] >= low(i) && t.action[i] <= high(i);
      s_(i) = t.state[i];
      a_(i) = t.action[i];
      s2_(i) = t.next_state[i];
    }
    if (!ok) {
      ++counters_.transitions_rejected;
      continue;
    }
    if (s_.size() == 4) {  // the joint's identity, the same before and after the step
      s_(3) = s2_(3) = joint_features_[t.joint];
    }
    agent_.observe(s_, a_, t.reward, s2_);
    ++counters_.transitions_received;
    ++accepted;
  }
  return accepted;
}

int LearnerCore::train(int updates) {
  const auto r = agent_.train(updates);
  counters_.updates += static_cast<uint64_t>(r.updates_performed);
  return r.updates_performed;
}

std::vector<uint8_t> LearnerCore::snapshot() {
  ++counters_.snapshots;
  return agent_.snapshot();
}

void LearnerCore::recent_losses(double& actor, double& critic) {
  const auto& h = agent_.loss_history();
  actor = critic = std::numeric_limits<double>::quiet_NaN();
  if (losses_read_ > h.size()) losses_read_ = 0;  // resumed from a shorter history
  if (h.size() == losses_read_) return;
  double sa = 0, sc = 0;
  for (size_t i = losses_read_; i < h.size(); ++i) {
    sa += h[i].actor_loss;
    sc += h[i].critic_loss;
  }
  const double n = static_cast<double>(h.size() - losses_read_);
  actor = sa / n;
  critic = sc / n;
  losses_read_ = h.size();
}

}  // namespace exo::learner
