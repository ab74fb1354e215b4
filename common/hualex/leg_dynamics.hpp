#pragma once
// Phase-switched leg models of HUALEX (seed eq. C1, Fig. C2), built from the URDF parameters:
//   swing  : 2-link chain based at the hip (the backpack is the fixed base),
//            q = (hip, knee), links thigh and shank+foot (the foot lumped into the shank with
//            the passive ankle at zero);
//   stance : 3-link chain based at the ankle (the foot flat on the ground is the base),
//            q = (ankle, knee, hip), links shank, thigh and upper body (backpack share plus an
//            optional pilot torso load).
// Both use the joint angles of the URDF directly (hip and knee flexion positive, ankle
// dorsiflexion positive). With the HUALEX axes (planar_direction hip +1, knee -1, ankle +1) the
// absolute sagittal angles (planar_chain.hpp: positive swings a link's downward axis forward) are
//   swing:  thigh = -lean + hip,           shank = thigh - knee;
//   stance: shank = slope - ankle,         thigh = shank + knee,    upper body = thigh - hip,
// i.e. the stance chain walks the same joints from the other end, so each relative angle enters
// with the opposite sign (the loader's planar_direction handles other axis senses).
//
// Generalized forces. Because the coordinates of both chains are the relative joint angles
// themselves, a joint torque tau_j (acting on the joint's child link, reaction on its parent,
// positive in the joint's positive sense) does virtual work tau_j dq_j whichever link is the
// base. So the generalized force is the joint torque, coordinate by coordinate:
//   swing  Q = (tau_hip, tau_knee);   stance Q = (tau_ankle = 0, tau_knee, tau_hip)
// (the ankle is passive; the ground reaction acts at the base and does no work). Hip torque in
// stance drives the upper body relative to the thigh; its reaction drives the leg.

#include <Eigen/Core>

#include "hualex/exo_model.hpp"
#include "hualex/pilot.hpp"
#include "hualex/planar_chain.hpp"

namespace exo::hualex {

inline constexpr double kStandardGravity_m_s2 = 9.81;

using SwingLegModel = PlanarChainModel<2>;
using SwingLegWorkspace = PlanarChainWorkspace<2>;
using SwingLegState = PlanarChainState<2>;
using StanceLegModel = PlanarChainModel<3>;
using StanceLegWorkspace = PlanarChainWorkspace<3>;
using StanceLegState = PlanarChainState<3>;

// Coordinate indices.
inline constexpr int kSwingHip = 0;
inline constexpr int kSwingKnee = 1;
inline constexpr int kStanceAnkle = 0;
inline constexpr int kStanceKnee = 1;
inline constexpr int kStanceHip = 2;

// What the stance leg carries above the hip.
struct StanceLoad {
  // Fraction of the backpack on this leg: 1 in single support, e.g. 0.5 in double support.
  double backpack_share = 1.0;
  // Extra point mass for the part of the pilot's upper body the exo supports (0: none).
  double pilot_torso_mass_kg = 0.0;
  // Its position relative to the hip axis, (x, z) in backpack axes (m).
  Eigen::Vector2d pilot_torso_com_from_hip_m = Eigen::Vector2d::Zero();
};

// Half of the pilot's head-arms-trunk mass (Winter) at its COM straight above the hip.
StanceLoad half_pilot_torso_load(const PilotAnthropometrics& pilot, double backpack_share = 1.0);

// trunk_forward_lean_rad tilts the (fixed) backpack forward; 0 = upright.
SwingLegModel make_swing_leg_model(const LegModel& leg, double trunk_forward_lean_rad = 0.0,
                                   double gravity_m_s2 = kStandardGravity_m_s2);

// ground_slope_rad: the foot's pitch on the ground, positive uphill (toes higher than heel).
// Throws std::invalid_argument for a backpack share outside [0, 1] or a negative torso mass.
StanceLegModel make_stance_leg_model(const ExoModel& exo, Side side, const StanceLoad& load = {},
                                     double ground_slope_rad = 0.0,
                                     double gravity_m_s2 = kStandardGravity_m_s2);

// The stance chain closed by the backpack's pitch. HUALEX's ankle is passive and carries no
// encoder; the backpack, strapped to the pilot's trunk, holds its pitch (-trunk_forward_lean_rad)
// while the foot is flat on the ground. With the chain's absolute angles
//   phi_upper = phi_0 + s0 q_ankle + s1 q_knee + s2 q_hip = -lean
// solved for the ankle, the stance coordinates follow from z = (knee, hip):
//   q3 = (ankle, knee, hip) = map z + offset,  q3' = map z',  q3'' = map z''.
// One function for the controller's identified model and the simulated plant, so both close the
// chain the same way (on HUALEX's axes: ankle = slope + lean + knee - hip).
struct StanceConstraint {
  Eigen::Matrix<double, 3, 2> map = Eigen::Matrix<double, 3, 2>::Zero();
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
};
// Throws std::invalid_argument when the ankle does not enter the upper body's angle (s0 = 0).
StanceConstraint stance_constraint(const StanceLegModel& model, double trunk_forward_lean_rad);

// M, C, G of the swing chain at q = (hip, knee) into ws (see compute_dynamics).
inline void compute_swing_dynamics(const SwingLegModel& model, SwingLegWorkspace& ws,
                                   const Eigen::Vector2d& q, const Eigen::Vector2d& qd) {
  compute_dynamics(model, ws, q, qd);
}

// M, C, G of the stance chain at q = (ankle, knee, hip) into ws.
inline void compute_stance_dynamics(const StanceLegModel& model, StanceLegWorkspace& ws,
                                    const Eigen::Vector3d& q, const Eigen::Vector3d& qd) {
  compute_dynamics(model, ws, q, qd);
}

// The mappings documented above.
inline Eigen::Vector2d swing_coordinates(double hip, double knee) { return {hip, knee}; }
inline Eigen::Vector3d stance_coordinates(double ankle, double knee, double hip) {
  return {ankle, knee, hip};
}
inline Eigen::Vector3d stance_generalized_force(double hip_torque_nm, double knee_torque_nm) {
  return {0.0, knee_torque_nm, hip_torque_nm};
}
// (hip, knee) torques of a stance-chain generalized force (the ankle entry is dropped).
inline Eigen::Vector2d hip_knee_torque_from_stance(const Eigen::Vector3d& generalized_force) {
  return {generalized_force(kStanceHip), generalized_force(kStanceKnee)};
}

}  // namespace exo::hualex
