#pragma once
// The 1-DOF rig behind node 0, for exo-sim-nodes: exactly the plant, pilot and encoder of the
// in-process run (run_one_dof in one_dof_simulation.cpp), so a lock-step run over the bus can equal
// the in-process run bit for bit. That fixes the details: the state starts at rest at 0 rad, step
// k integrates from t = k * dt (not an accumulated sum) with one rk4_step and the pilot's *actual*
// motion, the encoder is estimation::angle_to_ticks, and the run is diverged (state frozen) once
// the angle is non-finite or beyond +-pi.
//
// The rig has no plantar cells (counts 0) and a fixed backpack IMU: it reads the specific force of
// gravity, +g along z (z up), and no rotation.
#include <array>
#include <cstdint>

#include "nodes/node_plant.hpp"
#include "pilot_motion.hpp"
#include "rig/one_dof_plant.hpp"

namespace exo::sim {

struct OneDofNodePlantConfig {
  rig::OneDofParameters identified;  // the controller's model; the plant adds model_error
  double model_error = 0.0;          // true J, B, m = (1 + model_error) x identified
  PilotMotionConfig pilot;
  int encoder_bits = 17;  // the rig's encoder (estimation::kEncoderBits); 10 .. 19 (the frame's)
};

class OneDofNodePlant final : public NodePlant {
 public:
  // Throws std::invalid_argument for non-physical parameters or a bad pilot.
  explicit OneDofNodePlant(const OneDofNodePlantConfig& config);

  int joint_count() const override { return 1; }
  double time_s() const override;
  // Uses torque_nm[0]; the other joints do not exist on the rig. dt_s must stay the same for the
  // whole run (throws std::invalid_argument otherwise): time is step count x dt, as in run_one_dof.
  void step(const std::array<double, kMaxNodeJoints>& torque_nm, double dt_s) override;
  NodeSensorReadings sense() const override;
  NodeTruth truth() const override;
  bool diverged() const override { return diverged_; }

  const rig::OneDofState& state() const { return state_; }
  std::uint64_t steps() const { return steps_; }
  const rig::OneDofParameters& true_parameters() const { return truth_; }

 private:
  rig::OneDofParameters truth_;
  int encoder_bits_;
  PilotMotion pilot_;
  rig::OneDofState state_{};
  std::uint64_t steps_ = 0;
  double dt_s_ = 0.0;  // 0 until the first step
  bool diverged_ = false;
};

}  // namespace exo::sim
