#pragma once
// The control law the controller core runs at 1 kHz, per plant: the 1-DOF rig's multi-controller
// (rig_joint_controller.hpp), or HUALEX's phase-switched one (hualex_joint_controller.hpp).
// Pure: no clocks (time is given), no allocation.
#include <array>
#include <cstdint>

#include "control/multi_controller.hpp"

namespace exo::controller {

constexpr int kMaxJoints = 4;

struct JointStateInput {
  uint64_t sample_index = 0;  // node sample periods since the nodes became active
  int joint_count = 1;
  std::array<control::JointKinematics, kMaxJoints> joints{};
};

enum class LegPhaseInput : uint8_t { kUnknown, kStance, kSwing };

struct GaitInput {
  bool valid = false;
  std::array<LegPhaseInput, 2> phase{};        // left, right
  std::array<double, 2> progress{};            // gait-cycle progress [0, 1)
  std::array<bool, 2> progress_valid{};        // false until a stride period is known
  std::array<double, 2> cycle_frequency_hz{};  // 0: unknown
  // The classifier's normalised foot loads (0..~1; negative: not known): HUALEX's stance model
  // shares the backpack's weight by them (control/hualex_controller.hpp).
  std::array<double, 2> load_fraction{-1.0, -1.0};
};

struct ControlTorques {
  std::array<double, kMaxJoints> torque{};                   // limited, what is sent
  std::array<double, kMaxJoints> sac{};                      // tau_e
  std::array<double, kMaxJoints> pd{};                       // tau_c
  std::array<control::DesiredMotion, kMaxJoints> desired{};  // the prediction the PD tracks
  std::array<double, 2> stance_weight{};  // HUALEX: the stance model's blend weight per leg
  bool state_invalid = false;
};

class JointSpaceController {
 public:
  virtual ~JointSpaceController() = default;
  virtual int joint_count() const = 0;
  virtual void compute(const JointStateInput& state, const GaitInput& gait, double time_s,
                       const std::array<control::MultiControllerGains, kMaxJoints>& gains,
                       ControlTorques& out) = 0;
};

}  // namespace exo::controller
