#pragma once
// The 1-DOF rig's control law: the multi-controller of common/control with the rig's reference
// motion (rig/reference_motion.hpp) as the prediction th_d, evaluated at the nodes' sample clock.
#include "controller/joint_space_controller.hpp"
#include "rig/reference_motion.hpp"

namespace exo::controller {

class RigJointController : public JointSpaceController {
 public:
  RigJointController(const control::MultiControllerConfig& config,
                     const rig::ReferenceMotionConfig& reference);
  int joint_count() const override { return 1; }
  void compute(const JointStateInput& state, const GaitInput& gait, double time_s,
               const std::array<control::MultiControllerGains, kMaxJoints>& gains,
               ControlTorques& out) override;
  const control::MultiController& controller() const { return controller_; }

 private:
  control::MultiController controller_;
  rig::ReferenceMotion reference_;
};

}  // namespace exo::controller
