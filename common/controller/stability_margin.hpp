#pragma once
// The online stability check of the seed's Appendix A: the small-gain margin
//     m = min over w of  |1 + S(jw) H(jw)| - |G(jw) C(jw)|
// per joint, evaluated at every RL step for the gains the agent chose. What is computed, exactly:
//   S = G = 1 / L^(jw), L^(s) = J^ s^2 + B^ s + K^: the joint's identified, linearised, decoupled
//       model (inertia, damping, gravity stiffness: StabilityJointModel; the sensitivity of the
//       bare exo, th = S tau, and the plant seen by the actuator are the same transfer function);
//   H = (k_p + P) + (k_d + D) jw: the pilot's cuff (nominal k_p, k_d) plus the auxiliary PD, the
//       two impedances that load the joint;
//   C = (1 - 1/alpha) L^(jw): SAC's positive feedback of the identified load
//       (sensitivity_amplification_controller.hpp), so |G C| = 1 - 1/alpha;
//   w on 48 log-spaced points from 0.5 to 500 rad/s (gait, the cuff modes at 20-40 rad/s, up to a
//       sixth of the 1 kHz sample rate).
// With m > 0 the SAC loop's gain stays below the return difference of the loaded joint at every
// frequency, so the loop cannot encircle -1 whatever the phase of C: this covers any pure delay
// in C (the estimator's acceleration lag, |e^{-jw tau}| = 1). Why it is a proxy and not the
// seed's margin: the identified model instead of the true one (10-20 % model error is not in it),
// linearised about a fixed operating point (K^ = m g l; HUALEX: the swing inertias, no coupling
// between hip and knee, no phase switching), a nominal pilot impedance, a finite grid, and a
// sufficient condition (m < 0 does not prove instability). On the 1-DOF rig it is >= 0 up to
// alpha 10 with the default PD and 120 N m/rad cuff, the learner's box. On HUALEX the stiff cuffs
// (900 / 600 N m/rad, 20 / 10 N m s/rad) make it negative for every alpha >= 2, the defaults
// included: there the check reports (StabilityCheck::kReport, controller_core.hpp) and does not
// fall back; a fallback to gains that fail it too would protect nothing.
#include <array>

#include "control/multi_controller_gains.hpp"

namespace exo::controller {

struct StabilityJointModel {
  double inertia_kg_m2 = 0.30;   // J^
  double damping_nms_per_rad = 4.0;  // B^
  double stiffness_nm_per_rad = 9.81;  // K^ (gravity: m^ g l^)
  double pilot_stiffness_nm_per_rad = 120.0;  // nominal cuff k_p
  double pilot_damping_nms_per_rad = 3.0;     // nominal cuff k_d
};

// The joint models the check uses per plant. 1dof: the identified rig (OneDofIdentifiedModel)
// with its 120 N m/rad, 3 N m s/rad cuff. hualex (left hip, knee, right hip, knee): the swing
// inertias about hip (thigh + shank + foot, 2.4 kg m^2) and knee (shank + foot, 0.5 kg m^2), no
// gravity stiffness (it changes sign over the stride), 1 N m s/rad joint damping, the plant's
// nominal cuffs (hip 900 / 20, knee 600 / 10). Throws std::invalid_argument for another plant.
std::array<StabilityJointModel, 4> stability_models_for(const char* plant);

// min over the grid of |1 + S H| - |G C| (above). NaN for gains with alpha < 1 or a model with
// inertia <= 0.
double small_gain_margin(const StabilityJointModel& model, const control::MultiControllerGains& gains);

}  // namespace exo::controller
