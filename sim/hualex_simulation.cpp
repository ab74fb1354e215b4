#include "hualex_simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include "can/protocol.hpp"
#include "controller/controller_core.hpp"
#include "controller/embedded_agents.hpp"
#include "hualex/pilot_scaling.hpp"

namespace exo::sim {

gait::GaitPhaseClassifierConfig HualexScenario::default_classifier() {
  gait::GaitPhaseClassifierConfig c;
  c.cells_per_foot = 2;
  c.heel_cell = 0;
  c.toe_cell = 1;
  return c;
}

estimation::JointStateEstimatorConfig HualexScenario::default_estimator() {
  // The rig's default (jerk density 1e5): 1e3 and 1e4 changed HUALEX's SAC results by < 10 %
  // (measured on pilot B, flat, alpha 4), so one estimator setting serves both plants; the
  // encoders are HUALEX's 19-bit ones (the plant's default).
  estimation::JointStateEstimatorConfig config;
  config.encoder_bits = estimation::kHualexEncoderBits;
  return config;
}

HualexRunResult run_hualex(const HualexAssets& assets, const HualexScenario& sc,
                           learning::DdpgAgent* agent, bool record_trace) {
  return run_hualex(assets, sc, HualexLearners{agent, agent}, record_trace);
}

HualexRunResult run_hualex(const HualexAssets& assets, const HualexScenario& sc,
                           const HualexLearners& learners, bool record_trace) {
  if (!(sc.duration_s > 0.0) || !std::isfinite(sc.duration_s) || !(sc.control_period_s > 0.0) ||
      sc.rl_period_steps < 1 || sc.updates_per_rl_step < 0 || !(sc.prediction_lead_s >= 0.0) ||
      sc.plantar_period_steps < 1) {
    throw std::invalid_argument(
        "HUALEX run: duration and control period must be > 0, RL period >= 1 step, updates >= 0, "
        "prediction lead >= 0 s, plantar period >= 1 step");
  }
  if (sc.estimator.encoder_bits != sc.plant.encoder_bits) {
    throw std::invalid_argument("HUALEX run: the estimator's encoder bits (" +
                                std::to_string(sc.estimator.encoder_bits) +
                                ") must be the plant's (" + std::to_string(sc.plant.encoder_bits) +
                                "): it reads the plant's encoders");
  }
  if (sc.model_can_link && sc.plant.encoder_bits > estimation::kFeedbackTickBits) {
    throw std::invalid_argument(
        "HUALEX run: the CAN link's feedback frames carry encoders of up to " +
        std::to_string(estimation::kFeedbackTickBits) + " bits, not " +
        std::to_string(sc.plant.encoder_bits));
  }
  if ((learners.hip == nullptr) != (learners.knee == nullptr)) {
    throw std::invalid_argument("HUALEX run: a learner for the hips needs one for the knees (or the same)");
  }
  // The joints' identities, for a learner that sees them (4 states), as the distributed learner
  // and controller append them.
  const controller::DdpgRlAgent::JointFeature identity = learning::hualex_joint_features();
  std::unique_ptr<controller::DdpgRlAgent> hip_agent, knee_agent;
  std::unique_ptr<controller::JointRoutedRlAgent> per_kind;
  controller::RlAgent* rl_agent = nullptr;
  if (learners.hip != nullptr) {
    hip_agent = std::make_unique<controller::DdpgRlAgent>(*learners.hip, sc.updates_per_rl_step,
                                                          sc.explore, identity);
    rl_agent = hip_agent.get();
    if (learners.knee != learners.hip) {
      knee_agent = std::make_unique<controller::DdpgRlAgent>(*learners.knee, sc.updates_per_rl_step,
                                                             sc.explore, identity);
      std::array<controller::RlAgent*, 4> of_joint{};
      for (int leg = 0; leg < 2; ++leg) {
        of_joint[static_cast<size_t>(control::hualex_hip_index(leg))] = hip_agent.get();
        of_joint[static_cast<size_t>(control::hualex_knee_index(leg))] = knee_agent.get();
      }
      per_kind = std::make_unique<controller::JointRoutedRlAgent>(of_joint);
      rl_agent = per_kind.get();
    }
  }
  const hualex::PilotAnthropometrics pilot = hualex::standard_pilot(sc.pilot);
  const hualex::ExoModel identified = hualex::scale_to_pilot(assets.nominal_exo, pilot);
  HualexPlantConfig plant_config = sc.plant;
  plant_config.pilot_motion.terrain = sc.terrain;
  plant_config.max_duration_s = sc.duration_s + 1.0;
  HualexPlant plant(identified, pilot, assets.gait_data, plant_config);

  // The controller: HUALEX's law (assuming the trunk lean the plant's pilot holds) in the core.
  controller::HualexJointControllerConfig law_config;
  law_config.mode = sc.controller;
  law_config.pilot = sc.pilot;
  law_config.terrain = sc.terrain;
  law_config.trunk_forward_lean_rad = plant_config.trunk_forward_lean_rad;
  law_config.phase_blend_s = sc.phase_blend_s;
  law_config.prediction_lead_s = sc.prediction_lead_s;
  auto law = std::make_unique<controller::HualexJointController>(assets, law_config);
  const controller::HualexJointController& hualex_law = *law;
  controller::ControllerCoreConfig core_config;
  // The supervisor's torque and rate limits from the actuators, as exo-controller takes them.
  core_config.safety.limits = controller::hualex_safety_limits(hualex_law.controller().config());
  if (sc.model_can_link) {
    // The command frames carry at most +-kMaxTorque_Nm (300 N m, above the actuators' 243 N m
    // peak, so this no longer binds; exo-controller refuses a limit beyond it).
    for (auto& limit : core_config.safety.limits.torque_limit_nm) limit = std::min(limit, can::kMaxTorque_Nm);
  }
  core_config.rl_period_samples = sc.rl_period_steps;
  core_config.sample_period_s = sc.control_period_s;
  for (size_t j = 0; j < 4; ++j) core_config.default_gains[j] = sc.gains[j];
  core_config.reward_k1 = sc.reward_k1;
  core_config.reward_k2 = sc.reward_k2;
  // The paper's experiments: the small-gain check reports (on HUALEX it fails for every alpha
  // >= 2, stability_margin.hpp); the rest of the supervisor runs as in the controller service.
  core_config.stability_check = controller::StabilityCheck::kReport;
  core_config.stability_models = controller::stability_models_for("hualex");
  controller::ControllerCore core(core_config, std::move(law), rl_agent);

  auto estimator_config = sc.estimator;
  estimator_config.sample_period_s = sc.control_period_s;
  std::array<estimation::JointStateEstimator, 4> estimators{
      estimation::JointStateEstimator(estimator_config), estimation::JointStateEstimator(estimator_config),
      estimation::JointStateEstimator(estimator_config), estimation::JointStateEstimator(estimator_config)};
  gait::GaitPhaseClassifier classifier(sc.classifier);

  const double dt = sc.control_period_s;
  const auto steps = static_cast<uint64_t>(std::llround(sc.duration_s / dt));
  const uint64_t window_steps = static_cast<uint64_t>(std::llround(sc.score_window_s / dt));
  const uint64_t window_start = steps - std::min(steps, window_steps);

  HualexRunResult result;
  if (record_trace) result.trace.reserve(static_cast<size_t>(steps));
  std::array<metrics::TrackingMetrics, 4> whole{}, window{};
  controller::JointStateInput input;
  input.joint_count = 4;
  controller::GaitInput gait_input;
  gait_input.valid = true;
  controller::TruthInput truth_input;
  truth_input.valid = true;
  std::array<uint64_t, 2> agree{};
  std::array<double, 4> torque{};
  std::array<uint16_t, 4> plantar{}, plantar_in_flight{};

  for (uint64_t k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    const NodeSensorReadings& readings = plant.sense();

    // Sensing, as the controller sees it.
    input.sample_index = k;
    for (size_t j = 0; j < 4; ++j) {
      const auto e = estimators[j].step(readings.encoder_ticks[j]);
      input.joints[j] = {e.position, e.velocity, e.acceleration};
    }
    bool plantar_measured = true;
    if (!sc.model_can_link) {
      plantar = readings.plantar_counts;
    } else {
      // The plantar frames arrive after the feedback frames that close their sample's cycle, so
      // they reach the next SensorFrame; the others carry NaN (not measured in that cycle).
      const auto period = static_cast<uint64_t>(sc.plantar_period_steps);
      plantar_measured = k >= 1 && (k - 1) % period == 0;
      if (plantar_measured) plantar = plantar_in_flight;
      if (k % period == 0) plantar_in_flight = readings.plantar_counts;
    }
    const auto counts = [&](size_t cell) {
      return plantar_measured ? static_cast<double>(plantar[cell])
                              : std::numeric_limits<double>::quiet_NaN();
    };
    gait::FootPressures pressures;
    pressures.left[0] = counts(0);
    pressures.left[1] = counts(1);
    pressures.right[0] = counts(2);
    pressures.right[1] = counts(3);
    const gait::GaitPhaseEstimate phase = classifier.step(pressures, t);
    for (size_t leg = 0; leg < 2; ++leg) {
      const auto& estimate = phase.legs[leg];
      gait_input.phase[leg] = estimate.phase == gait::LegPhase::stance ? controller::LegPhaseInput::kStance
                              : estimate.phase == gait::LegPhase::swing ? controller::LegPhaseInput::kSwing
                                                                        : controller::LegPhaseInput::kUnknown;
      gait_input.progress[leg] = estimate.gait_progress;
      gait_input.progress_valid[leg] = estimate.progress_valid;
      gait_input.cycle_frequency_hz[leg] = estimate.cycle_frequency_hz;
      gait_input.load_fraction[leg] = estimate.load_fraction;
      const bool true_stance = plant.truth(static_cast<int>(leg)).pilot.stance;
      const bool stance_estimated = estimate.phase == gait::LegPhase::stance;
      const bool swing_estimated = estimate.phase == gait::LegPhase::swing;
      if ((true_stance && stance_estimated) || (!true_stance && swing_estimated)) ++agree[leg];
    }

    // The pilot's truth, for the reward and the score.
    const NodeTruth truth = plant.node_truth();
    truth_input.sample_index = k;
    for (size_t j = 0; j < 4; ++j) {
      truth_input.pilot_position[j] = truth.pilot_position[j];
      truth_input.exo_position[j] = truth.exo_position[j];
      truth_input.pilot_velocity[j] = truth.pilot_velocity[j];
      truth_input.exo_velocity[j] = truth.exo_velocity[j];
    }

    const controller::ControllerStepOutput command = core.step(input, gait_input, truth_input, t);
    torque = command.torques.torque;
    if (sc.model_can_link) {
      for (auto& tau : torque) {
        std::int16_t raw = 0;
        tau = !command.torques.state_invalid && can::torque_to_raw(tau, raw) ? can::raw_to_torque(raw) : 0.0;
      }
    }

    for (size_t j = 0; j < 4; ++j) {
      whole[j].add(truth.pilot_position[j], truth.exo_position[j], truth.interaction_torque[j], torque[j]);
      if (k >= window_start) {
        window[j].add(truth.pilot_position[j], truth.exo_position[j], truth.interaction_torque[j], torque[j]);
      }
    }

    if (record_trace) {
      HualexTraceSample s;
      s.time_s = t;
      for (size_t j = 0; j < 4; ++j) {
        s.pilot_rad[j] = truth.pilot_position[j];
        s.exo_rad[j] = truth.exo_position[j];
        s.predicted_rad[j] = command.torques.desired[j].position;
        s.estimated_rad[j] = input.joints[j].position;
        s.torque_nm[j] = torque[j];
        s.interaction_nm[j] = truth.interaction_torque[j];
        s.alpha[j] = command.gains[j].alpha;
        s.p[j] = command.gains[j].p;
        s.d[j] = command.gains[j].d;
      }
      for (size_t leg = 0; leg < 2; ++leg) {
        s.true_stance[leg] = plant.truth(static_cast<int>(leg)).pilot.stance;
        s.estimated_stance[leg] = gait_input.phase[leg] == controller::LegPhaseInput::kStance;
        s.stance_weight[leg] = command.torques.stance_weight[leg];
      }
      result.trace.push_back(s);
    }

    plant.step(torque, dt);
    result.steps = k + 1;
    if (plant.diverged()) {
      result.diverged = true;
      break;
    }
  }
  result.sim_seconds = static_cast<double>(result.steps) * dt;
  for (size_t j = 0; j < 4; ++j) {
    result.whole_run[j] = whole[j].summary();
    result.last_window[j] = window[j].summary();
  }
  for (size_t leg = 0; leg < 2; ++leg) {
    result.phase_agreement[leg] =
        result.steps ? static_cast<double>(agree[leg]) / static_cast<double>(result.steps) : 0.0;
  }
  result.controller = hualex_law.controller().counters();
  result.dmp_unavailable_steps = hualex_law.prediction_unavailable();
  const auto& counters = core.counters();
  result.supervisor_torque_clips = core.safety().counters().torque_clips;
  result.supervisor_rate_clips = core.safety().counters().rate_clips;
  result.limited_transitions = counters.limited_transitions;
  result.mean_reward =
      counters.reward_terms ? counters.reward_total / static_cast<double>(counters.reward_terms) : 0.0;
  return result;
}

namespace {

std::vector<learning::LossSample> loss_series(const learning::DdpgAgent& agent,
                                              double rl_period_s, int joints_served, bool actor) {
  if (joints_served < 1) throw std::invalid_argument("loss series: joints served must be >= 1");
  std::vector<learning::LossSample> out;
  out.reserve(agent.loss_history().size());
  for (const auto& r : agent.loss_history()) {
    out.push_back({static_cast<double>(r.transitions_observed) / joints_served * rl_period_s,
                   actor ? r.actor_loss : r.critic_loss});
  }
  return out;
}

}  // namespace

std::vector<learning::LossSample> hualex_actor_loss(const learning::DdpgAgent& agent,
                                                    double rl_period_s, int joints_served) {
  return loss_series(agent, rl_period_s, joints_served, true);
}

std::vector<learning::LossSample> hualex_critic_loss(const learning::DdpgAgent& agent,
                                                     double rl_period_s, int joints_served) {
  return loss_series(agent, rl_period_s, joints_served, false);
}

}  // namespace exo::sim
