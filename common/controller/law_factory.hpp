#pragma once
// The control law of a plant, from settings a service's command line or config file gives.
#include <memory>
#include <string>

#include "controller/hualex_joint_controller.hpp"
#include "controller/joint_space_controller.hpp"
#include "rig/reference_motion.hpp"

namespace exo::controller {

struct LawSettings {
  std::string plant = "1dof";  // 1dof | hualex
  control::ControllerMode mode = control::ControllerMode::kMulti;
  rig::ReferenceMotionConfig reference;  // 1dof: the rig's reference motion (the prediction th_d)
  HualexJointControllerConfig
      hualex;              // hualex: pilot, terrain, lean, blend, lead (mode above wins)
  std::string deploy_dir;  // hualex: models/hualex.urdf and data/normative_gait.csv (empty: found)
};

// The 1-DOF law uses the controller's identified model of the rig (control::OneDofIdentifiedModel
// defaults) and actuator limit; HUALEX's comes from the URDF scaled to the pilot. Throws
// std::invalid_argument for an unknown plant or bad settings, std::runtime_error for missing or
// malformed model/data files.
std::unique_ptr<JointSpaceController> make_control_law(const LawSettings& settings);

}  // namespace exo::controller
