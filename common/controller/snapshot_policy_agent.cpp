#include "controller/snapshot_policy_agent.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace exo::controller {

const char* to_string(PolicyState s) {
  switch (s) {
    case PolicyState::kMissing:
      return "no policy snapshot received yet";
    case PolicyState::kLearned:
      return "learned policy";
    case PolicyState::kStale:
      return "policy snapshot stale (learner silent)";
  }
  return "?";
}

SnapshotPolicyAgent::SnapshotPolicyAgent(const SnapshotPolicyAgentConfig& config,
                                         TransitionSink& sink)
    : config_(config), sink_(sink), rng_(config.seed) {
  for (size_t i = 0; i < 3; ++i) {
    if (!(config_.action_high[i] > config_.action_low[i])) {
      throw std::invalid_argument("controller: the action box needs high > low for alpha, P and D");
    }
  }
  if (!(config_.exploration_std_initial >= 0.0) || !(config_.exploration_std_final >= 0.0) ||
      !(config_.exploration_decay_steps > 0.0)) {
    throw std::invalid_argument(
        "controller: exploration noise must be >= 0 and its decay > 0 steps");
  }
  if (!(config_.exploration_correlation >= 0.0 && config_.exploration_correlation < 1.0))
    throw std::invalid_argument("controller: exploration correlation must be in [0, 1)");
  if (!(config_.policy_timeout_s > 0.0))
    throw std::invalid_argument("controller: policy timeout must be > 0 s");
  for (const double f : config_.joint_features) {
    if (!std::isfinite(f)) throw std::invalid_argument("controller: joint features must be finite");
  }
}

void SnapshotPolicyAgent::set_policy(learning::Policy* policy, double received_at_s) {
  policy_ = policy;
  policy_received_s_ = received_at_s;
  // Fresh when handed over: the state matches policy_version() at once, not only after the next
  // act() (a status read between the two said "default gains" for the new version).
  policy_state_ = policy == nullptr ? PolicyState::kMissing : PolicyState::kLearned;
}

double SnapshotPolicyAgent::exploration_std() const {
  const double k = static_cast<double>(exploration_steps_);
  return config_.exploration_std_final +
         (config_.exploration_std_initial - config_.exploration_std_final) *
             std::exp(-k / config_.exploration_decay_steps);
}

bool SnapshotPolicyAgent::act(int joint, const control::JointKinematics& s,
                              const control::MultiControllerGains& defaults, double now_s,
                              control::MultiControllerGains& gains) {
  if (joint < 0 || joint >= static_cast<int>(config_.joint_features.size())) return false;
  const bool fresh = policy_ != nullptr && now_s - policy_received_s_ <= config_.policy_timeout_s;
  policy_state_ = policy_ == nullptr ? PolicyState::kMissing
                  : fresh            ? PolicyState::kLearned
                                     : PolicyState::kStale;
  if (policy_state_ == PolicyState::kStale) return false;  // default gains, no noise

  Eigen::Vector3d action(defaults.alpha, defaults.p, defaults.d);
  Eigen::Vector3d low(config_.action_low[0], config_.action_low[1], config_.action_low[2]);
  Eigen::Vector3d high(config_.action_high[0], config_.action_high[1], config_.action_high[2]);
  if (policy_state_ == PolicyState::kLearned) {
    const Eigen::Vector3d a =
        policy_->act(Eigen::Vector3d(s.position, s.velocity, s.acceleration),
                     config_.joint_features[static_cast<size_t>(joint)]);
    if (!a.allFinite()) {
      ++invalid_policy_actions_;
      return false;
    }
    action = a;
    low = policy_->action_low();
    high = policy_->action_high();
  }
  const double noise_std = exploration_std();
  const double c = config_.exploration_correlation;
  const double innovation_gain = std::sqrt(1.0 - c * c) * noise_std;
  // Noise in the unit box of the bounds, clipped to the bounds; drawn whatever the policy state,
  // so a run's noise sequence does not depend on when (or whether) snapshots arrive.
  for (int i = 0; i < 3; ++i) {
    const auto k = static_cast<size_t>(i);
    exploration_noise_[k] = c * exploration_noise_[k] + innovation_gain * rng_.standard_normal();
    const double span = high(i) - low(i);
    if (span <= 0 || exploration_noise_[k] == 0.0) continue;  // no noise: the action exactly
    double u = std::clamp(2.0 * (action(i) - low(i)) / span - 1.0, -1.0, 1.0);
    u = std::clamp(u + exploration_noise_[k], -1.0, 1.0);
    action(i) = low(i) + 0.5 * (u + 1.0) * span;
  }
  ++exploration_steps_;
  gains = {action(0), action(1), action(2)};
  return true;
}

}  // namespace exo::controller
