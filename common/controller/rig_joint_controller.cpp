#include "controller/rig_joint_controller.hpp"

namespace exo::controller {

RigJointController::RigJointController(const control::MultiControllerConfig& config,
                                       const rig::ReferenceMotionConfig& reference)
    : controller_(config), reference_(reference) {}

void RigJointController::compute(const JointStateInput& state, const GaitInput&, double time_s,
                                 const std::array<control::MultiControllerGains, kMaxJoints>& gains,
                                 ControlTorques& out) {
  const auto prediction = reference_.sample(time_s);
  const control::DesiredMotion desired{prediction.position, prediction.velocity};
  const auto command = controller_.step(state.joints[0], desired, gains[0]);
  out = {};
  out.torque[0] = command.torque;
  out.sac[0] = command.sac_torque;
  out.pd[0] = command.pd_torque;
  out.desired[0] = desired;
  out.state_invalid = command.state_invalid;
}

}  // namespace exo::controller
