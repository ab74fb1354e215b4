// OneDofNodePlant must reproduce the in-process run's plant, pilot and encoder exactly, so a
// lock-step run over the bus can equal run_one_dof bit for bit.
#include "nodes/one_dof_node_plant.hpp"

#include <gtest/gtest.h>

#include "estimation/absolute_encoder.hpp"
#include "one_dof_simulation.hpp"

namespace exo::sim {
namespace {

void expect_same_trajectory(const OneDofScenario& scenario) {
  const OneDofRunResult run = run_one_dof(scenario, nullptr, true);
  ASSERT_EQ(run.trace.size(), run.steps);
  ASSERT_GT(run.steps, 100U);

  OneDofNodePlantConfig config;
  config.identified = scenario.identified;
  config.model_error = scenario.model_error;
  config.pilot = scenario.pilot;
  OneDofNodePlant plant(config);
  for (std::size_t k = 0; k < run.trace.size(); ++k) {
    const OneDofTraceSample& in_process = run.trace[k];
    // Sample k, before the step: the same state, pilot, interaction torque and encoder reading.
    ASSERT_EQ(plant.time_s(), in_process.time_s) << "step " << k;
    ASSERT_EQ(plant.state().position, in_process.exo_position) << "step " << k;
    ASSERT_EQ(plant.state().velocity, in_process.exo_velocity) << "step " << k;
    const NodeTruth truth = plant.truth();
    ASSERT_EQ(truth.pilot_position[0], in_process.pilot_position) << "step " << k;
    ASSERT_EQ(truth.pilot_velocity[0], in_process.pilot_velocity) << "step " << k;
    ASSERT_EQ(truth.interaction_torque[0], in_process.interaction_torque) << "step " << k;
    ASSERT_EQ(plant.sense().encoder_ticks[0], estimation::angle_to_ticks(in_process.exo_position));
    plant.step({in_process.actuator_torque, 99.0, 99.0, 99.0}, scenario.control_period_s);
  }
  EXPECT_EQ(plant.steps(), run.steps);
  EXPECT_FALSE(plant.diverged());
}

TEST(OneDofNodePlant, EqualsRunOneDofBitForBitWithTheSameTorques) {
  OneDofScenario scenario;
  scenario.duration_s = 3.0;
  expect_same_trajectory(scenario);
}

TEST(OneDofNodePlant, EqualsRunOneDofWithModelErrorAndVariablePilot) {
  OneDofScenario scenario;
  scenario.duration_s = 3.0;
  scenario.model_error = 0.2;
  scenario.pilot.pattern = PilotPattern::kVariable;
  scenario.pilot.seed = 7;
  scenario.command_resolution_nm = 0.05;  // a rounded torque (the CAN frames carry 0.01 N m)
  expect_same_trajectory(scenario);
}

TEST(OneDofNodePlant, SensesGravityOnTheImuAndNoPlantarLoad) {
  OneDofNodePlant plant(OneDofNodePlantConfig{});
  const NodeSensorReadings readings = plant.sense();
  EXPECT_EQ(plant.joint_count(), 1);
  EXPECT_DOUBLE_EQ(readings.imu_acceleration_m_s2[2], 9.81);
  for (const auto counts : readings.plantar_counts) EXPECT_EQ(counts, 0);
}

TEST(OneDofNodePlant, RejectsAChangingPeriodAndBadParameters) {
  OneDofNodePlant plant(OneDofNodePlantConfig{});
  plant.step({0, 0, 0, 0}, 0.001);
  EXPECT_THROW(plant.step({0, 0, 0, 0}, 0.002), std::invalid_argument);
  OneDofNodePlantConfig bad;
  bad.identified.inertia_kg_m2 = -1.0;
  EXPECT_THROW(OneDofNodePlant{bad}, std::invalid_argument);
  bad = OneDofNodePlantConfig{};
  bad.pilot.amplitude_rad = 3.0;
  EXPECT_THROW(OneDofNodePlant{bad}, std::invalid_argument);
}

TEST(OneDofNodePlant, FlagsDivergenceAndFreezes) {
  OneDofNodePlant plant(OneDofNodePlantConfig{});
  for (int k = 0; k < 2000 && !plant.diverged(); ++k) plant.step({1000.0, 0, 0, 0}, 0.001);
  ASSERT_TRUE(plant.diverged()) << "1000 N m beats the 120 N m/rad cuff beyond pi";
  const double frozen = plant.state().position;
  plant.step({1000.0, 0, 0, 0}, 0.001);
  EXPECT_EQ(plant.state().position, frozen);
}

}  // namespace
}  // namespace exo::sim
