#include "control/sensitivity_amplification_controller.hpp"

#include <cmath>

namespace exo::control {

double identified_load_torque(const OneDofIdentifiedModel& m, const JointKinematics& s) {
  return m.inertia_kg_m2 * s.acceleration + m.damping_nms_per_rad * s.velocity +
         m.mass_kg * m.gravity_m_s2 * m.com_distance_m * std::sin(s.position);
}

double sensitivity_amplification_torque(const OneDofIdentifiedModel& m, const JointKinematics& s,
                                        double alpha) {
  return (1.0 - 1.0 / alpha) * identified_load_torque(m, s);
}

}  // namespace exo::control
