#pragma once
// The 1-DOF rig's reference motion: the shank motion the rig's pilot is asked to follow (a sine,
// or 3 slow and 3 fast cycles in turn), starting from standing. The controller's auxiliary PD
// tracks it as the prediction th_d; the simulator's pilot follows it with seeded variability
// (sim/pilot_motion.hpp) — so the prediction is right on average and wrong by a few per cent.
#include <string>

#include "rig/one_dof_plant.hpp"

namespace exo::rig {

enum class MotionPattern { kSine, kVariable };
MotionPattern parse_motion_pattern(const std::string& name);  // "sine" | "variable", else throws
const char* to_string(MotionPattern pattern);

struct ReferenceMotionConfig {
  MotionPattern pattern = MotionPattern::kSine;
  double amplitude_rad = 0.5;
  double frequency_hz = 1.0;         // sine
  double slow_frequency_hz = 0.625;  // variable: 3 cycles slow ...
  double fast_frequency_hz = 1.25;   // ... then 3 cycles fast, repeated
  int cycles_per_segment = 3;
  double switch_ramp_s = 0.25;  // smooth frequency change (no velocity step)
  double start_ramp_s = 1.0;    // the motion starts from standing still
};

// A smooth deviation from the reference: amplitude factor and phase offset with their rates.
struct MotionDeviation {
  double gain = 1.0, gain_rate = 0.0;
  double phase_rad = 0.0, phase_rate_rad_s = 0.0;
};

class ReferenceMotion {
 public:
  // Throws std::invalid_argument for an amplitude outside (0, 1.5) rad, a frequency outside
  // (0, 5] Hz or fewer than one cycle per segment.
  explicit ReferenceMotion(const ReferenceMotionConfig& config);

  // a(t) sin(phi(t)) with its rate; `deviation` scales the amplitude and shifts the phase.
  // Allocation-free.
  PilotSample sample(double time_s, const MotionDeviation& deviation = {}) const;
  const ReferenceMotionConfig& config() const { return config_; }

 private:
  // Nominal phase and its rate (rad, rad/s) of the schedule.
  void nominal_phase(double time_s, double& phase, double& phase_rate) const;

  ReferenceMotionConfig config_;
};

}  // namespace exo::rig
