#pragma once
// Sensitivity amplification control (SAC, BLEEX; seed eq. 4). In this project SAC always means
// sensitivity amplification control, the model-based exoskeleton law; it is NOT Soft Actor-Critic
// (the learner is DDPG-style: learning/ddpg_agent.hpp).
//
// Sign convention, derived. The exo obeys  L(th) := J th'' + B th' + m g l sin th = tau_e + tau_h
// (actuator plus pilot). SAC feeds the *identified* load back positively:
//     tau_e = (1 - 1/alpha) L^(th),
// so with a perfect model (L^ = L) the pilot supplies tau_h = L - tau_e = L / alpha: the pilot
// carries 1/alpha of the load. In BLEEX's transfer-function terms, with sensitivity S = th/tau_h
// of the bare exo and C = (1 - 1/alpha) S^-1 the feedback gain, th = S tau_h + S C th gives
//     th / tau_h = S / (1 - S C) = alpha S,
// i.e. the S/(1 - GC) (positive-feedback) form with G = S. Model error (true J, B, m larger than
// identified) leaves the pilot carrying the unmodelled part of the load in full; that residue is
// what the auxiliary PD controller and the learned coefficients compensate.
#include "control/multi_controller_gains.hpp"

namespace exo::control {

// The identified ("hat") model of the 1-DOF rig.
struct OneDofIdentifiedModel {
  double inertia_kg_m2 = 0.30;
  double damping_nms_per_rad = 4.0;
  double mass_kg = 4.0;
  double com_distance_m = 0.25;
  double gravity_m_s2 = 9.81;
};

struct JointKinematics {
  double position = 0.0;      // rad
  double velocity = 0.0;      // rad/s
  double acceleration = 0.0;  // rad/s^2
};

// L^ = J^ th'' + B^ th' + m^ g l^ sin th.
double identified_load_torque(const OneDofIdentifiedModel& model, const JointKinematics& state);

// tau_e = (1 - 1/alpha) L^.
double sensitivity_amplification_torque(const OneDofIdentifiedModel& model,
                                        const JointKinematics& state, double alpha);

}  // namespace exo::control
