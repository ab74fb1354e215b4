#pragma once
// The in-process 1-DOF run: plant + pilot + encoder + estimator + the controller core (the rig's
// law, RL steps, reward, transitions: controller/controller_core.hpp) composed lock-step at 1 kHz,
// as fast as the CPU allows. The same cores run in the distributed cluster.
#include <cstdint>
#include <vector>

#include "control/multi_controller.hpp"
#include "controller/controller_core.hpp"
#include "controller/rl_agent.hpp"
#include "estimation/joint_state_estimator.hpp"
#include "metrics/tracking_metrics.hpp"
#include "pilot_motion.hpp"
#include "rig/one_dof_plant.hpp"

namespace exo::sim {

struct OneDofScenario {
  rig::OneDofParameters identified;  // what the controller's model says
  double model_error = 0.0;          // true J, B, m = (1 + model_error) x identified
  PilotMotionConfig pilot;
  control::ControllerMode controller = control::ControllerMode::kMulti;
  control::MultiControllerGains gains{4.0, 20.0, 1.0};  // fixed gains, unless an agent is given
  // The estimator; its encoder_bits is also the rig's encoder (17, the nodes' and the frames').
  estimation::JointStateEstimatorConfig estimator;
  double duration_s = 20.0;
  double control_period_s = 0.001;
  int rl_period_steps = 10;       // the RL step is 10 ms over the 1 ms control loop
  double reward_k1 = controller::kPaperRewardK1;  // r = -(k1 e^2 + k2 e'^2), e = th_h - th_e
  double reward_k2 = controller::kPaperRewardK2;
  double score_window_s = 10.0;   // metrics are also reported over the last this-many seconds
  // > 0: the actuator gets the torque rounded to this resolution, as the CAN command frame
  // carries it (can::kTorqueScale_Nm, 0.01 N m); used to compare the in-process run with the
  // distributed one.
  double command_resolution_nm = 0.0;
  // The small-gain check of the chosen gains (controller_core.hpp). The paper's experiments
  // explore the whole action box: kReport. kEnforce / kProject fall back to or project towards
  // `gains` (the defaults), as exo-controller does with its own defaults.
  controller::StabilityCheck stability_check = controller::StabilityCheck::kReport;
};

struct OneDofTraceSample {
  double time_s;
  double pilot_position, pilot_velocity, predicted_position;
  double exo_position, exo_velocity;
  double estimated_position, estimated_velocity, estimated_acceleration;
  double actuator_torque, sac_torque, pd_torque, interaction_torque;
  double alpha, p, d;
};

struct OneDofRunResult {
  metrics::TrackingSummary whole_run;
  metrics::TrackingSummary last_window;
  uint64_t steps = 0;
  double sim_seconds = 0.0;
  uint64_t saturations = 0;
  uint64_t invalid_gain_steps = 0;
  uint64_t stability_violations = 0;   // RL steps whose chosen gains failed the check
  uint64_t stability_projections = 0;  // of those, joint gains projected (kProject)
  bool diverged = false;  // the state left +-pi or became non-finite; the run stopped there
  std::vector<OneDofTraceSample> trace;  // filled when requested
};

// The stability projection run_one_dof's controller core makes (its model, the margin 0 and the
// scenario's gains as the defaults), for the learner's feasibility term
// (DdpgConfig::feasibility_weight).
learning::ActionProjector one_dof_stability_projector(const OneDofScenario& scenario);

// With `agent`, it chooses the gains at every RL step and receives the transitions (the core's
// reward uses the pilot's true angle); without, the scenario's fixed gains. Throws
// std::invalid_argument for a scenario that cannot run (bad parameters, periods, gains).
OneDofRunResult run_one_dof(const OneDofScenario& scenario, controller::RlAgent* agent = nullptr,
                            bool record_trace = false);

}  // namespace exo::sim
