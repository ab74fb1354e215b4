#pragma once
// The controller's core, one code path for the controller service and the in-process simulator:
// at every new joint state (1 kHz) the control law with the gains in force; every RL step (10
// samples, on the nodes' sample clock) the transition of the step that ended goes to the RL agent
// and the agent chooses (alpha, P, D) per joint for the next one. Without an agent, or when it
// has no action for a joint, that joint's default gains are used.
//
// Reward r = -(k1 e^2 + k2 e'^2) (DESIGN.md), averaged over the samples of the RL step: the
// samples after its first, up to and including the first of the next step, i.e. the ones the
// step's gains produced. e = th_h - th_e from the pilot's truth where it is known (the simulator,
// an instrumented rig), else e = th_d - th_e with th_d the prediction the PD tracks (the
// deployment fallback, counted). The agent sees only the estimated exo state.
//
// Pure: time is an argument, no I/O, no threads, no allocation in step().
#include <array>
#include <cstdint>
#include <memory>

#include "controller/joint_space_controller.hpp"
#include "controller/rl_agent.hpp"

namespace exo::controller {

struct ControllerCoreConfig {
  int rl_period_samples = 10;  // RL step 10 ms over the 1 ms loop
  double sample_period_s = 0.001;
  // Per joint; what runs without an agent or a usable action. Conservative: alpha 2, soft PD.
  std::array<control::MultiControllerGains, kMaxJoints> default_gains =
      uniform_gains({2.0, 10.0, 0.5});
  double reward_k1 = 1.0;
  double reward_k2 = 2.0;

  static std::array<control::MultiControllerGains, kMaxJoints> uniform_gains(
      const control::MultiControllerGains& g) {
    return {g, g, g, g};
  }
};

// The pilot's and exo's true joint motion, for the reward only (simulator / instrumented rig).
struct TruthInput {
  bool valid = false;
  uint64_t sample_index = 0;
  std::array<double, kMaxJoints> pilot_position{}, pilot_velocity{}, exo_position{}, exo_velocity{};
};

struct ControllerStepOutput {
  ControlTorques torques;
  std::array<control::MultiControllerGains, kMaxJoints> gains{};
  bool rl_step = false;  // gains were (re)chosen at this sample
};

struct ControllerCounters {
  uint64_t steps = 0;
  uint64_t rl_steps = 0;
  uint64_t repeated_samples = 0;      // same sample_index again: the previous output, law not run
  uint64_t skipped_samples = 0;       // sample_index jumped (lost states)
  uint64_t invalid_states = 0;        // the law saw a non-finite state (zero torque)
  uint64_t unlearnable_rl_steps = 0;  // RL step at a non-finite state: no transition, gains held
  uint64_t transitions_queued = 0;
  uint64_t transitions_dropped = 0;  // the agent (its queue) refused them
  uint64_t truth_rewards = 0, fallback_rewards = 0;
  uint64_t default_gain_actions = 0;  // joint-RL-steps on the default gains (no agent action)
  // Every joint-sample's reward term, for reporting: the mean reward is total / terms.
  double reward_total = 0.0;
  uint64_t reward_terms = 0;
};

class ControllerCore {
 public:
  // `agent` may be null (fixed default gains, no transitions); it must outlive the core. Throws
  // std::invalid_argument for a missing law, an RL period < 1 sample or invalid default gains.
  ControllerCore(const ControllerCoreConfig& config, std::unique_ptr<JointSpaceController> law,
                 RlAgent* agent = nullptr);

  ControllerStepOutput step(const JointStateInput& state, const GaitInput& gait,
                            const TruthInput& truth, double now_s);

  const ControllerCounters& counters() const { return counters_; }
  const ControllerCoreConfig& config() const { return config_; }
  int joint_count() const { return law_->joint_count(); }
  const JointSpaceController& law() const { return *law_; }
  bool learning() const { return agent_ != nullptr; }

 private:
  void accumulate_reward(const JointStateInput& state, const TruthInput& truth);
  void end_rl_step(const JointStateInput& state, double now_s);

  ControllerCoreConfig config_;
  std::unique_ptr<JointSpaceController> law_;
  RlAgent* agent_;
  std::array<control::MultiControllerGains, kMaxJoints> gains_{};
  bool started_ = false;
  uint64_t last_sample_ = 0;
  // The RL step in progress: state at its start, action applied, reward accumulated.
  bool have_previous_ = false;
  std::array<std::array<double, 3>, kMaxJoints> previous_state_{};
  std::array<std::array<double, 3>, kMaxJoints> previous_action_{};
  std::array<double, kMaxJoints> reward_sum_{};
  int reward_count_ = 0;
  ControllerStepOutput last_output_{};
  ControllerCounters counters_;
};

}  // namespace exo::controller
