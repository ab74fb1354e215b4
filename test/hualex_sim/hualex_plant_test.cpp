// HUALEX plant + pilot sanity: a passive exo follows its pilot through the cuffs, the pilot's
// gait has the data's shape, energies are bounded, the sensors carry what the controller needs.
#include "hualex_plant.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "hualex/pilot_scaling.hpp"
#include "hualex/urdf_loader.hpp"

namespace exo::sim {
namespace {

struct Fixture {
  hualex::PilotAnthropometrics pilot = hualex::standard_pilot(hualex::PilotId::kB);
  hualex::ExoModel identified = hualex::scale_to_pilot(
      hualex::load_exo_model(std::string(EXO_SOURCE_DIR) + "/deploy/models/hualex.urdf"), pilot);
  gait::NormativeGaitData data =
      gait::load_normative_gait(std::string(EXO_SOURCE_DIR) + "/deploy/data/normative_gait.csv");
};

TEST(HualexPlant, PassiveExoFollowsThePilotWithBoundedError) {
  Fixture f;
  for (const auto terrain : {HualexTerrain::kFlat, HualexTerrain::kSlope, HualexTerrain::kStairs}) {
    HualexPlantConfig config;
    config.pilot_motion.terrain = terrain;
    config.max_duration_s = 11.0;
    HualexPlant plant(f.identified, f.pilot, f.data, config);
    // The pilot's motion in the true swing model, for the energy comparison.
    const std::array<hualex::SwingLegModel, 2> swing{
        hualex::make_swing_leg_model(plant.true_model().left),
        hualex::make_swing_leg_model(plant.true_model().right)};
    hualex::SwingLegWorkspace ws;
    double max_error = 0.0, exo_energy = 0.0, pilot_energy = 0.0;
    std::array<double, 2> sum_sq_error{};  // first and second half of the run
    int samples = 0;
    for (int k = 0; k < 10000; ++k) {
      plant.step({0.0, 0.0, 0.0, 0.0}, 0.001);
      for (int leg = 0; leg < 2; ++leg) {
        const auto& t = plant.truth(leg);
        for (const double e : {t.pilot.hip_rad - t.exo_hip_rad, t.pilot.knee_rad - t.exo_knee_rad}) {
          max_error = std::max(max_error, std::abs(e));
          sum_sq_error[k < 5000 ? 0 : 1] += e * e;
          ++samples;
        }
        if (!t.pilot.stance) {
          exo_energy += plant.leg_kinetic_energy_j(leg);
          pilot_energy += hualex::kinetic_energy(
              swing[static_cast<size_t>(leg)], ws, Eigen::Vector2d(t.pilot.hip_rad, t.pilot.knee_rad),
              Eigen::Vector2d(t.pilot.hip_rate_rad_s, t.pilot.knee_rate_rad_s));
        }
      }
    }
    ASSERT_FALSE(plant.diverged()) << to_string(terrain);
    // The cuffs carry the whole passive exo, so it lags and overshoots its pilot (measured with the
    // stance model on the constrained chain, pilot B, 10 s: RMS error 0.063 / 0.067 / 0.063 rad,
    // peak 0.16 / 0.18 / 0.13 rad on flat / slope / stairs; second-half / first-half squared error
    // 0.92-1.00; swing kinetic energy 1.3-1.6x the pilot's: underdamped cuffs). Sanity, not
    // performance, with ~1.5x margin: the error stays a tenth of the ~1 rad knee range, does not
    // grow over the run (no drift, no instability), and the peaks (stance gravity load over the
    // cuff stiffness plus the dynamic lag) stay below 0.3 rad.
    const double rms = std::sqrt((sum_sq_error[0] + sum_sq_error[1]) / samples);
    EXPECT_LT(rms, 0.1) << to_string(terrain);
    EXPECT_LT(sum_sq_error[1], 1.5 * sum_sq_error[0]) << to_string(terrain);
    EXPECT_LT(max_error, 0.3) << to_string(terrain);
    // In swing the exo moves like its pilot: the same kinetic energy within a factor 2 (a leg
    // left behind or an energy blow-up breaks this).
    EXPECT_GT(exo_energy / pilot_energy, 0.5) << to_string(terrain);
    EXPECT_LT(exo_energy / pilot_energy, 2.0) << to_string(terrain);
  }
}

TEST(HualexPlant, PilotFollowsTheDataShapeWithVariabilityAndSpeedChange) {
  Fixture f;
  HualexPilotConfig config;
  config.speed_change_time_s = 10.0;
  config.speed_change_factor = 1.2;
  const HualexPilot pilot(f.data, f.pilot, config, 30.0);
  const auto& cycle = f.data.cycle(gait::WalkingEnvironment::flat);
  const double data_min = *std::min_element(cycle.knee_rad.begin(), cycle.knee_rad.end());
  const double data_max = *std::max_element(cycle.knee_rad.begin(), cycle.knee_rad.end());
  double knee_min = 1e9, knee_max = -1e9;
  for (double t = 0; t < 30.0; t += 0.002) {
    const auto m = pilot.leg(1, t);
    knee_min = std::min(knee_min, m.knee_rad);
    knee_max = std::max(knee_max, m.knee_rad);
  }
  const double range = data_max - data_min;
  EXPECT_NEAR(knee_max - knee_min, range, 0.25 * range);
  // Faster after the change (Froude-scaled base frequency for a 170 cm pilot ~0.95 Hz).
  EXPECT_NEAR(pilot.nominal_frequency_hz(25.0) / pilot.nominal_frequency_hz(5.0), 1.2, 1e-12);
  EXPECT_GT(pilot.walking_speed_m_s(25.0), pilot.walking_speed_m_s(5.0));
  // Velocity is the derivative of the angle (checks the interpolation and amplitude blending).
  for (double t = 1.0; t < 3.0; t += 0.137) {
    const double h = 1e-5;
    const double numeric = (pilot.leg(0, t + h).hip_rad - pilot.leg(0, t - h).hip_rad) / (2 * h);
    EXPECT_NEAR(pilot.leg(0, t).hip_rate_rad_s, numeric, 2e-3 + 1e-3 * std::abs(numeric));
  }
  // Legs half a stride apart.
  EXPECT_NEAR(std::fmod(pilot.leg(1, 2.0).gait_progress - pilot.leg(0, 2.0).gait_progress + 1.0, 1.0),
              0.5, 1e-9);
}

TEST(HualexPlant, SensorsReflectContactAndMotion) {
  Fixture f;
  HualexPlantConfig config;
  config.max_duration_s = 6.0;
  HualexPlant plant(f.identified, f.pilot, f.data, config);
  double stance_heel = 0.0, swing_heel = 0.0, vertical_sum = 0.0;
  int stance_n = 0, swing_n = 0;
  for (int k = 0; k < 5000; ++k) {
    plant.step({0.0, 0.0, 0.0, 0.0}, 0.001);
    const auto& r = plant.sense();
    const auto& left = plant.truth(0).pilot;
    const double foot = r.plantar_counts[0] + r.plantar_counts[1];
    if (left.stance && left.stance_progress > 0.2 && left.stance_progress < 0.6) {
      stance_heel += foot;
      ++stance_n;
    } else if (!left.stance) {
      swing_heel += foot;
      ++swing_n;
    }
    vertical_sum += r.imu_acceleration_m_s2[2];
    for (int j = 0; j < 4; ++j)
      EXPECT_LT(r.encoder_ticks[static_cast<size_t>(j)], 1 << 19);  // 19-bit
  }
  EXPECT_GT(stance_heel / stance_n, swing_heel / swing_n + 1000.0);  // loaded foot: many counts
  EXPECT_NEAR(vertical_sum / 5000.0, 9.81, 0.1);  // the accelerometer's mean is gravity
}

TEST(HualexPlant, EncodersReadTheJointsAtTheConfiguredResolution) {
  Fixture f;
  for (const int bits : {17, 20}) {
    HualexPlantConfig config;
    config.max_duration_s = 2.0;
    config.encoder_bits = bits;
    HualexPlant plant(f.identified, f.pilot, f.data, config);
    for (int k = 0; k < 500; ++k) {
      plant.step({0.0, 0.0, 0.0, 0.0}, 0.001);
      const auto& r = plant.sense();
      for (int leg = 0; leg < 2; ++leg) {
        const auto& t = plant.truth(leg);
        ASSERT_EQ(r.encoder_ticks[static_cast<size_t>(2 * leg)],
                  estimation::angle_to_ticks(t.exo_hip_rad, bits));
        ASSERT_EQ(r.encoder_ticks[static_cast<size_t>(2 * leg + 1)],
                  estimation::angle_to_ticks(t.exo_knee_rad, bits));
      }
    }
  }
  HualexPlantConfig bad;
  for (const int bits : {9, 25}) {
    bad.encoder_bits = bits;
    EXPECT_THROW(HualexPlant(f.identified, f.pilot, f.data, bad), std::invalid_argument) << bits;
  }
}

}  // namespace
}  // namespace exo::sim
