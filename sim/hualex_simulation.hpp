#pragma once
// The in-process HUALEX run: plant + pilot (hualex_plant.hpp) -> encoders -> one Kalman estimator
// per joint -> GaitPhaseClassifier on the simulated plantar cells -> the controller core with
// HUALEX's law (controller/hualex_joint_controller.hpp: DMP prediction driven by the classifier's
// progress and stride frequency, phase-switched SAC + PD), at 1 kHz, lock-step, deterministic.
// Optionally ONE actor-critic agent learns the gains of all four joints
// (controller::DdpgRlAgent): every RL step (10 ms) each joint contributes one transition
// (s = estimated (theta, theta', theta''), with the HUALEX preset's default also the joint's
// identity, -1 hip / +1 knee; a = (alpha, P, D), r = -(k1 e^2 + k2 e'^2) averaged over the period,
// e = pilot's true angle - exo's true angle) to the same replay buffer, and each joint acts on its
// own state with the same policy. The distributed learner and controller do the same.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "control/hualex_controller.hpp"
#include "controller/controller_core.hpp"
#include "controller/default_gains.hpp"
#include "controller/hualex_joint_controller.hpp"
#include "estimation/joint_state_estimator.hpp"
#include "gait/gait_data.hpp"
#include "gait/gait_pattern_generator.hpp"
#include "gait/gait_phase_classifier.hpp"
#include "hualex/assets.hpp"
#include "hualex/exo_model.hpp"
#include "hualex/pilot.hpp"
#include "hualex_plant.hpp"
#include "learning/convergence.hpp"
#include "learning/ddpg_agent.hpp"
#include "learning/presets.hpp"
#include "metrics/tracking_metrics.hpp"

namespace exo::sim {

// Shared with the controller (common/): the assets, the default gains, the learner's settings.
using hualex::find_deploy_dir;
using hualex::HualexAssets;
using controller::hualex_default_gains;
using learning::hualex_ddpg_config;
using learning::HualexLearnerState;
using learning::kHualexUpdatesPerRlStep;

struct HualexScenario {
  hualex::PilotId pilot = hualex::PilotId::kB;
  HualexTerrain terrain = HualexTerrain::kFlat;
  HualexPlantConfig plant;  // plant.pilot_motion.terrain is overwritten by `terrain`
  control::ControllerMode controller = control::ControllerMode::kMulti;
  std::array<control::MultiControllerGains, 4> gains{};  // fixed gains (no agent)
  // The controller's own settings (controller/hualex_joint_controller.hpp owns their defaults).
  double phase_blend_s = controller::HualexJointControllerConfig{}.phase_blend_s;
  double prediction_lead_s = controller::HualexJointControllerConfig{}.prediction_lead_s;
  // Its encoder_bits must be the plant's (plant.encoder_bits): it reads the plant's encoders.
  estimation::JointStateEstimatorConfig estimator = default_estimator();
  gait::GaitPhaseClassifierConfig classifier = default_classifier();
  double duration_s = 20.0;
  double control_period_s = 0.001;
  int rl_period_steps = 10;
  double reward_k1 = controller::kPaperRewardK1;
  double reward_k2 = controller::kPaperRewardK2;
  int updates_per_rl_step = kHualexUpdatesPerRlStep;
  double score_window_s = 10.0;
  bool explore = true;  // with an agent: exploration noise on the actions
  // Model the distributed cluster's CAN link exactly, so a lock-step cluster run equals this one
  // bit for bit (test/cluster): the plantar frames come every plantar_period_steps samples after
  // that sample's feedback frames, so the gateway's SensorFrame k carries the counts sensed at k -
  // 1 when k - 1 is a multiple of the period, else NaN (not measured in that cycle); the torque is
  // quantised to the command frame's resolution (can/protocol.hpp; out of range: that joint
  // disabled, 0 N m); a non-finite state disables all four joints (the command's one enable flag).
  // The feedback frame carries 19-bit ticks: a finer plant.encoder_bits is refused (a coarser one
  // goes through it exactly, shifted to the frame's scale and back, as on the cluster).
  bool model_can_link = false;
  int plantar_period_steps = 10;  // the nodes' 100 Hz plantar frames

  static gait::GaitPhaseClassifierConfig default_classifier();  // heel cell 0, toe cell 1
  static estimation::JointStateEstimatorConfig default_estimator();
};

struct HualexTraceSample {
  double time_s = 0.0;
  std::array<double, 4> pilot_rad{}, exo_rad{}, predicted_rad{}, estimated_rad{};
  std::array<double, 4> torque_nm{}, interaction_nm{};
  std::array<double, 4> alpha{}, p{}, d{};
  std::array<bool, 2> true_stance{}, estimated_stance{};
  std::array<double, 2> stance_weight{};
};

struct HualexRunResult {
  std::array<metrics::TrackingSummary, 4> whole_run{};
  std::array<metrics::TrackingSummary, 4> last_window{};
  uint64_t steps = 0;
  double sim_seconds = 0.0;
  bool diverged = false;
  // Gait phase: fraction of samples where the classifier's stance/swing equals the truth, per leg
  // (unknown counts as disagreement).
  std::array<double, 2> phase_agreement{};
  uint64_t dmp_unavailable_steps = 0;  // leg-samples without a stride period: PD held the state
  control::HualexControllerCounters controller;
  double mean_reward = 0.0;  // the controller core's reward terms, mean over joints and samples
  // The supervisor's limits that changed a torque (joint-samples), and the transitions whose action
  // the core scaled to the torque applied (controller_core.hpp, TransitionAction::kApplied).
  uint64_t supervisor_torque_clips = 0, supervisor_rate_clips = 0;
  uint64_t limited_transitions = 0;
  std::vector<HualexTraceSample> trace;
};

// Runs one scenario. With `agent`, the agent chooses every joint's gains and learns (it keeps its
// state: pass the same agent to consecutive runs to continue learning). Throws
// std::invalid_argument for a scenario that cannot run.
HualexRunResult run_hualex(const HualexAssets& assets, const HualexScenario& scenario,
                           learning::DdpgAgent* agent = nullptr, bool record_trace = false);

// The learners of a run: `hip` chooses both hips' gains and `knee` both knees'; the same agent
// for both is the one learner of all four joints above, two agents are per-kind actor-critics
// (each learns from its two joints' transitions only). An agent with 4 states sees the joint's
// identity beside its state: (theta, theta', theta'', learning::hualex_joint_features()'s -1 for
// a hip, +1 for a knee).
struct HualexLearners {
  learning::DdpgAgent* hip = nullptr;
  learning::DdpgAgent* knee = nullptr;
};
HualexRunResult run_hualex(const HualexAssets& assets, const HualexScenario& scenario,
                           const HualexLearners& learners, bool record_trace = false);

// The agent's loss histories as time series: `joints_served` transitions per 10 ms RL step (4
// for the one learner of all four joints, 2 for a per-kind one), so time = transitions_observed /
// joints_served x 10 ms.
std::vector<learning::LossSample> hualex_actor_loss(const learning::DdpgAgent& agent,
                                                    double rl_period_s = 0.01, int joints_served = 4);
std::vector<learning::LossSample> hualex_critic_loss(const learning::DdpgAgent& agent,
                                                     double rl_period_s = 0.01, int joints_served = 4);

}  // namespace exo::sim
