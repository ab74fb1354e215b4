#pragma once
// The 1-DOF rig's simulated pilot: a position source (the human's shank) that follows the rig's
// reference motion (rig/reference_motion.hpp, which the controller gets as its prediction) with
// seeded, smooth amplitude and phase variability of a few per cent; otherwise PD on the
// prediction would make tracking trivial.
#include <array>
#include <cstdint>
#include <string>

#include "rig/one_dof_plant.hpp"
#include "rig/reference_motion.hpp"

namespace exo::sim {

using PilotPattern = rig::MotionPattern;
inline PilotPattern parse_pilot_pattern(const std::string& name) {
  return rig::parse_motion_pattern(name);
}

struct PilotMotionConfig : rig::ReferenceMotionConfig {
  double variability = 0.03;  // relative amplitude / phase variability (a few per cent)
  uint64_t seed = 1;
};

class PilotMotion {
 public:
  // Throws std::invalid_argument for a bad reference (rig::ReferenceMotion) or a variability
  // outside [0, 0.3].
  explicit PilotMotion(const PilotMotionConfig& config);

  rig::PilotSample actual(double time_s) const;     // the pilot's real motion
  rig::PilotSample predicted(double time_s) const;  // the reference: what the controller is told
  const PilotMotionConfig& config() const { return config_; }

 private:
  PilotMotionConfig config_;
  rig::ReferenceMotion reference_;
  // Smooth zero-mean perturbations: sums of three slow sinusoids with seeded frequencies/phases.
  std::array<double, 3> amp_freq_{}, amp_phase_{}, amp_weight_{};
  std::array<double, 3> phase_freq_{}, phase_phase_{}, phase_weight_{};
};

}  // namespace exo::sim
