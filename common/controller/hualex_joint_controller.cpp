#include "controller/hualex_joint_controller.hpp"

#include <algorithm>

#include "hualex/pilot_scaling.hpp"

namespace exo::controller {
namespace {

control::HualexControllerConfig law_config(const hualex::HualexAssets& assets,
                                           const HualexJointControllerConfig& c) {
  control::HualexControllerConfig law;
  law.mode = c.mode;
  // The identified model is the URDF's exo with its adjustable links set to the pilot.
  law.identified = hualex::scale_to_pilot(assets.nominal_exo, hualex::standard_pilot(c.pilot));
  law.ground_slope_rad = gait::terrain_slope_rad(c.terrain);
  law.trunk_forward_lean_rad = c.trunk_forward_lean_rad;
  law.phase_blend_s = c.phase_blend_s;
  return law;
}

gait::LegPhase to_leg_phase(LegPhaseInput p) {
  switch (p) {
    case LegPhaseInput::kStance:
      return gait::LegPhase::stance;
    case LegPhaseInput::kSwing:
      return gait::LegPhase::swing;
    case LegPhaseInput::kUnknown:
      break;
  }
  return gait::LegPhase::unknown;
}

}  // namespace

SafetyLimits hualex_safety_limits(const control::HualexControllerConfig& law, SafetyLimits base) {
  const hualex::ExoModel& model = law.identified;
  const auto& actuators = law.actuators;
  const std::array<double, 4> peak = hualex::joint_peak_torques_nm(model, actuators);
  double rate = 0.0;
  for (int j = 0; j < 4; ++j) {
    const auto& leg = model.leg(j < 2 ? hualex::Side::kLeft : hualex::Side::kRight);
    const auto& limits = (j % 2 == 0 ? leg.hip : leg.knee).limits;
    const auto& actuator = actuators[static_cast<size_t>(j)];
    base.torque_limit_nm[static_cast<size_t>(j)] = peak[static_cast<size_t>(j)];
    rate = std::max(rate, hualex::peak_torque_rate_nm_per_s(actuator, limits.lower_rad,
                                                            limits.upper_rad));
  }
  base.torque_rate_limit_nm_per_s = rate;
  return base;
}

HualexJointController::HualexJointController(const hualex::HualexAssets& assets,
                                             const HualexJointControllerConfig& config)
    : config_(config),
      predictor_(assets.gait_patterns, {config.terrain, config.prediction_lead_s}),
      controller_(law_config(assets, config)) {}

void HualexJointController::compute(
    const JointStateInput& state, const GaitInput& gait, double time_s,
    const std::array<control::MultiControllerGains, kMaxJoints>& gains, ControlTorques& out) {
  for (size_t j = 0; j < 4; ++j) inputs_.joints[j] = state.joints[j];
  for (size_t leg = 0; leg < 2; ++leg) {
    const size_t hip = 2 * leg, knee = hip + 1;
    inputs_.phase[leg] = gait.valid ? to_leg_phase(gait.phase[leg]) : gait::LegPhase::unknown;
    gait::LegJointPrediction p;
    if (gait.valid && predictor_.predict(gait.progress[leg], gait.progress_valid[leg],
                                         gait.cycle_frequency_hz[leg], p)) {
      inputs_.desired[hip] = {p.hip_rad, p.hip_rate_rad_s};
      inputs_.desired[knee] = {p.knee_rad, p.knee_rate_rad_s};
    } else {
      ++prediction_unavailable_;
      inputs_.desired[hip] = {state.joints[hip].position, state.joints[hip].velocity};
      inputs_.desired[knee] = {state.joints[knee].position, state.joints[knee].velocity};
    }
  }
  inputs_.gains = gains;
  // A foot's load means something only once the classifier knows the leg's phase.
  for (size_t leg = 0; leg < 2; ++leg) {
    inputs_.load_fraction[leg] =
        inputs_.phase[leg] != gait::LegPhase::unknown ? gait.load_fraction[leg] : -1.0;
  }
  const auto o = controller_.step(inputs_, time_s);
  out = {};
  for (size_t j = 0; j < 4; ++j) {
    out.torque[j] = o.torque_nm[j];
    out.sac[j] = o.sac_torque_nm[j];
    out.pd[j] = o.pd_torque_nm[j];
    out.desired[j] = inputs_.desired[j];
  }
  out.stance_weight = o.stance_weight;
  out.state_invalid = o.leg_state_invalid[0] || o.leg_state_invalid[1];
}

}  // namespace exo::controller
