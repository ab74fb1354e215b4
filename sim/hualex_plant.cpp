#include "hualex_plant.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "estimation/absolute_encoder.hpp"

namespace exo::sim {
namespace {

hualex::Side side_of(int leg) { return leg == 0 ? hualex::Side::kLeft : hualex::Side::kRight; }

double smoothstep(double edge0, double edge1, double x) {
  const double u = std::clamp((x - edge0) / (edge1 - edge0), 0.0, 1.0);
  return u * u * (3.0 - 2.0 * u);
}

// The payload as a point mass at the backpack's centre of mass: the COM stays, and a point at the
// COM adds nothing to the inertia about it.
hualex::ExoModel with_payload(hualex::ExoModel model, double payload_kg) {
  if (!(payload_kg >= 0.0) || !std::isfinite(payload_kg)) {
    throw std::invalid_argument("HUALEX plant: payload must be >= 0 kg");
  }
  model.backpack.mass_kg += payload_kg;
  return model;
}

}  // namespace

HualexPlant::LegModels HualexPlant::make_leg_models(const hualex::ExoModel& model, int leg,
                                                    const HualexPlantConfig& config) {
  const double slope = terrain_slope_rad(config.pilot_motion.terrain);
  hualex::StanceLoad single, shared;
  single.backpack_share = 1.0;
  shared.backpack_share = 0.5;
  return {hualex::make_swing_leg_model(model.leg(side_of(leg)), config.trunk_forward_lean_rad),
          hualex::make_stance_leg_model(model, side_of(leg), single, slope),
          hualex::make_stance_leg_model(model, side_of(leg), shared, slope)};
}

HualexPlant::HualexPlant(const hualex::ExoModel& identified,
                         const hualex::PilotAnthropometrics& pilot,
                         const gait::NormativeGaitData& gait_data, const HualexPlantConfig& config)
    : true_model_(with_payload(hualex::with_inertial_error(identified, config.model_error),
                               config.payload_kg)),
      config_(config),
      pilot_(gait_data, pilot, config.pilot_motion, config.max_duration_s),
      models_{make_leg_models(true_model_, 0, config), make_leg_models(true_model_, 1, config)},
      sensor_rng_(config.sensor_seed * 0xD1B54A32D192ED03ULL + 5) {
  for (int j = 0; j < 4; ++j) {
    if (!(config.cuff_stiffness_nm_per_rad[static_cast<size_t>(j)] > 0.0) ||
        !(config.cuff_damping_nms_per_rad[static_cast<size_t>(j)] >= 0.0)) {
      throw std::invalid_argument("HUALEX plant: cuff stiffness must be > 0 and damping >= 0");
    }
  }
  if (!(config.plantar_counts_per_newton > 0.0) || !(config.plantar_noise_counts >= 0.0)) {
    throw std::invalid_argument("HUALEX plant: plantar gain must be > 0 and noise >= 0");
  }
  if (!estimation::valid_encoder_bits(config.encoder_bits)) {
    throw std::invalid_argument("HUALEX plant: encoder bits must be " +
                                std::to_string(estimation::kMinEncoderBits) + " .. " +
                                std::to_string(estimation::kMaxEncoderBits));
  }
  for (int leg = 0; leg < 2; ++leg) {
    // The constraint the controller assumes (hualex::stance_constraint), on the true model: the
    // pilot's trunk really holds the backpack's pitch, so the plant closes the chain the same way.
    // What the plant models beyond the controller (true masses, the backpack's share by phase) is
    // in acceleration() below.
    const auto constraint = hualex::stance_constraint(models_[static_cast<size_t>(leg)].stance_single,
                                                      config.trunk_forward_lean_rad);
    stance_map_[static_cast<size_t>(leg)] = constraint.map;
    stance_offset_[static_cast<size_t>(leg)] = constraint.offset;
  }
  body_weight_n_ = (pilot.body_mass_kg + true_model_.total_mass_kg()) * hualex::kStandardGravity_m_s2;
  // The exo starts where the pilot is, moving with it.
  for (int leg = 0; leg < 2; ++leg) {
    const HualexLegMotion m = pilot_.leg(leg, 0.0);
    state_[static_cast<size_t>(leg)].q = {m.hip_rad, m.knee_rad};
    state_[static_cast<size_t>(leg)].qd = {m.hip_rate_rad_s, m.knee_rate_rad_s};
  }
  update_truth_and_sensors();
}

Eigen::Vector2d HualexPlant::acceleration(int leg, bool stance, double share, double time_s,
                                          const Eigen::Vector2d& q, const Eigen::Vector2d& qd,
                                          const Eigen::Vector2d& actuator) {
  const HualexLegMotion pilot = pilot_.leg(leg, time_s);
  const auto hip = static_cast<size_t>(2 * leg), knee = hip + 1;
  const Eigen::Vector2d interaction(
      config_.cuff_stiffness_nm_per_rad[hip] * (pilot.hip_rad - q(0)) +
          config_.cuff_damping_nms_per_rad[hip] * (pilot.hip_rate_rad_s - qd(0)),
      config_.cuff_stiffness_nm_per_rad[knee] * (pilot.knee_rad - q(1)) +
          config_.cuff_damping_nms_per_rad[knee] * (pilot.knee_rate_rad_s - qd(1)));
  const Eigen::Vector2d torque = actuator + interaction;  // (hip, knee)
  const LegModels& models = models_[static_cast<size_t>(leg)];
  if (!stance) return hualex::forward_dynamics(models.swing, swing_ws_, q, qd, torque);

  // Stance (header comment): q3 = A z + b with z = (knee, hip); Lagrange's equations of the
  // constrained chain are the projection A^T of the 3-link ones: the straps' pitch moment does no
  // work on motions that keep the pitch, the ankle's torque is zero (passive), and the knee and
  // hip rows of A are the identity, so A^T Q = (tau_knee, tau_hip):
  //   (A^T M A) z'' = (tau_knee, tau_hip) - A^T (C A z' + G)      (A constant: no A' z' term),
  // M, C of the leg's links, G with the backpack's share of the weight.
  const auto& a = stance_map_[static_cast<size_t>(leg)];
  const auto l = static_cast<size_t>(leg);
  const Eigen::Vector2d z(q(1), q(0)), zd(qd(1), qd(0));
  const Eigen::Vector3d q3 = a * z + stance_offset_[l];
  const Eigen::Vector3d qd3 = a * zd;
  // Linear in the backpack's mass: leg links only = 2 x (half backpack) - (whole backpack).
  hualex::compute_dynamics(models.stance_single, stance_ws_, q3, qd3);
  hualex::compute_dynamics(models.stance_double, stance_double_ws_, q3, qd3);
  const Eigen::Matrix3d leg_mass = 2.0 * stance_double_ws_.mass_matrix - stance_ws_.mass_matrix;
  const Eigen::Vector3d leg_coriolis =
      (2.0 * stance_double_ws_.coriolis_matrix - stance_ws_.coriolis_matrix) * qd3;
  // G is linear in the backpack's mass too: the share's weight from the whole and half models.
  const Eigen::Vector3d gravity = (2.0 - 2.0 * share) * stance_double_ws_.gravity_torque +
                                  (2.0 * share - 1.0) * stance_ws_.gravity_torque;
  const Eigen::Matrix2d reduced_mass = a.transpose() * leg_mass * a;
  const Eigen::Vector2d rhs =
      Eigen::Vector2d(torque(1), torque(0)) - a.transpose() * (leg_coriolis + gravity);
  const Eigen::Vector2d zdd = reduced_mass.ldlt().solve(rhs);
  return {zdd(1), zdd(0)};
}

void HualexPlant::step(const std::array<double, 4>& actuator_torque_nm, double dt_s) {
  if (!(dt_s > 0.0)) throw std::invalid_argument("HUALEX plant: dt must be > 0 s");
  if (!diverged_) {
    // Each leg's model is the one of its true phase at the start of the period.
    for (int leg = 0; leg < 2; ++leg) {
      const bool stance = truth_[static_cast<size_t>(leg)].pilot.stance;
      const Eigen::Vector2d tau(actuator_torque_nm[static_cast<size_t>(2 * leg)],
                                actuator_torque_nm[static_cast<size_t>(2 * leg + 1)]);
      LegState& s = state_[static_cast<size_t>(leg)];
      const double t = time_s_, h = dt_s;
      auto f = [&](double tt, const Eigen::Vector2d& q, const Eigen::Vector2d& qd) {
        return acceleration(leg, stance, backpack_share_[static_cast<size_t>(leg)], tt, q, qd, tau);
      };
      const Eigen::Vector2d k1v = s.qd, k1a = f(t, s.q, s.qd);
      const Eigen::Vector2d q2 = s.q + 0.5 * h * k1v, v2 = s.qd + 0.5 * h * k1a;
      const Eigen::Vector2d k2a = f(t + 0.5 * h, q2, v2);
      const Eigen::Vector2d q3 = s.q + 0.5 * h * v2, v3 = s.qd + 0.5 * h * k2a;
      const Eigen::Vector2d k3a = f(t + 0.5 * h, q3, v3);
      const Eigen::Vector2d q4 = s.q + h * v3, v4 = s.qd + h * k3a;
      const Eigen::Vector2d k4a = f(t + h, q4, v4);
      s.q += h / 6.0 * (k1v + 2.0 * v2 + 2.0 * v3 + v4);
      s.qd += h / 6.0 * (k1a + 2.0 * k2a + 2.0 * k3a + k4a);
      if (!s.q.allFinite() || !s.qd.allFinite() || s.q.cwiseAbs().maxCoeff() > M_PI) {
        diverged_ = true;
      }
    }
  }
  time_s_ += dt_s;
  update_truth_and_sensors();
}

void HualexPlant::update_truth_and_sensors() {
  const double t = time_s_;
  std::array<double, 2> load_weight{};
  const double stance_fraction = pilot_.stance_fraction();
  const double unloading = std::max(0.1, (stance_fraction - 0.5) / stance_fraction);
  for (int leg = 0; leg < 2; ++leg) {
    const auto l = static_cast<size_t>(leg);
    HualexLegTruth& tr = truth_[l];
    tr.pilot = pilot_.leg(leg, t);
    const LegState& s = state_[l];
    tr.exo_hip_rad = s.q(0);
    tr.exo_knee_rad = s.q(1);
    tr.exo_hip_rate_rad_s = s.qd(0);
    tr.exo_knee_rate_rad_s = s.qd(1);
    tr.hip_interaction_nm = config_.cuff_stiffness_nm_per_rad[2 * l] * (tr.pilot.hip_rad - s.q(0)) +
                            config_.cuff_damping_nms_per_rad[2 * l] * (tr.pilot.hip_rate_rad_s - s.qd(0));
    tr.knee_interaction_nm =
        config_.cuff_stiffness_nm_per_rad[2 * l + 1] * (tr.pilot.knee_rad - s.q(1)) +
        config_.cuff_damping_nms_per_rad[2 * l + 1] * (tr.pilot.knee_rate_rad_s - s.qd(1));
    readings_.encoder_bits = config_.encoder_bits;
    readings_.encoder_ticks[2 * l] = estimation::angle_to_ticks(s.q(0), config_.encoder_bits);
    readings_.encoder_ticks[2 * l + 1] = estimation::angle_to_ticks(s.q(1), config_.encoder_bits);
    if (tr.pilot.stance) {
      const double sp = tr.pilot.stance_progress;
      load_weight[l] = smoothstep(0.0, 0.04, sp) * (1.0 - smoothstep(1.0 - unloading, 1.0, sp));
    }
  }
  // Plantar cells: the body weight shared by the loading weights, heel-to-toe roll-over.
  const double total_weight = load_weight[0] + load_weight[1];
  // The backpack's weight follows the feet's loads (header comment); a stance leg with no load
  // yet and nothing on the other foot (the very first instant) carries all of it.
  for (size_t l = 0; l < 2; ++l) {
    backpack_share_[l] = !truth_[l].pilot.stance ? 0.0
                         : total_weight > 1e-9   ? load_weight[l] / total_weight
                                                 : 1.0;
  }
  for (int leg = 0; leg < 2; ++leg) {
    const auto l = static_cast<size_t>(leg);
    const double foot_force =
        total_weight > 1e-9 ? body_weight_n_ * load_weight[l] / total_weight : 0.0;
    const double heel_share = 1.0 - smoothstep(0.2, 0.7, truth_[l].pilot.stance_progress);
    const std::array<double, 2> cell_force{foot_force * heel_share, foot_force * (1.0 - heel_share)};
    for (size_t c = 0; c < 2; ++c) {
      const double counts = config_.plantar_offset_counts +
                            config_.plantar_counts_per_newton * cell_force[c] +
                            config_.plantar_noise_counts * sensor_rng_.standard_normal();
      readings_.plantar_counts[2 * l + c] =
          static_cast<uint16_t>(std::clamp(std::round(counts), 0.0, 4095.0));
    }
  }
  // Backpack IMU on the inverted-pendulum arc (header comment); two steps per stride, the arc's
  // top at mid single support of each leg (left at stride phase 0.3, right at 0.8).
  double phase = 0.0, rate = 0.0;
  pilot_.gait_phase(t, phase, rate);
  const double speed = pilot_.stride_length_m() * rate;
  const double step_length = 0.5 * pilot_.stride_length_m();
  const double leg_length = pilot_.leg_length_m();
  const double excursion =
      0.5 * (leg_length - std::sqrt(std::max(0.0, leg_length * leg_length - 0.25 * step_length * step_length)));
  const double step_rate = 4.0 * M_PI * rate;  // rad/s of the step oscillation
  const double arc = 4.0 * M_PI * phase - 1.2 * M_PI;
  const double g = hualex::kStandardGravity_m_s2;
  readings_.imu_acceleration_m_s2 = {
      (g * excursion / std::max(speed, 0.1)) * step_rate * std::sin(arc) +
          config_.imu_acceleration_noise_m_s2 * sensor_rng_.standard_normal(),
      config_.imu_acceleration_noise_m_s2 * sensor_rng_.standard_normal(),
      g - excursion * step_rate * step_rate * std::cos(arc) +
          config_.imu_acceleration_noise_m_s2 * sensor_rng_.standard_normal()};
  readings_.imu_angular_rate_rad_s = {
      config_.imu_rate_noise_rad_s * sensor_rng_.standard_normal(),
      config_.trunk_pitch_amplitude_rad * step_rate * std::cos(4.0 * M_PI * phase) +
          config_.imu_rate_noise_rad_s * sensor_rng_.standard_normal(),
      config_.imu_rate_noise_rad_s * sensor_rng_.standard_normal()};
}

NodeTruth HualexPlant::node_truth() const {
  NodeTruth out;
  for (size_t l = 0; l < 2; ++l) {
    const auto& tr = truth_[l];
    out.pilot_position[2 * l] = tr.pilot.hip_rad;
    out.pilot_position[2 * l + 1] = tr.pilot.knee_rad;
    out.exo_position[2 * l] = tr.exo_hip_rad;
    out.exo_position[2 * l + 1] = tr.exo_knee_rad;
    out.interaction_torque[2 * l] = tr.hip_interaction_nm;
    out.interaction_torque[2 * l + 1] = tr.knee_interaction_nm;
    // The rates too: the distributed controller's reward has an e' term.
    out.pilot_velocity[2 * l] = tr.pilot.hip_rate_rad_s;
    out.pilot_velocity[2 * l + 1] = tr.pilot.knee_rate_rad_s;
    out.exo_velocity[2 * l] = tr.exo_hip_rate_rad_s;
    out.exo_velocity[2 * l + 1] = tr.exo_knee_rate_rad_s;
  }
  return out;
}

double HualexPlant::leg_kinetic_energy_j(int leg) {
  const auto l = static_cast<size_t>(leg);
  const LegState& s = state_[l];
  if (!truth_[l].pilot.stance) return hualex::kinetic_energy(models_[l].swing, swing_ws_, s.q, s.qd);
  // The constrained stance chain: the ankle moves with the exo's knee and hip (q3' = A z').
  const Eigen::Vector2d z(s.q(1), s.q(0)), zd(s.qd(1), s.qd(0));
  const Eigen::Vector3d q3 = stance_map_[l] * z + stance_offset_[l];
  const Eigen::Vector3d qd3 = stance_map_[l] * zd;
  // The leg's own links (the trunk straps move the backpack; header comment).
  return 2.0 * hualex::kinetic_energy(models_[l].stance_double, stance_double_ws_, q3, qd3) -
         hualex::kinetic_energy(models_[l].stance_single, stance_ws_, q3, qd3);
}

}  // namespace exo::sim
