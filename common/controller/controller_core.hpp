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
// Safety (safety_supervisor.hpp): every sample passes the supervisor: its mode (active, degraded,
// passive, fault) decides the gains (degraded: the defaults) and whether torque goes out, and its
// limits bound every command. At every RL step the chosen gains are checked with the small-gain
// proxy of stability_margin.hpp; with StabilityCheck::kEnforce a violation falls back to the
// defaults (degraded), with kProject each failing joint gets the gains closest to its choice that
// pass (project_onto_stability_margin below; degraded only where the defaults fail too), with
// kReport it is only reported (the margin is in the output either way).
//
// Pure: time is an argument, no I/O, no threads, no allocation in step().
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "controller/joint_space_controller.hpp"
#include "controller/rl_agent.hpp"
#include "controller/safety_supervisor.hpp"
#include "controller/stability_margin.hpp"
#include "learning/ddpg_losses.hpp"

namespace exo::controller {

enum class StabilityCheck : uint8_t { kEnforce, kProject, kReport };

// "enforce", "project", "report" (the configuration's names); nullopt for anything else.
std::optional<StabilityCheck> stability_check_from_name(std::string_view name);

// The gains that pass the small-gain check nearest to `chosen` along the segment from `defaults`:
// with a = 1 - 1/alpha (the SAC loop's gain |G C|, stability_margin.hpp) the segment is
//     x(l) = x(defaults) + l (x(chosen) - x(defaults)),  x = (a, P, D),  l in [0, 1],
// and the result is the point at the largest l found by bisection (24 halvings, so within 6e-8 of
// the segment's length) whose margin is >= margin_min, starting from l = 0 (the defaults), which
// must pass: nullopt if they do not (nothing on the segment is known to pass). `chosen` itself if
// it passes. The margin need not be monotone along the segment: the result always passes, it is
// the largest passing l only where the margin crosses margin_min once. No allocation. The margin
// of the result comes with it (the bisection computed it).
struct StabilityProjection {
  control::MultiControllerGains gains;
  double margin = 0.0;  // small_gain_margin(model, gains), >= margin_min
};
std::optional<StabilityProjection> project_onto_stability_margin(
    const StabilityJointModel& model, const control::MultiControllerGains& defaults,
    const control::MultiControllerGains& chosen, double margin_min);

// The learner's side of kProject: an action projector (learning/ddpg_losses.hpp) mapping a raw
// action (alpha, P, D) to project_onto_stability_margin's gains, for the actor's feasibility term
// (DdpgConfig::feasibility_weight). It needs the same model, defaults and margin as the controller
// it learns for. Throws std::invalid_argument when the defaults fail the check themselves (then
// nothing on the segment is known to pass: HUALEX, stability_margin.hpp).
learning::ActionProjector stability_projector(const StabilityJointModel& model,
                                              const control::MultiControllerGains& defaults,
                                              double margin_min);

// Which action a transition records. kChosen: the gains the agent chose. kApplied: the gains that
// would, unlimited, have produced the torque the joint actually got over the RL step, after the
// law's actuator saturation and the supervisor's limits: with s the least-squares scale of the
// applied torque on the demanded one (SAC + PD) over the step's samples, clamped to [0, 1],
//     (1 - 1/alpha') = s (1 - 1/alpha),  P' = s P,  D' = s D
// (SAC and PD are both linear in their gain terms, so s scales their sum). Unlimited, s = 1 and the
// action is the chosen one exactly. The learner then learns what the applied torque did, not what
// a limit it cannot see prevented (action bounds (1, 0, 0) stay within the box).
enum class TransitionAction : uint8_t { kApplied, kChosen };

// A sample whose truth (TruthInput) is missing: its reward term from the prediction (th_d - th_e,
// where no pilot-side measurement exists at all), or skipped (where the truth exists but can arrive
// late, the simulated cluster: mixing the two errors within and across RL steps gives the critic
// rewards that jump between two different functions at random). An RL step without any term gets
// no transition (counted in rewardless_rl_steps).
enum class RewardWithoutTruth : uint8_t { kPrediction, kSkip };

// The reward of a sample, r = -(k1 e^2 + k2 e'^2): the paper's weights (DESIGN.md), the one check
// of a pair of weights (empty: usable, i.e. finite, >= 0 and not both 0; else why not), and how
// the reports name a weight (%g: 1, 2, 0.002) and a pair ("reward -(K1 e^2 + K2 e'^2)").
inline constexpr double kPaperRewardK1 = 1.0;
inline constexpr double kPaperRewardK2 = 2.0;
std::string reward_weights_error(double k1, double k2);
std::string reward_weight_text(double k);
std::string reward_weights_text(double k1, double k2);
inline bool are_paper_reward_weights(double k1, double k2) {
  return k1 == kPaperRewardK1 && k2 == kPaperRewardK2;
}

struct ControllerCoreConfig {
  int rl_period_samples = 10;  // RL step 10 ms over the 1 ms loop
  double sample_period_s = 0.001;
  // Per joint; what runs without an agent or a usable action. Conservative: alpha 2, soft PD.
  std::array<control::MultiControllerGains, kMaxJoints> default_gains =
      uniform_gains({2.0, 10.0, 0.5});
  double reward_k1 = kPaperRewardK1;
  double reward_k2 = kPaperRewardK2;
  SafetySupervisorConfig safety;
  StabilityCheck stability_check = StabilityCheck::kEnforce;
  double stability_margin_min = 0.0;  // below: violated
  std::array<StabilityJointModel, kMaxJoints> stability_models{};  // the 1-DOF rig's by default
  TransitionAction transition_action = TransitionAction::kApplied;
  RewardWithoutTruth reward_without_truth = RewardWithoutTruth::kPrediction;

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
  SafetyMode mode = SafetyMode::kPassive;
  SafetyReason reason = SafetyReason::kStarting;
  bool enable = false;  // what the command's enable bit says: active or degraded
  // The smallest small-gain margin over the joints for the gains in force (stability_margin.hpp).
  double stability_margin = 0.0;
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
  uint64_t skipped_rewards = 0;       // samples without truth left out (RewardWithoutTruth::kSkip)
  uint64_t rewardless_rl_steps = 0;   // RL steps with no reward term: no transition
  uint64_t default_gain_actions = 0;  // joint-RL-steps on the default gains (no agent action)
  uint64_t stability_violations = 0;  // RL steps whose chosen gains failed the small-gain check
  // Joint-RL-steps that ran projected gains (kProject; not counted where a joint could not be
  // projected and the defaults ran).
  uint64_t stability_projections = 0;
  // RL steps with a passive or fault sample: the torque was not the gains' (zero), so no
  // transition goes to the agent (the data a fault loses, counted).
  uint64_t unsafe_rl_steps = 0;
  // Joint-transitions whose recorded action was scaled down to the applied torque (kApplied).
  uint64_t limited_transitions = 0;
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

  // `gait_age_s`: how old the newest gait phase is (negative: none yet); only the supervisor's
  // gait timeout uses it (0 where the caller composes the gait in lock-step).
  ControllerStepOutput step(const JointStateInput& state, const GaitInput& gait,
                            const TruthInput& truth, double now_s, double gait_age_s = 0.0);
  // The loop waited its state timeout without a state: passive, zero torque, enable off; the
  // answer to send (it names no new sample).
  const ControllerStepOutput& on_state_timeout();

  const ControllerCounters& counters() const { return counters_; }
  const ControllerCoreConfig& config() const { return config_; }
  // E.g. once the shell knows the truth exists (the first sample arrived). Between steps.
  void set_reward_without_truth(RewardWithoutTruth r) { config_.reward_without_truth = r; }
  int joint_count() const { return law_->joint_count(); }
  const JointSpaceController& law() const { return *law_; }
  bool learning() const { return agent_ != nullptr; }
  const SafetySupervisor& safety() const { return supervisor_; }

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
  // Over the RL step in progress, per joint: sum of applied x demanded torque and of demanded^2.
  std::array<double, kMaxJoints> applied_dot_demanded_{};
  std::array<double, kMaxJoints> demanded_squared_{};
  ControllerStepOutput last_output_{};
  SafetySupervisor supervisor_;
  double stability_margin_ = 0.0;
  double default_margin_ = 0.0;  // the defaults' smallest margin over the joints
  bool step_unsafe_ = false;     // the RL step in progress had a passive or fault sample
  ControllerCounters counters_;
};

}  // namespace exo::controller
