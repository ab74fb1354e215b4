#include "joints/hualex_joints.hpp"

namespace exo::joints {

const char* hualex_joint_name(int joint) {
  switch (joint) {
    case kLeftHip:
      return "left_hip";
    case kLeftKnee:
      return "left_knee";
    case kRightHip:
      return "right_hip";
    case kRightKnee:
      return "right_knee";
    default:
      return "?";
  }
}

}  // namespace exo::joints
