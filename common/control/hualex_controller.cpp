#include "control/hualex_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace exo::control {
namespace {

bool finite(const JointKinematics& s) {
  return std::isfinite(s.position) && std::isfinite(s.velocity) && std::isfinite(s.acceleration);
}

}  // namespace

HualexController::LegModels HualexController::make_leg_models(const HualexControllerConfig& c,
                                                              hualex::Side side) {
  hualex::StanceLoad single;
  single.backpack_share = 1.0;
  hualex::StanceLoad shared;
  shared.backpack_share = 0.5;
  return {hualex::make_swing_leg_model(c.identified.leg(side), c.trunk_forward_lean_rad),
          hualex::make_stance_leg_model(c.identified, side, single, c.ground_slope_rad),
          hualex::make_stance_leg_model(c.identified, side, shared, c.ground_slope_rad)};
}

HualexController::HualexController(const HualexControllerConfig& config)
    : config_(config),
      models_{make_leg_models(config, hualex::Side::kLeft),
              make_leg_models(config, hualex::Side::kRight)} {
  if (!gains_are_valid(config_.safe_gains)) {
    throw std::invalid_argument("HUALEX controller: safe gains must have alpha >= 1, P >= 0, D >= 0");
  }
  if (!(config_.full_stance_load_fraction > 0.0) || !std::isfinite(config_.full_stance_load_fraction)) {
    throw std::invalid_argument("HUALEX controller: full_stance_load_fraction must be finite and > 0");
  }
  if (!(config_.phase_blend_s >= 0.0) || !std::isfinite(config_.phase_blend_s)) {
    throw std::invalid_argument("HUALEX controller: phase_blend_s must be a finite time >= 0 s");
  }
  for (int j = 0; j < kHualexJointCount; ++j) {
    const double limit = config_.torque_limit_nm[static_cast<size_t>(j)];
    if (!(limit >= 0.0) || !std::isfinite(limit)) {
      throw std::invalid_argument(std::string("HUALEX controller: torque limit of ") +
                                  hualex_joint_name(j) +
                                  " must be finite and >= 0 N m (0: the hydraulic actuator's range)");
    }
    hualex::validate(config_.actuators[static_cast<size_t>(j)]);
  }
  // Closing the stance chain (header comment; hualex::stance_constraint).
  for (int leg = 0; leg < 2; ++leg) {
    const auto constraint = hualex::stance_constraint(models_[static_cast<size_t>(leg)].stance_single,
                                                      config_.trunk_forward_lean_rad);
    stance_map_[static_cast<size_t>(leg)] = constraint.map;
    stance_offset_[static_cast<size_t>(leg)] = constraint.offset;
  }
}

void HualexController::reset() {
  weight_ = {};
  previous_torque_ = {};
  previous_stance_ = {};
  started_ = false;
  last_time_s_ = 0.0;
}

double HualexController::stance_ankle_rad(int leg, double hip_rad, double knee_rad) const {
  const auto& a = stance_map_[static_cast<size_t>(leg)];
  return a(hualex::kStanceAnkle, 0) * knee_rad + a(hualex::kStanceAnkle, 1) * hip_rad +
         stance_offset_[static_cast<size_t>(leg)](hualex::kStanceAnkle);
}

void HualexController::swing_load(int leg, const JointKinematics& hip, const JointKinematics& knee,
                                  double& hip_nm, double& knee_nm) {
  const Eigen::Vector2d q(hip.position, knee.position);
  const Eigen::Vector2d qd(hip.velocity, knee.velocity);
  const Eigen::Vector2d qdd(hip.acceleration, knee.acceleration);
  const auto& tau =
      hualex::inverse_dynamics(models_[static_cast<size_t>(leg)].swing, swing_ws_, q, qd, qdd);
  hip_nm = tau(hualex::kSwingHip);
  knee_nm = tau(hualex::kSwingKnee);
}

std::array<double, 2> HualexController::backpack_shares(const std::array<gait::LegPhase, 2>& phase,
                                                        const std::array<double, 2>& load) {
  if (load[0] >= 0.0 && load[1] >= 0.0 && std::max(load[0], 0.0) + std::max(load[1], 0.0) > 1e-6) {
    // Both feet's loads known: the backpack follows them (a foot in the air carries ~0).
    const double wl = std::max(0.0, load[0]), wr = std::max(0.0, load[1]);
    return {wl / (wl + wr), wr / (wl + wr)};
  }
  const bool left = phase[0] == gait::LegPhase::stance, right = phase[1] == gait::LegPhase::stance;
  if (left != right) return {left ? 1.0 : 0.0, right ? 1.0 : 0.0};
  if (!left) return {0.0, 0.0};
  return {0.5, 0.5};
}

void HualexController::stance_load_shared(int leg, double share, const JointKinematics& hip,
                                          const JointKinematics& knee, double& hip_nm,
                                          double& knee_nm) {
  const auto& a = stance_map_[static_cast<size_t>(leg)];
  const Eigen::Vector2d z(knee.position, hip.position);
  const Eigen::Vector2d zd(knee.velocity, hip.velocity);
  const Eigen::Vector2d zdd(knee.acceleration, hip.acceleration);
  const Eigen::Vector3d q = a * z + stance_offset_[static_cast<size_t>(leg)];
  const Eigen::Vector3d qd = a * zd;
  // The constrained chain (header comment): q3'' = A z'', load A^T tau3, i.e. each of the knee
  // and hip rows plus its share of the ankle row; inertia of the leg's links, gravity with the
  // backpack's share: tau3 = ID_legs(q, q', q'') - G_legs(q) + G_share(q), with
  // ID_legs = 2 ID_half - ID_whole (linear in the backpack's mass and inertia), likewise
  // G_share = (2 - 2 share) G_half + (2 share - 1) G_whole.
  const Eigen::Vector3d qdd = a * zdd;
  const auto& models = models_[static_cast<size_t>(leg)];
  const Eigen::Vector3d whole = hualex::inverse_dynamics(models.stance_single, stance_ws_, q, qd, qdd);
  const Eigen::Vector3d half =
      hualex::inverse_dynamics(models.stance_double, stance_double_ws_, q, qd, qdd);
  const Eigen::Vector3d legs_inertial = 2.0 * (half - stance_double_ws_.gravity_torque) -
                                        (whole - stance_ws_.gravity_torque);
  const Eigen::Vector3d load = legs_inertial + (2.0 - 2.0 * share) * stance_double_ws_.gravity_torque +
                               (2.0 * share - 1.0) * stance_ws_.gravity_torque;
  knee_nm = load(hualex::kStanceKnee) + a(hualex::kStanceAnkle, 0) * load(hualex::kStanceAnkle);
  hip_nm = load(hualex::kStanceHip) + a(hualex::kStanceAnkle, 1) * load(hualex::kStanceAnkle);
}

HualexControllerOutputs HualexController::step(const HualexControllerInputs& in, double time_s) {
  HualexControllerOutputs out;
  double dt = 0.0;
  if (started_) {
    if (!(time_s > last_time_s_)) {
      throw std::invalid_argument("HUALEX controller: time must increase between steps");
    }
    dt = time_s - last_time_s_;
  }
  const bool use_sac = config_.mode == ControllerMode::kSac || config_.mode == ControllerMode::kMulti;
  const bool use_pd = config_.mode == ControllerMode::kPd || config_.mode == ControllerMode::kMulti;
  const std::array<double, 2> shares = backpack_shares(in.phase, in.load_fraction);

  for (int leg = 0; leg < 2; ++leg) {
    const auto l = static_cast<size_t>(leg);
    const int hip = hualex_hip_index(leg), knee = hualex_knee_index(leg);
    const auto& hip_state = in.joints[static_cast<size_t>(hip)];
    const auto& knee_state = in.joints[static_cast<size_t>(knee)];
    const bool stance = in.phase[l] == gait::LegPhase::stance;

    const double load = in.load_fraction[l];
    const bool weight_from_load = config_.stance_weight_from_load && load >= 0.0 && std::isfinite(load);
    if (weight_from_load) {
      // The leg's own load (header comment): no debounce, no blend.
      if (started_ && stance != previous_stance_[l]) ++counters_.phase_changes;
      weight_[l] = std::clamp(load / config_.full_stance_load_fraction, 0.0, 1.0);
    } else if (!started_) {
      weight_[l] = stance ? 1.0 : 0.0;
    } else {
      if (stance != previous_stance_[l]) ++counters_.phase_changes;
      const double target = stance ? 1.0 : 0.0;
      const double max_change = config_.phase_blend_s > 0.0 ? dt / config_.phase_blend_s : 1.0;
      weight_[l] += std::clamp(target - weight_[l], -max_change, max_change);
    }
    previous_stance_[l] = stance;
    out.stance_weight[l] = weight_[l];

    if (!finite(hip_state) || !finite(knee_state)) {
      previous_torque_[static_cast<size_t>(hip)] = 0.0;
      previous_torque_[static_cast<size_t>(knee)] = 0.0;
      ++counters_.invalid_state_steps;
      out.leg_state_invalid[l] = true;
      continue;  // zero torque on this leg: never act on a state we cannot trust
    }
    out.ankle_estimate_rad[l] = stance_ankle_rad(leg, hip_state.position, knee_state.position);

    double model_hip = 0.0, model_knee = 0.0;
    if (use_sac) {
      const double w = weight_[l];
      double swing_hip = 0.0, swing_knee = 0.0, stance_hip = 0.0, stance_knee = 0.0;
      if (w < 1.0) swing_load(leg, hip_state, knee_state, swing_hip, swing_knee);
      // With the loads, the share follows the foot (0 once it has lifted off). By phase alone, a
      // leg whose stance model fades out keeps the whole backpack's weight in it, so the blend
      // stays bumpless (the share would otherwise drop at the switch).
      const double share = weight_from_load || stance ? shares[l] : 1.0;
      if (w > 0.0) stance_load_shared(leg, share, hip_state, knee_state, stance_hip, stance_knee);
      model_hip = (1.0 - w) * swing_hip + w * stance_hip;
      model_knee = (1.0 - w) * swing_knee + w * stance_knee;
    }
    out.model_torque_nm[static_cast<size_t>(hip)] = model_hip;
    out.model_torque_nm[static_cast<size_t>(knee)] = model_knee;

    for (const int j : {hip, knee}) {
      const auto ju = static_cast<size_t>(j);
      MultiControllerGains gains = in.gains[ju];
      if (!gains_are_valid(gains)) {
        ++counters_.invalid_gain_steps;
        gains = config_.safe_gains;
        out.used_safe_gains[ju] = true;
      }
      if (use_sac) out.sac_torque_nm[ju] = (1.0 - 1.0 / gains.alpha) * out.model_torque_nm[ju];
      if (use_pd) {
        const auto& desired = in.desired[ju];
        if (std::isfinite(desired.position) && std::isfinite(desired.velocity)) {
          out.pd_torque_nm[ju] = auxiliary_pd_torque(gains.p, gains.d, desired,
                                                     in.joints[ju].position, in.joints[ju].velocity);
        } else {
          ++counters_.invalid_desired_steps;
        }
      }
      const double total = out.sac_torque_nm[ju] + out.pd_torque_nm[ju];
      // The actuator (header comment): its torque range at the joint's angle, then how far its
      // torque can move in this period (not on the first step: the supervisor ramps from 0).
      const double flat = config_.torque_limit_nm[ju];
      const hualex::TorqueRange range =
          flat > 0.0 ? hualex::TorqueRange{-flat, flat}
                     : hualex::torque_range(config_.actuators[ju], in.joints[ju].position);
      double tau = std::clamp(total, range.min_nm, range.max_nm);
      if (started_ && config_.actuator_rate_limit) {
        const double step = hualex::torque_rate_limit_nm_per_s(config_.actuators[ju],
                                                               in.joints[ju].position) * dt;
        const double ramped = std::clamp(tau, previous_torque_[ju] - step, previous_torque_[ju] + step);
        if (ramped != tau) ++counters_.rate_limited;
        tau = ramped;
      }
      out.torque_nm[ju] = tau;
      previous_torque_[ju] = tau;
      if (tau != total) {
        out.saturated[ju] = true;
        ++counters_.saturations;
      }
    }
  }
  started_ = true;
  last_time_s_ = time_s;
  return out;
}

}  // namespace exo::control
