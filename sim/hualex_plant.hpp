#pragma once
// The simulated HUALEX exoskeleton with its pilot: both legs' hip and knee joints, coupled to the
// pilot's joints by the cuffs, sensed like the real nodes sense them.
//
// Dynamics. The true plant is the identified model with every link mass and inertia scaled by
// (1 + model_error) (hualex::with_inertial_error). Each leg uses the chain of its TRUE phase (the
// data's stance flags): in swing the 2-link chain based at the hip (the backpack treated as an
// inertial base), in stance the 3-link chain based at the ankle: the passive ankle follows the
// and the backpack is strapped to the pilot's trunk, which holds its pitch (upright, or at the
// trunk's forward lean): that closes the chain, ankle = slope + lean + knee - hip with the EXO's
// own knee and hip (the relation of control/hualex_controller.hpp), and the leg moves on the
// constrained 2-DOF chain (A^T M A) z'' = A^T (Q - C q3' - G), z = (knee, hip). Load sharing:
// the trunk straps also carry the backpack's inertial forces (the pilot's trunk moves the
// backpack with it: they share their acceleration), while the backpack's WEIGHT rests on the
// stance leg(s) in proportion to their feet's loads (the loading weights the plantar cells sense,
// below): the whole backpack in single support, shifting continuously from the trailing to the
// leading leg over double support. So M
// and C are those of the leg's own links and G adds the backpack's share. (M, C, G are linear
// in the backpack's mass and inertia, so the leg's own M = 2 M(half) - M(whole), likewise C: a
// chain with nothing above the hip cannot be built on its own, its hip row would be singular.)
// (With the backpack's inertia on the leg, 15 kg about 0.9 m above the ankle made the stance hip's
// inertia ~13 kg m^2, the estimated accelerations x 13 kg m^2 saturated the 100 N m actuators and
// the hip cuff saw 45 N m RMS with SAC; with the pilot driving the ankle and the backpack free to
// pitch, the stance knee moved the whole backpack about the knee, 6.9 kg m^2.) The ankle row (the
// moment of everything above the passive ankle) and the backpack's pitch moment are carried by the
// straps and the foot plate: they are not joint-cuff torques and are not scored. Both chains use
// the joint angles (hip, knee) as state, so the state is continuous across phase changes; only the
// model changes. Each control period is one RK4 step with the actuator torque held and the pilot
// evaluated at the RK4 stages.
//
// Cuffs: joint-space spring-dampers, tau_h = k_p (q_h - q) + k_d (q_h' - q') per joint. The
// 1-DOF rig's 120 N m/rad, 3 N m s/rad sit on a 0.3 kg m^2 link (cuff mode ~20 rad/s); the HUALEX
// hip in swing moves about 2.4 kg m^2 (thigh plus shank and foot), the stance knee several kg m^2
// (thigh and backpack swing about it), so 120 N m/rad would put the cuff mode at the gait
// frequency. Defaults: hip 900 N m/rad, 20 N m s/rad; knee 600 N m/rad, 10 N m s/rad (two
// strapped cuffs of ~10 kN/m at ~0.2 m from the joint give ~400 N m/rad each). With 250 N m/rad
// at the knee the passive stance knee resonated (RMS tau_h 44 N m).
//
// Sensors. Absolute encoders on the four joints (19 bits unless encoder_bits says otherwise).
// Plantar heel and toe cells per foot: the body weight (pilot + exo) is shared between the stance
// feet by a loading weight that rises in the first 4 % of stance and falls over the last
// double-support share of it; the centre of pressure moves from heel to toe (heel share 1 -
// smoothstep over 20-70 % of stance); raw counts = offset + gain x force + Gaussian noise, rounded
// and limited to 0..4095. Backpack IMU (x forward, z up, specific force and pitch rate): the pelvis
// follows the inverted-pendulum arc of each step (Zijlstra & Hof 2003): vertical excursion h_pp = L
// - sqrt(L^2 - (s / 2)^2) for step length s and leg length L, peak at mid stance, and the forward
// speed trades kinetic for potential energy (v = v_mean - (g h / v_mean) cos(2 pi step_phase)), so
// walking speed can be estimated from the IMU alone by the same pendulum model; plus a small pitch
// oscillation and sensor noise.
#include <array>
#include <cstdint>

#include "estimation/absolute_encoder.hpp"
#include "gait/gait_data.hpp"
#include "hualex/exo_model.hpp"
#include "hualex/leg_dynamics.hpp"
#include "hualex/pilot.hpp"
#include "hualex_pilot.hpp"
#include "learning/random.hpp"
#include "nodes/node_plant.hpp"

namespace exo::sim {

struct HualexPlantConfig {
  HualexPilotConfig pilot_motion;
  double model_error = 0.1;  // true masses/inertias = (1 + E) x identified
  // A load carried in the backpack, unknown to the controller's model: a point mass at the
  // backpack's centre of mass (added after the model error; it rests on the stance legs like the
  // backpack's own weight). exo-sim experiment adaptation's payload change is 10 kg.
  double payload_kg = 0.0;
  double trunk_forward_lean_rad = 0.0;
  std::array<double, 4> cuff_stiffness_nm_per_rad{900.0, 600.0, 900.0, 600.0};
  std::array<double, 4> cuff_damping_nms_per_rad{20.0, 10.0, 20.0, 10.0};
  // Plantar cells.
  double plantar_offset_counts = 150.0;
  double plantar_counts_per_newton = 3500.0 / 600.0;  // ~4000 counts at 0.9 x body weight of 70 kg
  double plantar_noise_counts = 12.0;
  // Joint encoders, bits per revolution (estimation/absolute_encoder.hpp): HUALEX's 19, what the
  // CAN feedback frames carry; others can be modelled (`exo-sim run --encoder-bits`, up to 19
  // with the CAN link).
  int encoder_bits = estimation::kHualexEncoderBits;
  // IMU.
  double imu_acceleration_noise_m_s2 = 0.05;
  double imu_rate_noise_rad_s = 0.005;
  double trunk_pitch_amplitude_rad = 0.02;
  std::uint64_t sensor_seed = 1;
  double max_duration_s = 600.0;  // the pilot's stride schedule is precomputed for this long
};

// Per-leg truth (leg 0 left, 1 right).
struct HualexLegTruth {
  HualexLegMotion pilot;
  double exo_hip_rad = 0.0, exo_knee_rad = 0.0;
  double exo_hip_rate_rad_s = 0.0, exo_knee_rate_rad_s = 0.0;
  double hip_interaction_nm = 0.0, knee_interaction_nm = 0.0;  // tau_h on the exo joint
};

class HualexPlant {
 public:
  // `identified` is the controller's model (URDF scaled to the pilot); the plant's truth is it with
  // the inertial error. Throws std::invalid_argument for a bad configuration.
  HualexPlant(const hualex::ExoModel& identified, const hualex::PilotAnthropometrics& pilot,
              const gait::NormativeGaitData& gait_data, const HualexPlantConfig& config);

  // One period with the actuator torques (joint order 0 LH, 1 LK, 2 RH, 3 RK) held.
  // Allocation-free. After divergence (non-finite or |q| > pi) the state is frozen.
  void step(const std::array<double, 4>& actuator_torque_nm, double dt_s);

  double time_s() const { return time_s_; }
  const NodeSensorReadings& sense() const { return readings_; }
  NodeTruth node_truth() const;
  const HualexLegTruth& truth(int leg) const { return truth_[static_cast<size_t>(leg)]; }
  bool diverged() const { return diverged_; }
  double walking_speed_m_s() const { return pilot_.walking_speed_m_s(time_s_); }
  const HualexPilot& pilot() const { return pilot_; }
  const hualex::ExoModel& true_model() const { return true_model_; }
  double body_weight_n() const { return body_weight_n_; }
  // Kinetic energy of a leg under the model of its current phase (for sanity checks).
  double leg_kinetic_energy_j(int leg);

 private:
  struct LegState {
    Eigen::Vector2d q = Eigen::Vector2d::Zero();   // (hip, knee)
    Eigen::Vector2d qd = Eigen::Vector2d::Zero();
  };
  struct LegModels {
    hualex::SwingLegModel swing;
    hualex::StanceLegModel stance_single;  // whole backpack
    hualex::StanceLegModel stance_double;  // half of it
  };
  static LegModels make_leg_models(const hualex::ExoModel& model, int leg,
                                   const HualexPlantConfig& config);
  Eigen::Vector2d acceleration(int leg, bool stance, double backpack_share, double time_s,
                               const Eigen::Vector2d& q, const Eigen::Vector2d& qd,
                               const Eigen::Vector2d& actuator);
  void update_truth_and_sensors();

  hualex::ExoModel true_model_;
  HualexPlantConfig config_;
  HualexPilot pilot_;
  std::array<LegModels, 2> models_;
  std::array<Eigen::Matrix<double, 3, 2>, 2> stance_map_;
  std::array<Eigen::Vector3d, 2> stance_offset_;
  hualex::SwingLegWorkspace swing_ws_;
  hualex::StanceLegWorkspace stance_ws_;
  hualex::StanceLegWorkspace stance_double_ws_;
  std::array<LegState, 2> state_;
  std::array<double, 2> backpack_share_{};  // of each stance leg, from the feet's loads
  std::array<HualexLegTruth, 2> truth_;
  NodeSensorReadings readings_;
  learning::DeterministicRng sensor_rng_;
  double body_weight_n_ = 0.0;
  double time_s_ = 0.0;
  bool diverged_ = false;
};

}  // namespace exo::sim
