#pragma once
// HUALEX's joint actuators: a double-acting linear hydraulic cylinder per hip and knee, pinned
// across the joint (BLEEX's architecture: 7 DOF per leg, 4 of them powered by linear hydraulic
// actuators; Zoss, Kazerooni, Chu 2006, IEEE/ASME Trans. Mechatronics 11(2) 128-138). What the
// controller may ask of a joint follows from the cylinder, not from a flat number.
//
// Geometry (a triangle): the cylinder's two pins sit at distances a and b from the joint axis on
// the two links; the angle between the two pin rays is phi(q) = phi_at_zero + direction x q. Then
//     L(q) = sqrt(a^2 + b^2 - 2 a b cos phi),   dL/dphi = a b sin phi / L = r(phi)  (moment arm),
// and by virtual work (F dL = tau dq) a cylinder force F (positive: extending) gives the joint
//     tau = direction x r(phi) x F.
// Force: extending, the supply pressure acts on the bore and the return pressure on the annulus,
//     F_ext = p_s A - p_r (A - A_rod);   retracting F_ret = p_s (A - A_rod) - p_r A,
// so the joint's torque range at q is [-F_ret r, F_ext r] (direction +1; swapped for -1).
//
// Torque rate: at full valve opening the valve's rated flow Q goes into one chamber and out of the
// other; the oil's compressibility (effective bulk modulus beta; chamber volumes V = area x
// stroke / 2 + the line's volume, the piston at mid stroke) gives the chambers' pressure rates
// +-beta Q / V with the piston held (the oil's stiffness, not the piston's speed, sets how fast
// the force can change), so
//     dF/dt <= beta Q (A / V_bore + (A - A_rod) / V_annulus),   dtau/dt <= r(q) x that.
// The servo valve's own bandwidth (a second-order spool, natural frequency ~100 Hz) limits the
// rate further only for force steps larger than dF/dt / omega_v; with the values below that is
// several kN, beyond the cylinder's force, so the compressibility bound is the one that binds.
//
// Values (hualex_hydraulic_actuators()): the knee's pin distances (0.065 m on the thigh, 0.322 m
// on the shank), the 0.16 m stroke and the 700 MPa bulk modulus are those documented for a
// hydraulic lower-limb exoskeleton's knee cylinder (Table 3 of "A Lower Extremity Exoskeleton:
// Human-Machine Coupled Modeling, Robust Control Design, Simulation, and Overload-Carrying
// Experiment", Mathematical Problems in Engineering 2015, article 905761). Assumed (no documented
// value found): the hip uses the same cylinder and pin distances, pinned on the backpack frame and
// the thigh; bore 20 mm, rod 10 mm; supply pressure 12 MPa, return 0.1 MPa; rated valve flow
// 4 L/min; 10 cm^3 of line volume per chamber; phi_at_zero and direction chosen so that the moment
// arm is largest in the joint's walking range and never passes through zero (toggle) inside the
// URDF's range. The numbers these give are in the README ("HUALEX").
#include <array>

#include "hualex/exo_model.hpp"

namespace exo::hualex {

struct HydraulicCylinder {
  double bore_diameter_m = 0.020;
  double rod_diameter_m = 0.010;
  double stroke_m = 0.16;
  double supply_pressure_pa = 12.0e6;
  double return_pressure_pa = 0.1e6;
  double bulk_modulus_pa = 700.0e6;            // effective, with hoses and entrained air
  double valve_rated_flow_m3_s = 4.0e-3 / 60;  // 4 L/min
  double line_volume_m3 = 10.0e-6;             // per chamber
};

struct HydraulicJointActuator {
  HydraulicCylinder cylinder;
  double pin_distance_a_m = 0.065;  // short side (thigh for the knee, backpack frame for the hip)
  double pin_distance_b_m = 0.322;  // long side
  double phi_at_zero_rad = 2.3;     // angle between the pin rays at joint angle 0 (knee)
  double direction = -1.0;          // dphi/dq: +1 or -1
};

struct TorqueRange {
  double min_nm = 0.0;  // most negative torque the actuator can give
  double max_nm = 0.0;
};

// Throws std::invalid_argument for non-positive sizes, rod >= bore, p_s <= p_r, or a direction
// other than +-1.
void validate(const HydraulicJointActuator& actuator);

double moment_arm_m(const HydraulicJointActuator& actuator, double joint_angle_rad);
// The torque range at a joint angle (allocation-free, no throw).
TorqueRange torque_range(const HydraulicJointActuator& actuator, double joint_angle_rad);
// The fastest the torque can change at a joint angle, N m/s.
double torque_rate_limit_nm_per_s(const HydraulicJointActuator& actuator, double joint_angle_rad);

// Over a joint range [lo, hi] (sampled every ~0.5 degrees): the largest |torque| the actuator can
// reach, and the smallest torque rate it always manages.
double peak_torque_nm(const HydraulicJointActuator& actuator, double lo_rad, double hi_rad);
double minimum_torque_rate_nm_per_s(const HydraulicJointActuator& actuator, double lo_rad,
                                    double hi_rad);
double peak_torque_rate_nm_per_s(const HydraulicJointActuator& actuator, double lo_rad,
                                 double hi_rad);

// HUALEX's four actuators (0 left hip, 1 left knee, 2 right hip, 3 right knee), values above.
std::array<HydraulicJointActuator, 4> hualex_hydraulic_actuators();

// Per joint (0 left hip, 1 left knee, 2 right hip, 3 right knee): the largest |torque| its
// actuator can reach anywhere in the model's joint range (peak_torque_nm over the URDF's limits).
// The torque limits of exo-controller's safety supervisor (controller::hualex_safety_limits) and
// of exo-gateway's command check on HUALEX.
std::array<double, 4> joint_peak_torques_nm(
    const ExoModel& model,
    const std::array<HydraulicJointActuator, 4>& actuators = hualex_hydraulic_actuators());

}  // namespace exo::hualex
