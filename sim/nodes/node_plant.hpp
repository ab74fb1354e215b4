#pragma once
// What exo-sim-nodes emulates behind the four node controllers: a plant (1-DOF rig or HUALEX)
// with its pilot, stepped at the control period with the torques the bus delivered, and sensed
// the way the real nodes sense it (encoder ticks, plantar cells, backpack IMU). The simulator's
// truth (pilot and exo angles, interaction torques) is published for scoring only.
#include <array>
#include <cstdint>
#include <memory>
#include <string>

namespace exo::sim {

constexpr int kMaxNodeJoints = 4;  // 0 left hip, 1 left knee, 2 right hip, 3 right knee

struct NodeSensorReadings {
  std::array<int32_t, kMaxNodeJoints> encoder_ticks{};  // absolute, 0 = joint zero
  int32_t encoder_bits = 17;  // the encoders' resolution (ticks 0 .. 2^bits - 1); the rig's 17
  std::array<uint16_t, 4> plantar_counts{};                 // left heel, left toe, right heel, right toe
  std::array<double, 3> imu_acceleration_m_s2{};            // backpack frame, x forward, z up
  std::array<double, 3> imu_angular_rate_rad_s{};
};

struct NodeTruth {
  std::array<double, kMaxNodeJoints> pilot_position{};      // rad
  std::array<double, kMaxNodeJoints> exo_position{};        // rad
  std::array<double, kMaxNodeJoints> interaction_torque{};  // N m
  std::array<double, kMaxNodeJoints> pilot_velocity{};      // rad/s (SimTruth carries them)
  std::array<double, kMaxNodeJoints> exo_velocity{};        // rad/s
};

class NodePlant {
 public:
  virtual ~NodePlant() = default;
  virtual int joint_count() const = 0;           // 1 (rig, joint 0) or 4 (HUALEX)
  virtual double time_s() const = 0;
  // Advances one control period with the actuator torques held (zero-order hold).
  virtual void step(const std::array<double, kMaxNodeJoints>& torque_nm, double dt_s) = 0;
  virtual NodeSensorReadings sense() const = 0;  // at time_s()
  virtual NodeTruth truth() const = 0;           // at time_s()
  virtual bool diverged() const = 0;
};

}  // namespace exo::sim
