#pragma once
// HUALEX's control law: the phase-switched multi-controller of common/control (swing 2-link /
// stance 3-link identified models, SAC + PD, bumpless switching) with the DMP prediction of the
// pilot's joints (gait/pilot_motion_predictor.hpp) driven by the gait classifier's progress and
// stride frequency. Without a usable progress for a leg, its PD holds the current state (no
// prediction, counted).
#include "control/hualex_controller.hpp"
#include "controller/joint_space_controller.hpp"
#include "controller/safety_supervisor.hpp"
#include "gait/pilot_motion_predictor.hpp"
#include "hualex/assets.hpp"
#include "hualex/pilot.hpp"

namespace exo::controller {

struct HualexJointControllerConfig {
  control::ControllerMode mode = control::ControllerMode::kMulti;
  hualex::PilotId pilot = hualex::PilotId::kB;   // the adjustable links are set to this pilot
  gait::Terrain terrain = gait::Terrain::kFlat;  // which DMPs predict, the stance foot's slope
  double trunk_forward_lean_rad = 0.0;           // backpack pitch held by the pilot
  double phase_blend_s = 0.05;                   // model cross-fade after a phase change
  double prediction_lead_s = 0.02;               // see gait/pilot_motion_predictor.hpp
};

// The supervisor's torque and torque-rate limits on HUALEX, from its hydraulic actuators over the
// URDF's joint ranges: per joint the largest torque the actuator can reach anywhere in the range,
// and the fastest any of them can change its torque. The law already keeps every command within
// what the actuator can do at its angle (control/hualex_controller.hpp), so these bound only a
// faulty law and the ramp after passive; the in-process simulator and exo-controller both take
// them from here. The other limits are `base`'s.
SafetyLimits hualex_safety_limits(const control::HualexControllerConfig& law, SafetyLimits base = {});

class HualexJointController : public JointSpaceController {
 public:
  // Throws std::invalid_argument for a bad configuration (see HualexController).
  HualexJointController(const hualex::HualexAssets& assets,
                        const HualexJointControllerConfig& config);
  int joint_count() const override { return 4; }
  void compute(const JointStateInput& state, const GaitInput& gait, double time_s,
               const std::array<control::MultiControllerGains, kMaxJoints>& gains,
               ControlTorques& out) override;

  // Leg-samples without a usable gait progress (PD then holds the current state: no prediction).
  uint64_t prediction_unavailable() const { return prediction_unavailable_; }
  const control::HualexController& controller() const { return controller_; }
  const HualexJointControllerConfig& config() const { return config_; }

 private:
  HualexJointControllerConfig config_;
  gait::PilotMotionPredictor predictor_;
  control::HualexController controller_;
  control::HualexControllerInputs inputs_;
  uint64_t prediction_unavailable_ = 0;
};

}  // namespace exo::controller
