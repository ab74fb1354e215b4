#pragma once
// HUALEX's control law: the phase-switched multi-controller of common/control (swing 2-link /
// stance 3-link identified models, SAC + PD, bumpless switching) with the DMP prediction of the
// pilot's joints (gait/pilot_motion_predictor.hpp) driven by the gait classifier's progress and
// stride frequency. Without a usable progress for a leg, its PD holds the current state (no
// prediction, counted).
#include "control/hualex_controller.hpp"
#include "controller/joint_space_controller.hpp"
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
