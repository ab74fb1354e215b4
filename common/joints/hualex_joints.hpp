#pragma once
// HUALEX's four active joints in the order of every message (idl/common.idl: 0 left hip, 1 left
// knee, 2 right hip, 3 right knee) and which kind each one is. The control laws, the learner's
// joint identity (learning/presets.hpp) and the simulator's reports all take the order from here.
namespace exo::joints {

inline constexpr int kHualexJointCount = 4;
enum HualexJoint : int { kLeftHip = 0, kLeftKnee = 1, kRightHip = 2, kRightKnee = 3 };
// Joint index of a leg's hip (leg 0 left, 1 right); the knee is the next one.
inline constexpr int hualex_hip_index(int leg) { return 2 * leg; }
inline constexpr int hualex_knee_index(int leg) { return 2 * leg + 1; }

enum class JointKind { kHip, kKnee };
// The kind of joint `joint` (0..3).
inline constexpr JointKind hualex_joint_kind(int joint) {
  return joint == hualex_hip_index(joint / 2) ? JointKind::kHip : JointKind::kKnee;
}
static_assert(hualex_joint_kind(kLeftHip) == JointKind::kHip &&
              hualex_joint_kind(kRightHip) == JointKind::kHip &&
              hualex_joint_kind(kLeftKnee) == JointKind::kKnee &&
              hualex_joint_kind(kRightKnee) == JointKind::kKnee);

// "left_hip", "left_knee", "right_hip", "right_knee"; "?" for any other index.
const char* hualex_joint_name(int joint);

}  // namespace exo::joints
