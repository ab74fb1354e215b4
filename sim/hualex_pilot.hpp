#pragma once
// The HUALEX pilot: sagittal hip and knee angles of both legs walking on flat ground, a slope or
// stairs, following the normative gait cycle of that terrain (deploy/data/normative_gait.csv) with
// seeded stride-to-stride variability and a change of walking speed during the run. A position
// source, like the 1-DOF rig's pilot: the exo is coupled to it through the cuffs.
//
// Scaling to the pilot. Joint angles of healthy adults vary little with body size; what scales is
// the cadence. Walking at equal Froude number v^2 / (g L) (dynamic similarity, Alexander 1989)
// with stride length proportional to leg length L gives a stride frequency ~ sqrt(g / L):
//   f = f_ref * sqrt(L_ref / L),  L = thigh + shank + ankle height (Winter), L_ref = 0.90 m,
// f_ref = 0.95 Hz on flat ground, 0.85 Hz on the slope, 0.72 Hz on stairs (slower cadences of
// ramp and stair ascent). Stride length 0.80 H on flat ground, 0.70 H on the slope, two stair
// treads of 0.28 m on stairs; speed = stride length x frequency.
//
// Variability. Stride n (of the left leg; the right leg runs half a stride later) lasts
// T_n = T_nominal(t_n) (1 + timing_variability N(0, 1)); each leg's amplitude factor A (about the
// cycle's mean angle) takes a new value 1 + amplitude_variability N(0, 1) at each of its heel
// strikes and moves to it smoothly over the stride (smoothstep), so angles and velocities stay
// continuous. The speed change multiplies the nominal stride frequency by speed_change_factor,
// ramped linearly over speed_change_ramp_s from speed_change_time_s. cadence_factor scales the
// whole schedule's nominal frequency.
#include <cstdint>
#include <string>
#include <vector>

#include "gait/gait_data.hpp"
#include "gait/terrain.hpp"
#include "hualex/pilot.hpp"

namespace exo::sim {

// The terrains live with the gait data (gait/terrain.hpp): the controller needs them too.
using HualexTerrain = gait::Terrain;
using gait::terrain_slope_rad;
using gait::to_string;
using gait::walking_environment;
inline HualexTerrain parse_hualex_terrain(const std::string& name) { return gait::parse_terrain(name); }

struct HualexPilotConfig {
  HualexTerrain terrain = HualexTerrain::kFlat;
  double stride_frequency_hz = 0.0;  // 0: from the pilot's leg length and the terrain (above)
  double timing_variability = 0.03;
  double amplitude_variability = 0.04;
  double speed_change_time_s = 10.0;
  double speed_change_ramp_s = 2.0;
  double speed_change_factor = 1.15;  // 1: no speed change
  // Multiplies the stride frequency from the start (stride length unchanged, so the walking speed
  // rises with it): 1.3 is a cadence 30 % above the pilot's natural one (exo-sim experiment
  // adaptation's cadence change).
  double cadence_factor = 1.0;
  std::uint64_t seed = 1;
};

struct HualexLegMotion {
  double hip_rad = 0.0, knee_rad = 0.0;          // flexion positive
  double hip_rate_rad_s = 0.0, knee_rate_rad_s = 0.0;
  double gait_progress = 0.0;   // [0, 1) from this leg's heel strike
  bool stance = false;          // from the data's stance flags
  double stance_progress = 0.0;  // [0, 1) through the stance interval (0 in swing)
};

class HualexPilot {
 public:
  // Precomputes the stride schedule for duration_s (and some margin; later times keep the last
  // stride's period). Throws std::invalid_argument for a non-positive duration, negative
  // variabilities or a non-positive frequency factor.
  HualexPilot(const gait::NormativeGaitData& data, const hualex::PilotAnthropometrics& pilot,
              const HualexPilotConfig& config, double duration_s);

  // leg 0 left, 1 right. Allocation-free.
  HualexLegMotion leg(int leg, double time_s) const;
  // Continuous gait phase of the left leg in strides (integer = left heel strike) and its rate.
  void gait_phase(double time_s, double& phase_strides, double& rate_hz) const;
  double nominal_frequency_hz(double time_s) const;
  double walking_speed_m_s(double time_s) const;  // mean over the stride (no intra-stride change)
  double stride_length_m() const { return stride_length_m_; }
  double leg_length_m() const { return leg_length_m_; }
  double stance_fraction() const { return stance_fraction_; }
  const HualexPilotConfig& config() const { return config_; }

 private:
  struct JointCycle {
    std::vector<double> angle_rad;  // one period, uniform in progress
    double mean_rad = 0.0;
  };
  // Periodic Catmull-Rom interpolation of a cycle: value and derivative per unit progress.
  static void interpolate(const JointCycle& cycle, double progress, double& value, double& slope);
  double amplitude(int leg, long stride, double progress, double& slope) const;

  HualexPilotConfig config_;
  JointCycle hip_, knee_;
  std::vector<bool> stance_flags_;
  double stance_fraction_ = 0.0;
  double base_frequency_hz_ = 0.0;
  double stride_length_m_ = 0.0;
  double leg_length_m_ = 0.0;
  std::vector<double> stride_start_s_;  // t_n, n = 0..; one more entry than periods
  std::vector<double> stride_period_s_;
  std::vector<double> amplitude_[2];  // per leg, per stride index
};

}  // namespace exo::sim
