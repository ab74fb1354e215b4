#pragma once
// The learner service's core: the shared actor-critic of all joints, fed with transition batches,
// trained at a configured update rate, producing policy snapshots and checkpoints as bytes. Pure:
// the shell owns threads, DDS and files.
#include <cstdint>
#include <vector>

#include "learning/ddpg_agent.hpp"

namespace exo::learner {

struct TransitionSample {
  uint32_t joint = 0;
  float state[3] = {0, 0, 0};
  float action[3] = {0, 0, 0};
  float reward = 0;
  float next_state[3] = {0, 0, 0};
};

struct LearnerCounters {
  uint64_t transitions_received = 0;
  uint64_t transitions_rejected = 0;  // non-finite values, a joint index out of range, an action outside the box
  uint64_t updates = 0;
  uint64_t snapshots = 0;
};

class LearnerCore {
 public:
  LearnerCore(const learning::DdpgConfig& config, int joint_count);

  // Stores transitions; invalid ones are counted and skipped. Returns how many were accepted.
  size_t add(const std::vector<TransitionSample>& batch);
  // Runs up to `updates` training updates; returns how many ran (0 until the replay has enough).
  int train(int updates);
  // Snapshot of the current actor; its version is the update count (monotonic across resumes).
  std::vector<uint8_t> snapshot();
  uint64_t policy_version() const { return static_cast<uint64_t>(agent_.update_count()); }

  std::vector<uint8_t> checkpoint() const { return agent_.save_checkpoint(true); }
  // Throws std::runtime_error with the reason when the bytes are not a compatible checkpoint.
  void resume(const std::vector<uint8_t>& bytes) { agent_.load_checkpoint(bytes); }

  // Mean losses of the updates since the previous call (NaN when there were none).
  void recent_losses(double& actor, double& critic);
  const LearnerCounters& counters() const { return counters_; }
  const learning::DdpgAgent& agent() const { return agent_; }

 private:
  learning::DdpgAgent agent_;
  int joint_count_;
  LearnerCounters counters_;
  size_t losses_read_ = 0;
  Eigen::VectorXd s_, a_, s2_;
};

}  // namespace exo::learner
