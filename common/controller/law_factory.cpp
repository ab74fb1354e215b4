#include "controller/law_factory.hpp"

#include <stdexcept>

#include "controller/rig_joint_controller.hpp"

namespace exo::controller {

std::unique_ptr<JointSpaceController> make_control_law(const LawSettings& s) {
  if (s.plant == "1dof") {
    control::MultiControllerConfig c;  // the identified rig and its actuator limit
    c.mode = s.mode;
    return std::make_unique<RigJointController>(c, s.reference);
  }
  if (s.plant == "hualex") {
    const auto assets =
        hualex::HualexAssets::load(s.deploy_dir.empty() ? hualex::find_deploy_dir() : s.deploy_dir);
    HualexJointControllerConfig c = s.hualex;
    c.mode = s.mode;
    return std::make_unique<HualexJointController>(assets, c);
  }
  throw std::invalid_argument("unknown plant '" + s.plant + "' (expected 1dof or hualex)");
}

}  // namespace exo::controller
