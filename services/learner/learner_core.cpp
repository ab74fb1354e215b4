#include "learner_core.hpp"

#include <cmath>
#include <limits>

namespace exo::learner {

LearnerCore::LearnerCore(const learning::DdpgConfig& config, int joint_count)
    : agent_(config), joint_count_(joint_count), s_(3), a_(3), s2_(3) {
  if (joint_count < 1 || joint_count > 4) throw std::invalid_argument("learner: joints must be 1..4");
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
