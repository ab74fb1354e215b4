#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "hualex/hydraulic_actuator.hpp"

namespace exo::hualex {
namespace {

double cylinder_length(const HydraulicJointActuator& a, double q) {
  const double phi = a.phi_at_zero_rad + a.direction * q;
  return std::sqrt(a.pin_distance_a_m * a.pin_distance_a_m + a.pin_distance_b_m * a.pin_distance_b_m -
                   2 * a.pin_distance_a_m * a.pin_distance_b_m * std::cos(phi));
}

TEST(HydraulicActuator, TorqueIsForceTimesTheMomentArmByVirtualWork) {
  for (const auto& a : hualex_hydraulic_actuators()) {
    for (double q = -0.4; q < 2.0; q += 0.3) {
      // tau dq = F dL: the torque per newton is the cylinder's length change per radian.
      const double h = 1e-6;
      const double dl_dq = (cylinder_length(a, q + h) - cylinder_length(a, q - h)) / (2 * h);
      const double bore = M_PI / 4 * a.cylinder.bore_diameter_m * a.cylinder.bore_diameter_m;
      const double rod = M_PI / 4 * a.cylinder.rod_diameter_m * a.cylinder.rod_diameter_m;
      const double extend = a.cylinder.supply_pressure_pa * bore - a.cylinder.return_pressure_pa * (bore - rod);
      const double retract = a.cylinder.supply_pressure_pa * (bore - rod) - a.cylinder.return_pressure_pa * bore;
      const TorqueRange r = torque_range(a, q);
      EXPECT_NEAR(std::abs(moment_arm_m(a, q)), std::abs(dl_dq), 1e-8);
      EXPECT_NEAR(r.max_nm - r.min_nm, std::abs(dl_dq) * (extend + retract), 1e-3) << q;
      EXPECT_LT(r.min_nm, 0.0);
      EXPECT_GT(r.max_nm, 0.0);
    }
  }
}

TEST(HydraulicActuator, TheMomentArmPeaksWhenTheCylinderIsPerpendicularToTheShortLink) {
  const HydraulicJointActuator knee = hualex_hydraulic_actuators()[1];
  double best = 0, best_q = 0;
  for (double q = 0; q <= 2.2; q += 0.001) {
    if (std::abs(moment_arm_m(knee, q)) > best) best = std::abs(moment_arm_m(knee, q)), best_q = q;
  }
  const double a = knee.pin_distance_a_m, b = knee.pin_distance_b_m;
  // cos phi = a / b at the largest arm (d/dphi of a b sin phi / L = 0), which is then a.
  EXPECT_NEAR(best, a, 1e-6);
  EXPECT_NEAR(knee.phi_at_zero_rad - best_q, std::acos(a / b), 2e-3);
}

TEST(HydraulicActuator, RateIsTheOilsStiffnessTimesTheValveFlowTimesTheArm) {
  HydraulicJointActuator a = hualex_hydraulic_actuators()[0];
  const double q = 0.3;
  const double rate = torque_rate_limit_nm_per_s(a, q);
  a.cylinder.valve_rated_flow_m3_s *= 2;
  EXPECT_NEAR(torque_rate_limit_nm_per_s(a, q), 2 * rate, 1e-6 * rate);
  a.cylinder.bulk_modulus_pa *= 0.5;
  EXPECT_NEAR(torque_rate_limit_nm_per_s(a, q), rate, 1e-6 * rate);
  EXPECT_GT(rate, 0.0);
  EXPECT_LE(minimum_torque_rate_nm_per_s(a, -0.5, 2.1), rate);
  EXPECT_GE(peak_torque_rate_nm_per_s(a, -0.5, 2.1), rate);
}

TEST(HydraulicActuator, NoToggleInsideTheUrdfRanges) {
  const auto actuators = hualex_hydraulic_actuators();
  for (int j = 0; j < 4; ++j) {
    const double lo = j % 2 == 0 ? -0.5 : 0.0, hi = j % 2 == 0 ? 2.1 : 2.2;
    for (double q = lo; q <= hi; q += 0.01) {
      EXPECT_GT(moment_arm_m(actuators[static_cast<size_t>(j)], q), 0.0) << "joint " << j << " q " << q;
    }
  }
}

TEST(HydraulicActuator, RejectsImpossibleCylinders) {
  HydraulicJointActuator a;
  a.cylinder.rod_diameter_m = a.cylinder.bore_diameter_m;
  EXPECT_THROW(validate(a), std::invalid_argument);
  a = {};
  a.cylinder.supply_pressure_pa = a.cylinder.return_pressure_pa;
  EXPECT_THROW(validate(a), std::invalid_argument);
  a = {};
  a.direction = 0.5;
  EXPECT_THROW(validate(a), std::invalid_argument);
  a = {};
  a.pin_distance_a_m = NAN;
  EXPECT_THROW(validate(a), std::invalid_argument);
  EXPECT_NO_THROW(validate(HydraulicJointActuator{}));
}

}  // namespace
}  // namespace exo::hualex
