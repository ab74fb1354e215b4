// HualexController: bumpless phase switching, allocation-free step, fault handling, SAC property.
#include "control/hualex_controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "support/allocation_counter.hpp"
#include "hualex/urdf_loader.hpp"

namespace exo::control {
namespace {

HualexControllerConfig config_with_blend(double blend_s) {
  HualexControllerConfig c;
  c.identified = hualex::load_exo_model(std::string(EXO_SOURCE_DIR) + "/deploy/models/hualex.urdf");
  c.phase_blend_s = blend_s;
  return c;
}

// A smooth walking-like motion of all joints at 1 Hz.
HualexControllerInputs inputs_at(double t, gait::LegPhase left, gait::LegPhase right) {
  HualexControllerInputs in;
  for (int j = 0; j < 4; ++j) {
    const double w = 2 * M_PI, a = j % 2 == 0 ? 0.4 : 0.5, offset = j % 2 == 0 ? 0.2 : 0.5;
    const double phase = w * t + (j >= 2 ? M_PI : 0.0);
    in.joints[static_cast<size_t>(j)] = {offset + a * std::sin(phase), a * w * std::cos(phase),
                                         -a * w * w * std::sin(phase)};
    in.desired[static_cast<size_t>(j)] = {in.joints[static_cast<size_t>(j)].position + 0.02, 0.0};
    in.gains[static_cast<size_t>(j)] = {4.0, 20.0, 1.0};
  }
  in.phase = {left, right};
  return in;
}

// Largest torque change between consecutive 1 ms steps while the left leg goes swing -> stance at
// 0.30 s and back at 0.70 s.
double largest_torque_step(double blend_s) {
  HualexController controller(config_with_blend(blend_s));
  std::array<double, 4> previous{};
  double largest = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const double t = 0.001 * k;
    const auto left = (t >= 0.30 && t < 0.70) ? gait::LegPhase::stance : gait::LegPhase::swing;
    const auto out = controller.step(inputs_at(t, left, gait::LegPhase::swing), t);
    if (k > 0) {
      for (size_t j = 0; j < 4; ++j) largest = std::max(largest, std::abs(out.torque_nm[j] - previous[j]));
    }
    previous = out.torque_nm;
  }
  return largest;
}

// Stated bound: with the 50 ms blend no torque step exceeds 3 N m per 1 ms control period (the
// smooth motion itself contributes ~1 N m per step at these accelerations).
constexpr double kBumplessBoundNm = 3.0;

TEST(HualexController, PhaseChangeIsBumpless) {
  EXPECT_LT(largest_torque_step(0.05), kBumplessBoundNm);
}

TEST(HualexController, HardSwitchWouldExceedTheBound) {
  // Same motion, no blending: the model jump shows up as one large step, so the bound above is
  // a real constraint and not trivially met.
  EXPECT_GT(largest_torque_step(0.0), 2.0 * kBumplessBoundNm);
}

TEST(HualexController, StepAllocatesNothing) {
  HualexController controller(config_with_blend(0.05));
  controller.step(inputs_at(0.0, gait::LegPhase::stance, gait::LegPhase::swing), 0.0);
  const auto before = exo::test::allocations_so_far();
  double sum = 0.0;
  for (int k = 1; k < 500; ++k) {
    const double t = 0.001 * k;
    const auto phase = (k / 100) % 2 ? gait::LegPhase::stance : gait::LegPhase::swing;
    sum += controller.step(inputs_at(t, phase, gait::LegPhase::stance), t).torque_nm[0];
  }
  EXPECT_EQ(exo::test::allocations_so_far(), before);
  EXPECT_TRUE(std::isfinite(sum));
}

TEST(HualexController, NonFiniteStateGivesZeroTorqueOnThatLegAndIsCounted) {
  HualexController controller(config_with_blend(0.05));
  auto in = inputs_at(0.1, gait::LegPhase::swing, gait::LegPhase::swing);
  in.joints[kRightKnee].velocity = std::numeric_limits<double>::quiet_NaN();
  const auto out = controller.step(in, 0.1);
  EXPECT_EQ(out.torque_nm[kRightHip], 0.0);
  EXPECT_EQ(out.torque_nm[kRightKnee], 0.0);
  EXPECT_NE(out.torque_nm[kLeftHip], 0.0);
  EXPECT_TRUE(out.leg_state_invalid[1]);
  EXPECT_EQ(controller.counters().invalid_state_steps, 1u);
}

TEST(HualexController, InvalidGainsFallBackToSafeGainsPerJoint) {
  HualexController controller(config_with_blend(0.05));
  auto in = inputs_at(0.1, gait::LegPhase::swing, gait::LegPhase::swing);
  in.gains[kLeftKnee] = {0.5, 20.0, 1.0};  // alpha < 1 would oppose the pilot
  const auto out = controller.step(in, 0.1);
  EXPECT_TRUE(out.used_safe_gains[kLeftKnee]);
  EXPECT_FALSE(out.used_safe_gains[kLeftHip]);
  // Safe gains have alpha = 1: no SAC torque on that joint.
  EXPECT_EQ(out.sac_torque_nm[kLeftKnee], 0.0);
  EXPECT_EQ(controller.counters().invalid_gain_steps, 1u);
}

TEST(HualexController, SacIsTheAmplifiedShareOfTheIdentifiedLoadAndLimited) {
  auto config = config_with_blend(0.05);
  config.mode = ControllerMode::kSac;
  HualexController controller(config);
  auto in = inputs_at(0.2, gait::LegPhase::stance, gait::LegPhase::swing);
  for (auto& g : in.gains) g.alpha = 2.0;
  const auto out = controller.step(in, 0.2);
  for (size_t j = 0; j < 4; ++j) {
    EXPECT_NEAR(out.sac_torque_nm[j], 0.5 * out.model_torque_nm[j], 1e-9);
    EXPECT_EQ(out.pd_torque_nm[j], 0.0);
    // Within what the joint's hydraulic actuator gives at its angle.
    const auto range = hualex::torque_range(config.actuators[j], in.joints[j].position);
    EXPECT_GE(out.torque_nm[j], range.min_nm);
    EXPECT_LE(out.torque_nm[j], range.max_nm);
  }
  double hip = 0.0, knee = 0.0;
  controller.stance_load(0, false, in.joints[kLeftHip], in.joints[kLeftKnee], hip, knee);
  EXPECT_NEAR(out.model_torque_nm[kLeftHip], hip, 1e-9);
  EXPECT_NEAR(out.model_torque_nm[kLeftKnee], knee, 1e-9);
}

TEST(HualexController, StanceAnkleFollowsTheUprightBackpackConstraint) {
  HualexController controller(config_with_blend(0.05));
  // Hip flexed 0.3, knee 0.1: the shank leans forward by 0.2 rad, i.e. the ankle dorsiflexes
  // by -0.2 (plantarflexion) on flat ground with the backpack upright.
  EXPECT_NEAR(controller.stance_ankle_rad(0, 0.3, 0.1), -0.2, 1e-12);
}

// With the feet's loads known the stance model's weight is the leg's own load (no debounce, no
// blend: w = min(1, load / 0.1)), and the backpack's weight is shared by the loads: a leg whose
// foot carries 30 % of the load gets 30 % of the backpack, between the prebuilt half and whole
// stance models (G linear in the share).
TEST(HualexController, WithLoadsTheStanceWeightAndTheBackpackShareFollowTheFeet) {
  HualexController controller(config_with_blend(0.05));
  auto in = inputs_at(0.0, gait::LegPhase::stance, gait::LegPhase::stance);
  in.load_fraction = {0.3 * 0.2, 0.7 * 0.2};
  auto out = controller.step(in, 0.0);
  EXPECT_DOUBLE_EQ(out.stance_weight[0], 0.6);
  EXPECT_DOUBLE_EQ(out.stance_weight[1], 1.0);
  in.load_fraction = {0.0, 0.5};
  in.phase = {gait::LegPhase::swing, gait::LegPhase::stance};
  out = controller.step(in, 0.001);
  EXPECT_DOUBLE_EQ(out.stance_weight[0], 0.0);  // lifted off: at once, not over 50 ms
  const auto shares = HualexController::backpack_shares(
      {gait::LegPhase::stance, gait::LegPhase::stance}, {0.06, 0.14});
  EXPECT_NEAR(shares[0], 0.3, 1e-12);
  EXPECT_NEAR(shares[1], 0.7, 1e-12);
  // Unknown loads: the phase rule (whole backpack alone in stance, half in double support).
  EXPECT_EQ(HualexController::backpack_shares({gait::LegPhase::stance, gait::LegPhase::swing}, {-1, -1})[0], 1.0);
  EXPECT_EQ(HualexController::backpack_shares({gait::LegPhase::stance, gait::LegPhase::stance}, {-1, -1})[1], 0.5);
  const JointKinematics hip{0.1, 0.0, 0.0}, knee{0.2, 0.0, 0.0};
  double h_half, k_half, h_whole, k_whole, h_s, k_s;
  controller.stance_load(0, true, hip, knee, h_half, k_half);
  controller.stance_load(0, false, hip, knee, h_whole, k_whole);
  controller.stance_load_shared(0, 0.3, hip, knee, h_s, k_s);
  // Linear in the share through share 0.5 (half) and 1 (whole).
  EXPECT_NEAR(h_s, h_half + (0.3 - 0.5) / 0.5 * (h_whole - h_half), 1e-9);
  EXPECT_NEAR(k_s, k_half + (0.3 - 0.5) / 0.5 * (k_whole - k_half), 1e-9);
}

// The actuator limits what the law sends: a demand beyond the cylinder's torque at that angle is
// cut to it (counted), and the torque moves no faster than the cylinder's rate at that angle.
TEST(HualexController, TheHydraulicActuatorLimitsTheTorqueAndItsRate) {
  auto config = config_with_blend(0.0);
  config.mode = ControllerMode::kPd;
  HualexController controller(config);
  auto in = inputs_at(0.0, gait::LegPhase::swing, gait::LegPhase::swing);
  for (auto& g : in.gains) g = {1.0, 20000.0, 0.0};  // a huge PD demand
  for (auto& d : in.desired) d.velocity = 0.0;
  in.desired[kLeftHip].position = in.joints[kLeftHip].position + 1.0;  // flexion demand
  const auto first = controller.step(in, 0.0);
  const auto range = hualex::torque_range(config.actuators[kLeftHip], in.joints[kLeftHip].position);
  EXPECT_DOUBLE_EQ(first.torque_nm[kLeftHip], range.max_nm);  // first step: the range only
  EXPECT_TRUE(first.saturated[kLeftHip]);
  in.desired[kLeftHip].position = in.joints[kLeftHip].position - 1.0;  // now extension
  const auto second = controller.step(in, 0.001);
  const double step = hualex::torque_rate_limit_nm_per_s(config.actuators[kLeftHip],
                                                         in.joints[kLeftHip].position) * 0.001;
  EXPECT_NEAR(second.torque_nm[kLeftHip], range.max_nm - step, 1e-9);
  EXPECT_EQ(controller.counters().rate_limited, 1u);  // only the reversed joint
}

TEST(HualexController, RejectsBadConfiguration) {
  auto config = config_with_blend(-0.01);
  EXPECT_THROW(HualexController{config}, std::invalid_argument);
  config = config_with_blend(0.05);
  config.safe_gains = {0.5, 1.0, 1.0};
  EXPECT_THROW(HualexController{config}, std::invalid_argument);
  config = config_with_blend(0.05);
  config.full_stance_load_fraction = 0.0;
  EXPECT_THROW(HualexController{config}, std::invalid_argument);
  config = config_with_blend(0.05);
  config.actuators[1].cylinder.rod_diameter_m = 1.0;
  EXPECT_THROW(HualexController{config}, std::invalid_argument);
}

}  // namespace
}  // namespace exo::control

namespace exo::control {
namespace {

// The stance load is the constrained chain's (backpack pitch held by the trunk straps): its
// acceleration part is the reduced inertia A^T M_legs A of the leg's own links, symmetric positive
// definite and independent of how much of the backpack the leg carries (the straps move the
// backpack), while its static part is the backpack share's weight: the earlier row-only model
// with the ankle's acceleration dropped had a non-symmetric, backpack-dominated inertia (a knee
// acceleration swung the backpack about the knee).
TEST(HualexControllerStanceModel, InertiaIsSymmetricPositiveAndCarriesNoBackpack) {
  HualexController controller(config_with_blend(0.05));
  const JointKinematics hip0{0.2, 0.0, 0.0}, knee0{0.3, 0.0, 0.0};
  double inertia[2][2][2];  // [double_support][row knee, hip][column knee'', hip'']
  double gravity[2][2];
  for (int ds = 0; ds < 2; ++ds) {
    double h0 = 0.0, k0 = 0.0;
    controller.stance_load(0, ds == 1, hip0, knee0, h0, k0);
    gravity[ds][0] = k0;
    gravity[ds][1] = h0;
    for (int c = 0; c < 2; ++c) {
      JointKinematics hip = hip0, knee = knee0;
      (c == 0 ? knee : hip).acceleration = 1.0;  // linear in the acceleration: a unit step
      double h = 0.0, k = 0.0;
      controller.stance_load(0, ds == 1, hip, knee, h, k);
      inertia[ds][0][c] = k - k0;
      inertia[ds][1][c] = h - h0;
    }
  }
  for (int ds = 0; ds < 2; ++ds) {
    EXPECT_NEAR(inertia[ds][0][1], inertia[ds][1][0], 1e-9);
    EXPECT_GT(inertia[ds][0][0], 0.0);
    EXPECT_GT(inertia[ds][0][0] * inertia[ds][1][1] - inertia[ds][0][1] * inertia[ds][1][0], 0.0);
    for (int r = 0; r < 2; ++r) {
      for (int c = 0; c < 2; ++c) EXPECT_NEAR(inertia[ds][r][c], inertia[0][r][c], 1e-9);
    }
    // The leg's own links: a few kg m^2 at most (thigh 5 kg and shank 4 kg over 0.42 m links);
    // the backpack (15 kg about 0.9 m above the ankle) would add ~12 kg m^2.
    EXPECT_LT(inertia[ds][1][1], 4.0);
  }
  // Half the backpack's weight in double support: the static load differs.
  EXPECT_GT(std::abs(gravity[0][1] - gravity[1][1]), 1.0);
}

}  // namespace
}  // namespace exo::control
