#include "hualex/hydraulic_actuator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace exo::hualex {
namespace {

double area(double diameter_m) { return 0.25 * M_PI * diameter_m * diameter_m; }

// The cylinder's force limits (N): extending (> 0) and retracting (< 0).
void force_range(const HydraulicCylinder& c, double& extend_n, double& retract_n) {
  const double bore = area(c.bore_diameter_m);
  const double annulus = bore - area(c.rod_diameter_m);
  extend_n = c.supply_pressure_pa * bore - c.return_pressure_pa * annulus;
  retract_n = -(c.supply_pressure_pa * annulus - c.return_pressure_pa * bore);
}

constexpr double kRangeStepRad = 0.5 * M_PI / 180.0;

}  // namespace

void validate(const HydraulicJointActuator& a) {
  const HydraulicCylinder& c = a.cylinder;
  const bool sizes = c.bore_diameter_m > 0 && c.rod_diameter_m > 0 &&
                     c.rod_diameter_m < c.bore_diameter_m && c.stroke_m > 0 &&
                     c.bulk_modulus_pa > 0 && c.valve_rated_flow_m3_s > 0 && c.line_volume_m3 >= 0 &&
                     a.pin_distance_a_m > 0 && a.pin_distance_b_m > 0;
  if (!sizes || !std::isfinite(c.supply_pressure_pa + c.return_pressure_pa + a.phi_at_zero_rad)) {
    throw std::invalid_argument(
        "hydraulic actuator: bore, rod (< bore), stroke, bulk modulus, valve flow and pin distances "
        "must be > 0, the line volume >= 0, every value finite");
  }
  if (!(c.supply_pressure_pa > c.return_pressure_pa) || c.return_pressure_pa < 0) {
    throw std::invalid_argument("hydraulic actuator: need supply pressure > return pressure >= 0");
  }
  if (a.direction != 1.0 && a.direction != -1.0) {
    throw std::invalid_argument("hydraulic actuator: direction must be +1 or -1");
  }
}

double moment_arm_m(const HydraulicJointActuator& a, double q) {
  const double phi = a.phi_at_zero_rad + a.direction * q;
  const double pa = a.pin_distance_a_m, pb = a.pin_distance_b_m;
  const double length = std::sqrt(pa * pa + pb * pb - 2.0 * pa * pb * std::cos(phi));
  // Past a toggle (phi through 0 or pi) the arm's sign flips: the torque range then shrinks to
  // what the arm gives, possibly 0; a real design keeps the joint range clear of it.
  return length > 1e-9 ? pa * pb * std::sin(phi) / length : 0.0;
}

TorqueRange torque_range(const HydraulicJointActuator& a, double q) {
  double extend_n = 0.0, retract_n = 0.0;
  force_range(a.cylinder, extend_n, retract_n);
  const double arm = a.direction * moment_arm_m(a, q);  // dtau/dF
  const double t1 = arm * extend_n, t2 = arm * retract_n;
  return {std::min(t1, t2), std::max(t1, t2)};
}

double torque_rate_limit_nm_per_s(const HydraulicJointActuator& a, double q) {
  const HydraulicCylinder& c = a.cylinder;
  const double bore = area(c.bore_diameter_m);
  const double annulus = bore - area(c.rod_diameter_m);
  const double bore_volume = bore * 0.5 * c.stroke_m + c.line_volume_m3;
  const double annulus_volume = annulus * 0.5 * c.stroke_m + c.line_volume_m3;
  const double force_rate =
      c.bulk_modulus_pa * c.valve_rated_flow_m3_s * (bore / bore_volume + annulus / annulus_volume);
  return std::abs(moment_arm_m(a, q)) * force_rate;
}

double peak_torque_nm(const HydraulicJointActuator& a, double lo, double hi) {
  double peak = 0.0;
  for (double q = lo; q <= hi + 1e-12; q += kRangeStepRad) {
    const TorqueRange r = torque_range(a, q);
    peak = std::max({peak, std::abs(r.min_nm), std::abs(r.max_nm)});
  }
  return peak;
}

double minimum_torque_rate_nm_per_s(const HydraulicJointActuator& a, double lo, double hi) {
  double lowest = torque_rate_limit_nm_per_s(a, lo);
  for (double q = lo; q <= hi + 1e-12; q += kRangeStepRad) {
    lowest = std::min(lowest, torque_rate_limit_nm_per_s(a, q));
  }
  return lowest;
}

double peak_torque_rate_nm_per_s(const HydraulicJointActuator& a, double lo, double hi) {
  double highest = 0.0;
  for (double q = lo; q <= hi + 1e-12; q += kRangeStepRad) {
    highest = std::max(highest, torque_rate_limit_nm_per_s(a, q));
  }
  return highest;
}

std::array<HydraulicJointActuator, 4> hualex_hydraulic_actuators() {
  HydraulicJointActuator knee;  // the header's values
  HydraulicJointActuator hip = knee;
  // Hip range -0.5..2.1 rad (URDF): phi = 1.0 + q stays within (0, pi) over it. Extending the
  // cylinder flexes the hip, so the bore side (the larger force) gives the hip flexion moment of
  // late stance, measured as the demand that saturated first (at -0.2..0 rad; the arm there is
  // 0.82-0.93 x its peak, largest at ~0.35 rad); hip extension in early stance gets the annulus.
  hip.phi_at_zero_rad = 1.0;
  hip.direction = 1.0;
  return {hip, knee, hip, knee};
}

std::array<double, 4> joint_peak_torques_nm(const ExoModel& model,
                                            const std::array<HydraulicJointActuator, 4>& actuators) {
  std::array<double, 4> peak{};
  for (std::size_t j = 0; j < peak.size(); ++j) {
    const auto& leg = model.leg(j < 2 ? Side::kLeft : Side::kRight);
    const auto& limits = (j % 2 == 0 ? leg.hip : leg.knee).limits;
    peak[j] = peak_torque_nm(actuators[j], limits.lower_rad, limits.upper_rad);
  }
  return peak;
}

}  // namespace exo::hualex
