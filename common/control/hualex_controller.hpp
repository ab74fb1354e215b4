#pragma once
// The HUALEX multi-controller core: SAC + auxiliary PD on the four active joints
// (0 left hip, 1 left knee, 2 right hip, 3 right knee), each leg's identified model switched with
// its gait phase (swing: 2-link chain based at the hip; stance: 3-link chain based at the ankle;
// common/hualex/leg_dynamics.hpp). Pure core: no clocks, no I/O, allocation-free step().
//
// SAC, joint-wise. The 1-DOF derivation (sensitivity_amplification_controller.hpp) carries over
// per joint: the leg obeys L(q, q', q'') = tau_e + tau_h with L = M q'' + C q' + G, and
//     tau_e,j = (1 - 1/alpha_j) L^_j(q, q', q'')
// with L^ from the identified model, so with a perfect model the pilot supplies L_j / alpha_j at
// joint j. alpha_j = 1 is no amplification, alpha < 1 would oppose the pilot (rejected as invalid).
//
// The unmeasured ankle in stance. HUALEX's ankle is passive and carries no encoder. The stance
// chain is closed with the pilot-independent kinematic constraint that the backpack (strapped to
// the pilot's trunk) keeps its pitch, trunk_forward_lean_rad, while the foot is flat on the ground
// at ground_slope_rad. With the HUALEX axes (stance absolute angles: shank = slope - ankle, thigh =
// shank + knee, upper body = thigh - hip; leg_dynamics.hpp) "upper body pitch = -lean" gives
//     ankle = slope + lean + knee - hip,     ankle' = knee' - hip',   ankle'' = knee'' - hip''
// (computed generally from the chain's angle map). So the ankle follows from the estimated hip and
// knee state, the terrain and the phase alone: the distributed controller can do the same.
// The backpack is strapped to the pilot's trunk, which holds that pitch, so the stance leg moves
// on the constrained 2-DOF chain q3 = A z + b, z = (knee, hip), and its load is the projection
//     L^_stance(z, z', z'') = A^T (M^ A z'' + C^ A z' + G^)
// (Lagrange's equations with the constraint: the straps' pitch moment does no work on motions
// that keep the pitch; A's knee and hip rows are the identity, so the generalized forces are the
// knee and hip torques; the ankle row enters through A's ankle row). The same holds in the plant
// (sim/hualex_plant.hpp). An earlier version took only the knee and hip rows with the ankle's
// acceleration set to zero: then a knee acceleration rotated the whole backpack about the knee
// (~7 kg m^2), the model torque reached 400-700 N m on the pilot's own gait and saturated the
// actuators; feeding back the ankle's acceleration through the rows alone gave the knee row a
// negative effective inertia (M_kk + M_ka < 0), unstable under SAC's positive feedback. With the
// projection the effective inertia A^T M A is symmetric positive definite, so SAC's net inertia
// A^T (M - (1 - 1/alpha) M^) A stays positive for a model that overestimates nothing.
//
// Load sharing with the trunk: the straps carry the backpack's inertial forces (the trunk moves
// the backpack with it) and the exo's stance leg(s) its weight. So M^ and C^ are those of the
// leg's own links and G^ adds the backpack's share of the weight. The dynamics are linear in the
// backpack's mass and inertia, so the leg's own inverse dynamics are 2 x (half backpack) -
// (whole backpack), from the two stance models (a chain with nothing above the hip cannot be
// built on its own).
//
// Load sharing in stance: a stance leg carries the backpack's weight in proportion to its foot's
// share of the plantar load, w_l / (w_left + w_right) with w the classifier's normalised foot
// loads (gait_phase_classifier.hpp), continuously through double support (the trailing foot
// unloads as the leading one loads); alone in stance, or without usable loads, the whole backpack
// in single support and half of it in double support. G is linear in the backpack's mass:
//     G(share) = (2 G_half - G_whole) + 2 share (G_whole - G_half)
// from the two prebuilt stance models (whole and half backpack).
//
// The stance weight from the load. The classifier's phase is debounced (a load must persist 30 ms
// before it counts as stance) and so lags the foot by 10-30 ms; in that window the plant is
// already (or still) a stance chain and the swing model's torque, with the stance accelerations,
// saturated the hip at heel strike and the knee at toe-off (measured: most of HUALEX's saturated
// joint-steps). With the feet's normalised loads known, each leg's weight is its own load, w =
// min(1, load / full_stance_load_fraction): the model follows the foot as it loads and unloads,
// a 20 ms knock on a swinging foot moves it only as far as the knock loads the foot, and the
// actuator's rate limit (hualex/hydraulic_actuator.hpp) bounds the torque's change either way.
//
// Bumpless switching. At a phase change the model torque would jump (the stance chain carries the
// backpack, the swing chain only the leg). Each leg keeps a blend weight w in [0, 1] (0 swing
// model, 1 stance model) that moves towards the current phase at 1 / phase_blend_s per second, and
// the model torque is (1 - w) L^_swing + w L^_stance. The worst torque step per control period
// is therefore |L^_stance - L^_swing| x (1 - 1/alpha) x dt / phase_blend_s plus what the smooth
// state change contributes; test/hualex_sim checks a stated bound. A phase that is `unknown`
// (the classifier has not adapted yet) counts as swing.
#include <array>
#include <cstdint>

#include "control/auxiliary_pd_controller.hpp"
#include "control/multi_controller.hpp"
#include "control/multi_controller_gains.hpp"
#include "control/sensitivity_amplification_controller.hpp"
#include "gait/gait_phase_classifier.hpp"
#include "hualex/exo_model.hpp"
#include "hualex/hydraulic_actuator.hpp"
#include "hualex/leg_dynamics.hpp"
#include "joints/hualex_joints.hpp"

namespace exo::control {

// The joint order of every message (joints/hualex_joints.hpp holds its one definition).
using joints::HualexJoint;
using joints::hualex_hip_index;
using joints::hualex_joint_name;
using joints::hualex_knee_index;
using joints::kHualexJointCount;
using joints::kLeftHip;
using joints::kLeftKnee;
using joints::kRightHip;
using joints::kRightKnee;

struct HualexControllerConfig {
  ControllerMode mode = ControllerMode::kMulti;
  // The identified model (already scaled to the pilot with hualex::scale_to_pilot).
  hualex::ExoModel identified;
  double ground_slope_rad = 0.0;         // the terrain the foot stands on (stairs: 0, step tread)
  double trunk_forward_lean_rad = 0.0;   // backpack pitch held by the pilot
  double phase_blend_s = 0.05;           // model cross-fade after a phase change (0: switch hard)
  // With the feet's loads known (inputs.load_fraction), the stance model's weight follows the
  // leg's own load instead of the classifier's debounced phase: w = min(1, load / this), so the
  // model changes when the foot lands and lifts off, not 10-30 ms later (header comment).
  bool stance_weight_from_load = true;
  double full_stance_load_fraction = 0.1;
  // Used for a joint whose gains are invalid (NaN, alpha < 1, negative P/D): no amplification,
  // a soft PD.
  MultiControllerGains safe_gains{1.0, 20.0, 1.0};
  // The joints' hydraulic actuators (hualex/hydraulic_actuator.hpp): the torque each can give at
  // its current angle (the cylinder's force x its moment arm) and how fast that torque can change
  // (valve flow against the oil's compressibility). The law's output is limited to both, so what
  // it reports as its torque is what the actuator can deliver.
  std::array<hualex::HydraulicJointActuator, kHualexJointCount> actuators =
      hualex::hualex_hydraulic_actuators();
  bool actuator_rate_limit = true;
  // Non-zero entries replace the actuator's torque range by a flat +-limit (tests, comparisons).
  std::array<double, kHualexJointCount> torque_limit_nm{};
};

struct HualexControllerInputs {
  std::array<JointKinematics, kHualexJointCount> joints{};  // estimated (q, q', q'')
  std::array<DesiredMotion, kHualexJointCount> desired{};   // DMP-predicted pilot motion
  std::array<MultiControllerGains, kHualexJointCount> gains{};
  std::array<gait::LegPhase, 2> phase{gait::LegPhase::unknown, gait::LegPhase::unknown};  // L, R
  // The classifier's normalised foot loads (L, R); negative: unknown (the phase rule then).
  std::array<double, 2> load_fraction{-1.0, -1.0};
};

struct HualexControllerOutputs {
  std::array<double, kHualexJointCount> torque_nm{};      // limited: what the actuators get
  std::array<double, kHualexJointCount> sac_torque_nm{};  // before limiting (sac + pd: demanded)
  std::array<double, kHualexJointCount> pd_torque_nm{};
  std::array<double, kHualexJointCount> model_torque_nm{};  // blended L^ (identified load)
  std::array<bool, kHualexJointCount> saturated{};
  std::array<bool, kHualexJointCount> used_safe_gains{};
  std::array<bool, 2> leg_state_invalid{};    // non-finite state: that leg commanded zero
  std::array<double, 2> stance_weight{};      // blend weight w per leg
  std::array<double, 2> ankle_estimate_rad{};  // the constraint's ankle angle (stance model)
};

struct HualexControllerCounters {
  std::uint64_t saturations = 0;          // joint-steps limited (torque range or rate)
  std::uint64_t rate_limited = 0;         // of them, joint-steps the torque rate limited
  std::uint64_t invalid_gain_steps = 0;   // joint-steps on safe gains
  std::uint64_t invalid_state_steps = 0;  // leg-steps commanded zero for a non-finite state
  std::uint64_t invalid_desired_steps = 0;  // joint-steps with non-finite desired motion (no PD)
  std::uint64_t phase_changes = 0;
};

class HualexController {
 public:
  // Throws std::invalid_argument for invalid safe gains, a negative blend time or a torque limit
  // that is not finite and > 0.
  explicit HualexController(const HualexControllerConfig& config);

  // One control period. time_s must increase (the blend advances by the time since the previous
  // call; the first call starts every leg fully on its current phase's model).
  HualexControllerOutputs step(const HualexControllerInputs& inputs, double time_s);

  // The identified load L^ of one leg under one model at the given hip/knee kinematics, as
  // (hip, knee) torques; `double_support` selects the half-backpack stance model, `backpack_share`
  // carries that share of the backpack's weight (header comment). Allocation-free.
  void swing_load(int leg, const JointKinematics& hip, const JointKinematics& knee,
                  double& hip_nm, double& knee_nm);
  void stance_load(int leg, bool double_support, const JointKinematics& hip,
                   const JointKinematics& knee, double& hip_nm, double& knee_nm) {
    stance_load_shared(leg, double_support ? 0.5 : 1.0, hip, knee, hip_nm, knee_nm);
  }
  void stance_load_shared(int leg, double backpack_share, const JointKinematics& hip,
                          const JointKinematics& knee, double& hip_nm, double& knee_nm);
  // The backpack share of each leg for these phases and loads (0 for a leg not in stance).
  static std::array<double, 2> backpack_shares(const std::array<gait::LegPhase, 2>& phase,
                                               const std::array<double, 2>& load_fraction);
  // The constraint's ankle angle for a leg's hip and knee angles (see the header comment).
  double stance_ankle_rad(int leg, double hip_rad, double knee_rad) const;

  void reset();  // back to the state after construction (blends restart, counters kept)

  const HualexControllerConfig& config() const { return config_; }
  const HualexControllerCounters& counters() const { return counters_; }

 private:
  struct LegModels {
    hualex::SwingLegModel swing;
    hualex::StanceLegModel stance_single;  // whole backpack
    hualex::StanceLegModel stance_double;  // half of it
  };
  static LegModels make_leg_models(const HualexControllerConfig& config, hualex::Side side);

  HualexControllerConfig config_;
  std::array<LegModels, 2> models_;
  // Constraint map of each leg's stance chain: q3 = A z + b with z = (knee, hip).
  std::array<Eigen::Matrix<double, 3, 2>, 2> stance_map_;
  std::array<Eigen::Vector3d, 2> stance_offset_;
  hualex::SwingLegWorkspace swing_ws_;
  hualex::StanceLegWorkspace stance_ws_;
  hualex::StanceLegWorkspace stance_double_ws_;
  std::array<double, 2> weight_{};
  std::array<bool, 2> previous_stance_{};
  std::array<double, kHualexJointCount> previous_torque_{};  // the actuator's, for its rate
  bool started_ = false;
  double last_time_s_ = 0.0;
  HualexControllerCounters counters_;
};

}  // namespace exo::control
