#include "nodes/one_dof_node_plant.hpp"

#include <cmath>
#include <stdexcept>

#include "estimation/absolute_encoder.hpp"

namespace exo::sim {

OneDofNodePlant::OneDofNodePlant(const OneDofNodePlantConfig& config)
    : truth_(
          (config.identified.validate(), config.identified.with_model_error(config.model_error))),
      encoder_bits_(config.encoder_bits),
      pilot_(config.pilot) {
  if (!(config.model_error >= 0.0 && config.model_error <= 1.0)) {
    throw std::invalid_argument("model_error must be in [0, 1]");
  }
  if (!estimation::fits_feedback_frame_bits(encoder_bits_)) {
    throw std::invalid_argument(
        "encoder_bits must be " + std::to_string(estimation::kMinEncoderBits) + ".." +
        std::to_string(estimation::kFeedbackTickBits) +
        " (the feedback frame carries 19-bit ticks), got " + std::to_string(encoder_bits_));
  }
}

double OneDofNodePlant::time_s() const { return static_cast<double>(steps_) * dt_s_; }

void OneDofNodePlant::step(const std::array<double, kMaxNodeJoints>& torque_nm, double dt_s) {
  if (!(dt_s > 0.0)) throw std::invalid_argument("the control period must be > 0 s");
  if (dt_s_ == 0.0) {
    dt_s_ = dt_s;
  } else if (dt_s != dt_s_) {
    throw std::invalid_argument("OneDofNodePlant: the control period must not change during a run");
  }
  if (diverged_) return;
  const double t = static_cast<double>(steps_) * dt_s_;
  auto pilot_at = [this](double time) { return pilot_.actual(time); };
  state_ = rig::rk4_step(truth_, state_, torque_nm[0], t, dt_s_, pilot_at);
  ++steps_;
  if (!std::isfinite(state_.position) || !std::isfinite(state_.velocity) ||
      std::abs(state_.position) > M_PI) {
    diverged_ = true;
  }
}

NodeSensorReadings OneDofNodePlant::sense() const {
  NodeSensorReadings readings;
  readings.encoder_bits = encoder_bits_;
  readings.encoder_ticks[0] = estimation::angle_to_ticks(state_.position, readings.encoder_bits);
  readings.imu_acceleration_m_s2 = {0.0, 0.0, truth_.gravity_m_s2};
  return readings;
}

NodeTruth OneDofNodePlant::truth() const {
  NodeTruth truth;
  const rig::PilotSample human = pilot_.actual(time_s());
  truth.pilot_position[0] = human.position;
  truth.pilot_velocity[0] = human.velocity;
  truth.exo_position[0] = state_.position;
  truth.exo_velocity[0] = state_.velocity;
  truth.interaction_torque[0] = rig::interaction_torque(truth_, state_, human);
  return truth;
}

}  // namespace exo::sim
