// The in-process HUALEX run: SAC on the phase-switched model reduces the interaction torque, the
// classifier on the simulated plantar cells agrees with the true phase, learning is deterministic.
#include "hualex_simulation.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace exo::sim {
namespace {

const HualexAssets& assets() {
  static const HualexAssets a = HualexAssets::load(std::string(EXO_SOURCE_DIR) + "/deploy");
  return a;
}

// RMS interaction torque over the four joints, as exo-sim run's JSON reports it.
double rms_over_joints(const std::array<metrics::TrackingSummary, 4>& joints) {
  return metrics::rms_interaction_over_joints(joints);
}

HualexScenario scenario(control::ControllerMode mode, double alpha, double duration_s) {
  HualexScenario sc;
  sc.controller = mode;
  for (auto& g : sc.gains) g = {alpha, 0.0, 0.0};
  sc.duration_s = duration_s;
  sc.score_window_s = duration_s - 2.0;
  return sc;
}

TEST(HualexSimulation, SacReducesInteractionTorqueVersusNoController) {
  const auto none = run_hualex(assets(), scenario(control::ControllerMode::kNone, 1.0, 8.0));
  const auto sac = run_hualex(assets(), scenario(control::ControllerMode::kSac, 2.0, 8.0));
  ASSERT_FALSE(none.diverged);
  ASSERT_FALSE(sac.diverged);
  for (size_t j = 0; j < 4; ++j) {
    EXPECT_LT(sac.last_window[j].rms_interaction_torque_nm,
              0.8 * none.last_window[j].rms_interaction_torque_nm)
        << control::hualex_joint_name(static_cast<int>(j));
    EXPECT_LT(sac.last_window[j].mse_rad2, none.last_window[j].mse_rad2);
  }
}

// A finer encoder lowers the estimator's noise, so the same jerk density gives a faster filter and
// SAC, which feeds the estimated acceleration back, leaves the pilot less (README "Assistance,
// measured": 20 s, pilot B, alpha 4: 0.367 of the unassisted interaction at 17 bits, 0.343 at 19,
// HUALEX's encoders).
TEST(HualexSimulation, AFinerEncoderLetsSacCarryMoreOfThePilotsLoad) {
  auto with_bits = [](int bits) {
    auto sc = scenario(control::ControllerMode::kSac, 4.0, 10.0);
    sc.plant.encoder_bits = bits;
    sc.estimator.encoder_bits = bits;
    return run_hualex(assets(), sc);
  };
  const auto coarse = with_bits(17), fine = with_bits(19);
  ASSERT_FALSE(coarse.diverged);
  ASSERT_FALSE(fine.diverged);
  EXPECT_LT(rms_over_joints(fine.last_window), 0.97 * rms_over_joints(coarse.last_window));
}

TEST(HualexSimulation, EncoderBitsMustAgreeAndFitTheCanLink) {
  auto sc = scenario(control::ControllerMode::kSac, 2.0, 0.1);
  EXPECT_EQ(sc.plant.encoder_bits, 19);  // HUALEX's encoders
  EXPECT_EQ(sc.estimator.encoder_bits, 19);
  sc.plant.encoder_bits = 20;  // the estimator still at 19
  EXPECT_THROW(run_hualex(assets(), sc), std::invalid_argument);
  sc.estimator.encoder_bits = 20;
  EXPECT_NO_THROW(run_hualex(assets(), sc));
  sc.model_can_link = true;  // the feedback frame carries 19-bit ticks
  EXPECT_THROW(run_hualex(assets(), sc), std::invalid_argument);
  sc.plant.encoder_bits = 17;  // coarser: shifted to the frame's scale and back
  sc.estimator.encoder_bits = 17;
  EXPECT_NO_THROW(run_hualex(assets(), sc));
}

// Issue #12's goal, as `exo-sim run --plant hualex --controller sac --alpha 4 --duration 20
// [--can-link]` measures it (model error 10 %, seed 1): SAC alpha 4 leaves every pilot <= 0.35 of
// the unassisted RMS interaction torque with < 1 % of joint-steps saturated, over the CAN link as
// the cluster has it too. Measured 2026-12-24 (19-bit encoders): 0.348 / 0.343 / 0.338 with the
// link, 0.67-0.81 % saturated; with 17-bit encoders it was 0.363 / 0.363 / 0.356.
TEST(HualexSimulation, SacAlpha4CarriesTwoThirdsOfEveryPilotsLoadThroughTheCanLink) {
  for (const auto pilot : {hualex::PilotId::kA, hualex::PilotId::kB, hualex::PilotId::kC}) {
    const auto run_with = [pilot](control::ControllerMode mode) {
      auto sc = scenario(mode, 4.0, 20.0);
      sc.pilot = pilot;
      sc.plant.model_error = 0.1;
      sc.model_can_link = true;
      return run_hualex(assets(), sc);
    };
    const auto none = run_with(control::ControllerMode::kNone);
    const auto sac = run_with(control::ControllerMode::kSac);
    ASSERT_FALSE(none.diverged);
    ASSERT_FALSE(sac.diverged);
    const double share = rms_over_joints(sac.whole_run) / rms_over_joints(none.whole_run);
    const double saturated =
        static_cast<double>(sac.controller.saturations) / (4.0 * static_cast<double>(sac.steps));
    std::printf(
        "pilot %c: SAC alpha 4 leaves %.3f of the unassisted interaction, %.2f %% saturated\n",
        static_cast<char>('A' + static_cast<int>(pilot)), share, 100.0 * saturated);
    EXPECT_LE(share, 0.35);
    EXPECT_LT(saturated, 0.01);
  }
}

// The CAN link as the cluster has it (plantar frames at 100 Hz, one sample late, NaN between;
// the torque at the command frame's 0.01 N m) costs SAC nothing in the first seconds. When the
// gateway repeated the newest plantar frame in every sample (and 0 before the first), the
// classifier took the repeats for measurements: a swinging foot read as loaded during its first
// stride, and this run saturated the actuators in 1563 joint-steps (direct: 330), with 24.2 N m
// RMS interaction (direct: 20.1); with 17-bit encoders the fix gave 284 and 19.5 (direct 278,
// 19.6). With the 19-bit encoders (2026-12-24) 327 and 18.96 (direct 261, 18.72): the 100 Hz
// plantar frames cost ~25 % more saturated joint-steps than the direct 1 kHz cells, against 5 x for
// the defect, and over 20 s both stay under 1 % (README, "Assistance, measured").
TEST(HualexSimulation, TheCanLinkCostsSacNothingAtTheStart) {
  const auto run_with = [](bool link) {
    auto sc = scenario(control::ControllerMode::kSac, 4.0, 8.0);
    sc.model_can_link = link;
    return run_hualex(assets(), sc);
  };
  const auto direct = run_with(false), linked = run_with(true);
  ASSERT_FALSE(direct.diverged);
  ASSERT_FALSE(linked.diverged);
  const double direct_rms = rms_over_joints(direct.whole_run);
  const double linked_rms = rms_over_joints(linked.whole_run);
  std::printf(
      "SAC alpha 4, 8 s: RMS interaction %.2f N m direct, %.2f with the CAN link; "
      "saturated joint-steps %llu, %llu\n",
      direct_rms, linked_rms, static_cast<unsigned long long>(direct.controller.saturations),
      static_cast<unsigned long long>(linked.controller.saturations));
  EXPECT_LT(linked_rms, 1.03 * direct_rms);
  EXPECT_LT(linked.controller.saturations,
            direct.controller.saturations + direct.controller.saturations / 2);
  EXPECT_GT(linked.phase_agreement[0], 0.95);
  EXPECT_GT(linked.phase_agreement[1], 0.95);
}

TEST(HualexSimulation, ClassifierOnSimulatedPlantarCellsAgreesWithTruePhase) {
  for (const auto terrain : {HualexTerrain::kFlat, HualexTerrain::kSlope, HualexTerrain::kStairs}) {
    auto sc = scenario(control::ControllerMode::kMulti, 2.0, 10.0);
    sc.terrain = terrain;
    const auto run = run_hualex(assets(), sc);
    EXPECT_GT(run.phase_agreement[0], 0.95) << to_string(terrain);
    EXPECT_GT(run.phase_agreement[1], 0.95) << to_string(terrain);
    EXPECT_GT(run.controller.phase_changes, 10u);
  }
}

TEST(HualexSimulation, ShortLearningRunIsDeterministicForASeed) {
  auto run_with = [](std::uint64_t seed) {
    learning::DdpgAgent agent(hualex_ddpg_config(seed));
    auto sc = scenario(control::ControllerMode::kMulti, 2.0, 4.0);
    const auto run = run_hualex(assets(), sc, &agent);
    return std::make_pair(run, agent.loss_history());
  };
  const auto [a, loss_a] = run_with(7);
  const auto [b, loss_b] = run_with(7);
  const auto [c, loss_c] = run_with(8);
  ASSERT_FALSE(loss_a.empty());
  ASSERT_EQ(loss_a.size(), loss_b.size());
  for (size_t i = 0; i < loss_a.size(); ++i) {
    EXPECT_EQ(loss_a[i].actor_loss, loss_b[i].actor_loss);
    EXPECT_EQ(loss_a[i].critic_loss, loss_b[i].critic_loss);
  }
  for (size_t j = 0; j < 4; ++j) EXPECT_EQ(a.whole_run[j].mse_rad2, b.whole_run[j].mse_rad2);
  EXPECT_NE(a.whole_run[0].mse_rad2, c.whole_run[0].mse_rad2);  // the seed matters
  // Four transitions per 10 ms RL step go into the one replay buffer.
  EXPECT_NEAR(static_cast<double>(loss_a.back().transitions_observed), 4.0 * 399, 8.0);
}

}  // namespace
}  // namespace exo::sim
