#include "hualex/leg_dynamics.hpp"

#include <stdexcept>

namespace exo::hualex {

namespace {

Eigen::Vector2d sagittal(const Eigen::Vector3d& v) { return {v.x(), v.z()}; }

double sagittal_inertia(const LinkModel& link) { return link.inertia_about_com_kg_m2(1, 1); }

struct PointBody {
  double mass_kg;
  Eigen::Vector2d com_m;
  double inertia_about_com_kg_m2;
};

// Two rigid bodies fixed together: total mass, mass-weighted COM, parallel-axis inertia.
PointBody combine(const PointBody& a, const PointBody& b) {
  // A massless, inertia-free part adds nothing (and its COM may be unset).
  if (a.mass_kg == 0.0 && a.inertia_about_com_kg_m2 == 0.0) return b;
  if (b.mass_kg == 0.0 && b.inertia_about_com_kg_m2 == 0.0) return a;
  PointBody sum;
  sum.mass_kg = a.mass_kg + b.mass_kg;
  sum.com_m = sum.mass_kg > 0.0
                  ? Eigen::Vector2d((a.mass_kg * a.com_m + b.mass_kg * b.com_m) / sum.mass_kg)
                  : Eigen::Vector2d::Zero();
  sum.inertia_about_com_kg_m2 =
      a.inertia_about_com_kg_m2 + a.mass_kg * (a.com_m - sum.com_m).squaredNorm() +
      b.inertia_about_com_kg_m2 + b.mass_kg * (b.com_m - sum.com_m).squaredNorm();
  return sum;
}

PlanarChainLink chain_link(const PointBody& body, const Eigen::Vector2d& next_joint_m) {
  PlanarChainLink link;
  link.mass_kg = body.mass_kg;
  link.com_m = body.com_m;
  link.inertia_about_com_kg_m2 = body.inertia_about_com_kg_m2;
  link.next_joint_m = next_joint_m;
  return link;
}

// A URDF link seen from a chain frame at `frame_origin` (link-frame coordinates).
PointBody body_from(const LinkModel& link, const Eigen::Vector3d& frame_origin) {
  return {link.mass_kg, sagittal(link.com_m - frame_origin), sagittal_inertia(link)};
}

}  // namespace

StanceLoad half_pilot_torso_load(const PilotAnthropometrics& pilot, double backpack_share) {
  StanceLoad load;
  load.backpack_share = backpack_share;
  load.pilot_torso_mass_kg = 0.5 * pilot.torso_mass_kg;
  load.pilot_torso_com_from_hip_m = Eigen::Vector2d(0.0, pilot.torso_com_above_hip_m);
  return load;
}

SwingLegModel make_swing_leg_model(const LegModel& leg, double trunk_forward_lean_rad,
                                   double gravity_m_s2) {
  const double hip = leg.hip.planar_direction;
  const double knee = leg.knee.planar_direction;

  const PointBody thigh = body_from(leg.thigh, Eigen::Vector3d::Zero());
  // Shank and foot as one body in the shank frame (origin at the knee); the foot frame sits at
  // the ankle origin, parallel to the shank frame at zero ankle angle.
  const PointBody shank = body_from(leg.shank, Eigen::Vector3d::Zero());
  const PointBody foot = body_from(leg.foot, -leg.ankle.origin_in_parent_m);
  const PointBody shank_foot = combine(shank, foot);

  const std::array<PlanarChainLink, 2> links = {
      chain_link(thigh, sagittal(leg.knee.origin_in_parent_m)),
      chain_link(shank_foot, sagittal(leg.ankle.origin_in_parent_m)),
  };
  SwingLegModel::Matrix map;
  map << hip, 0.0,  //
      hip, knee;
  // The backpack leaning forward turns its downward axis backward: phi_backpack = -lean.
  const SwingLegModel::Vector offset = SwingLegModel::Vector::Constant(-trunk_forward_lean_rad);
  return SwingLegModel(links, map, offset, {leg.hip.limits, leg.knee.limits}, gravity_m_s2);
}

StanceLegModel make_stance_leg_model(const ExoModel& exo, Side side, const StanceLoad& load,
                                     double ground_slope_rad, double gravity_m_s2) {
  if (!(load.backpack_share >= 0.0 && load.backpack_share <= 1.0)) {
    throw std::invalid_argument("StanceLoad: backpack_share must be within [0, 1]");
  }
  if (!(load.pilot_torso_mass_kg >= 0.0)) {
    throw std::invalid_argument("StanceLoad: pilot_torso_mass_kg must be non-negative");
  }
  const LegModel& leg = exo.leg(side);
  const double ankle = leg.ankle.planar_direction;
  const double knee = leg.knee.planar_direction;
  const double hip = leg.hip.planar_direction;

  // Chain frames at the proximal joint *of the stance chain*: the ankle for the shank, the knee
  // for the thigh, the hip for the upper body; each parallel to the URDF link frame.
  const PointBody shank = body_from(leg.shank, leg.ankle.origin_in_parent_m);
  const PointBody thigh = body_from(leg.thigh, leg.knee.origin_in_parent_m);
  const PointBody backpack_part{load.backpack_share * exo.backpack.mass_kg,
                                sagittal(exo.backpack.com_m - leg.hip.origin_in_parent_m),
                                load.backpack_share * sagittal_inertia(exo.backpack)};
  const PointBody torso{load.pilot_torso_mass_kg, load.pilot_torso_com_from_hip_m, 0.0};
  const PointBody upper_body = combine(backpack_part, torso);
  if (!(upper_body.mass_kg > 0.0)) {
    throw std::invalid_argument(
        "StanceLoad carries nothing above the hip (backpack_share 0 and no torso mass): the hip "
        "coordinate of the stance chain would have no inertia");
  }

  const std::array<PlanarChainLink, 3> links = {
      chain_link(shank, sagittal(-leg.ankle.origin_in_parent_m)),
      chain_link(thigh, sagittal(-leg.knee.origin_in_parent_m)),
      chain_link(upper_body, upper_body.com_m),  // end point: the upper body's COM
  };
  // Walking up from the foot (phi_foot = slope), each joint enters with the opposite sign of
  // its parent-to-child sense.
  StanceLegModel::Matrix map;
  map << -ankle, 0.0, 0.0,  //
      -ankle, -knee, 0.0,   //
      -ankle, -knee, -hip;
  const StanceLegModel::Vector offset = StanceLegModel::Vector::Constant(ground_slope_rad);
  return StanceLegModel(links, map, offset, {leg.ankle.limits, leg.knee.limits, leg.hip.limits},
                        gravity_m_s2);
}

StanceConstraint stance_constraint(const StanceLegModel& model, double trunk_forward_lean_rad) {
  const auto& s = model.absolute_angle_map();
  const auto& phi0 = model.absolute_angle_offset_rad();
  const double s0 = s(kStanceHip, kStanceAnkle);
  if (s0 == 0.0) throw std::invalid_argument("stance constraint: the ankle does not move the upper body");
  StanceConstraint c;
  c.map(kStanceAnkle, 0) = -s(kStanceHip, kStanceKnee) / s0;
  c.map(kStanceAnkle, 1) = -s(kStanceHip, kStanceHip) / s0;
  c.map(kStanceKnee, 0) = 1.0;
  c.map(kStanceHip, 1) = 1.0;
  c.offset(kStanceAnkle) = (-trunk_forward_lean_rad - phi0(kStanceHip)) / s0;
  return c;
}

}  // namespace exo::hualex
