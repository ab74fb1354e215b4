// MonitorCore and its report on synthetic inputs with known answers: nMSE overall and per half,
// repeated samples, controller timing, bus load, topic gaps, the summary.json content and the
// files of a run directory.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "monitor_core.hpp"
#include "monitor_report.hpp"

namespace exo::monitor {
namespace {

constexpr double kPi = 3.141592653589793;

// Pilot: a 1 Hz sine of amplitude a_j; exo: the pilot minus a constant offset that is e1 in the
// first 1000 samples and e2 in the next 1000. Then MSE = e^2 and var(pilot) = a^2 / 2 over whole
// periods, so nMSE = 2 e^2 / a^2 exactly enough to test to 1e-9 relative.
SimTruthSample truth_at(std::uint64_t index, double e1, double e2) {
  SimTruthSample s;
  s.joint_count = 4;
  s.sample_index = index;
  const double t = 0.001 * static_cast<double>(index);
  const double error = index < 1000 ? e1 : e2;
  for (std::size_t j = 0; j < 4; ++j) {
    const double amplitude = 0.2 * static_cast<double>(j + 1);
    s.pilot_position_rad[j] = amplitude * std::sin(2 * kPi * t);
    s.exo_position_rad[j] = s.pilot_position_rad[j] - error;
    s.interaction_torque_nm[j] = 3.0 * static_cast<double>(j + 1);  // RMS = itself
  }
  return s;
}

MonitorCore core_with_truth(double e1, double e2) {
  MonitorCore core(MonitorConfig{});
  for (std::uint64_t k = 0; k < 2000; ++k) core.add_sim_truth(truth_at(k, e1, e2));
  return core;
}

TEST(MonitorCore, JointNames) {
  EXPECT_EQ(joint_names(4), (std::vector<std::string>{"left_hip", "left_knee", "right_hip",
                                                      "right_knee"}));
  EXPECT_EQ(joint_names(1), (std::vector<std::string>{"rig_joint"}));
  EXPECT_THROW(joint_names(2), std::invalid_argument);
}

TEST(MonitorCore, NmseOverallAndPerHalf) {
  const double e1 = 0.02, e2 = 0.005;
  MonitorCore core = core_with_truth(e1, e2);
  for (std::size_t j = 0; j < 4; ++j) {
    const double a = 0.2 * static_cast<double>(j + 1);
    const double var = a * a / 2;
    EXPECT_NEAR(core.first_half(j).nmse(), e1 * e1 / var, 1e-9 * e1 * e1 / var) << j;
    EXPECT_NEAR(core.second_half(j).nmse(), e2 * e2 / var, 1e-9 * e2 * e2 / var) << j;
    const double overall = (e1 * e1 + e2 * e2) / 2 / var;
    EXPECT_NEAR(core.tracking(j).nmse, overall, 1e-9 * overall) << j;
    EXPECT_NEAR(core.tracking(j).mse_rad2, (e1 * e1 + e2 * e2) / 2, 1e-12);
    EXPECT_NEAR(core.tracking(j).rms_interaction_torque_nm, 3.0 * static_cast<double>(j + 1), 1e-12);
    EXPECT_EQ(core.first_half(j).samples, 1000U);
    EXPECT_EQ(core.second_half(j).samples, 1000U);
  }
}

TEST(MonitorCore, MergedBlocksEqualTheStreamingMetrics) {
  // Halves whose split is not on a nice boundary still add up to the whole.
  MonitorCore core(MonitorConfig{});
  for (std::uint64_t k = 37; k < 1737; ++k) core.add_sim_truth(truth_at(k, 0.01, 0.03));
  for (std::size_t j = 0; j < 4; ++j) {
    TrackingMoments all = core.first_half(j);
    all.merge(core.second_half(j));
    EXPECT_EQ(all.samples, core.tracking(j).samples);
    EXPECT_NEAR(all.nmse(), core.tracking(j).nmse, 1e-12);
    EXPECT_NEAR(all.mse(), core.tracking(j).mse_rad2, 1e-15);
  }
}

TEST(MonitorCore, RepeatedAndLateSamplesAreCountedNotScored) {
  MonitorCore core(MonitorConfig{});
  for (std::uint64_t k = 0; k < 100; ++k) core.add_sim_truth(truth_at(k, 0.01, 0.01));
  SimTruthSample bad = truth_at(50, 5.0, 5.0);  // a late sample with a huge error
  EXPECT_FALSE(core.add_sim_truth(bad));
  EXPECT_FALSE(core.add_sim_truth(truth_at(99, 5.0, 5.0)));
  EXPECT_EQ(core.truth_repeated(), 2U);
  EXPECT_EQ(core.truth_samples(), 100U);
  EXPECT_NEAR(core.tracking(0).mse_rad2, 1e-4, 1e-12);
}

TEST(MonitorCore, DecimatedRowsAndBoundedPlotSeries) {
  MonitorConfig config;
  config.max_plot_points = 64;
  MonitorCore core(config);
  std::uint64_t rows = 0;
  for (std::uint64_t k = 0; k < 5000; ++k) rows += core.add_sim_truth(truth_at(k, 0, 0)) ? 1 : 0;
  EXPECT_EQ(rows, 500U);  // every 10th sample: 100 Hz
  EXPECT_LE(core.pilot_series(0).x().size(), 64U);
  EXPECT_GE(core.pilot_series(0).x().size(), 32U);
  EXPECT_DOUBLE_EQ(core.pilot_series(0).x().front(), 0.0);
  EXPECT_GT(core.pilot_series(0).x().back(), 4.0);  // still spans the whole run
}

TEST(MonitorCore, ControllerRateAndDeadlineMissPercent) {
  MonitorCore core(MonitorConfig{});
  EXPECT_TRUE(std::isnan(core.controller_rate_hz()));
  EXPECT_TRUE(std::isnan(core.deadline_miss_percent()));
  // 1 kHz (period 1000 us): 10 statuses 1 s apart, 5 misses per second -> 0.5 %.
  for (int i = 0; i < 10; ++i) {
    ControllerStatusSample s;
    s.time_s = i;
    s.stamp_ns = 1'000'000'000ULL * static_cast<std::uint64_t>(i + 3);
    s.loop_period_mean_us = 1000.0;
    s.deadline_misses = 100 + 5 * static_cast<std::uint64_t>(i);
    s.learned_policy = i >= 4;
    s.policy_version = i >= 4 ? static_cast<std::uint64_t>(i) : 0;
    core.add_controller_status(s);
  }
  EXPECT_DOUBLE_EQ(core.controller_rate_hz(), 1000.0);
  EXPECT_NEAR(core.deadline_miss_percent(), 0.5, 1e-9);
  EXPECT_EQ(core.policy_version_last().value(), 9U);
  EXPECT_DOUBLE_EQ(core.first_learned_policy_time_s().value(), 4.0);
  // A restarted controller (counter back to 2) adds 2 misses, not a negative number.
  ControllerStatusSample restarted;
  restarted.stamp_ns = 13'000'000'000ULL;
  restarted.loop_period_mean_us = 1000.0;
  restarted.deadline_misses = 2;
  core.add_controller_status(restarted);
  EXPECT_NEAR(core.deadline_miss_percent(), 100.0 * (45.0 + 2.0) / 10000.0, 1e-9);
  // latency.png's miss panel: misses per second between consecutive statuses (5, then the
  // restart's 2 over 1 s), one point per status after the first.
  const auto& rate = core.deadline_miss_rate_series();
  ASSERT_EQ(rate.y().size(), 10U);
  EXPECT_DOUBLE_EQ(rate.x().front(), 1.0);
  EXPECT_NEAR(rate.y().front(), 5.0, 1e-9);
  EXPECT_NEAR(rate.y().back(), 2.0, 1e-9);
}

TEST(MonitorCore, DeadlineMissesAreAShareOfTheNominalSamples) {
  // A loop at 250 Hz (4 ms periods) misses 3 of every 4 nominal samples: 75 %, not 300 %.
  MonitorCore core(MonitorConfig{});
  for (int i = 0; i < 5; ++i) {
    ControllerStatusSample s;
    s.stamp_ns = 1'000'000'000ULL * static_cast<std::uint64_t>(i + 1);
    s.loop_period_mean_us = 4000.0;
    s.deadline_misses = 750 * static_cast<std::uint64_t>(i);
    core.add_controller_status(s);
  }
  EXPECT_NEAR(core.deadline_miss_percent(), 75.0, 1e-9);
}

TEST(MonitorCore, EndToEndLatencyFromTheGatewayHistogram) {
  MonitorCore core(MonitorConfig{});
  EXPECT_TRUE(summary_json(core, 1.0)["e2e_latency_us"].is_null());
  GatewayStatusSample g;
  g.latency_histogram[30] = 900;   // 300..310 us
  g.latency_histogram[80] = 95;    // 800..810 us
  g.latency_histogram[150] = 5;    // 1.50..1.51 ms
  g.latency_max_us = 1507.0;
  g.cycles_since_first_command = 1000;
  g.cycles_without_command = 3;
  g.commands_foreign = 12;
  g.foreign_writers = 1;
  core.add_gateway_status(g);
  const auto j = summary_json(core, 1.0);
  EXPECT_DOUBLE_EQ(j["e2e_latency_us"]["median"].get<double>(), 305.0);
  EXPECT_DOUBLE_EQ(j["e2e_latency_us"]["p99"].get<double>(), 805.0);
  EXPECT_DOUBLE_EQ(j["e2e_latency_us"]["p999"].get<double>(), 1505.0);
  EXPECT_DOUBLE_EQ(j["e2e_latency_us"]["max"].get<double>(), 1507.0);
  EXPECT_EQ(j["e2e_latency_us"]["samples"].get<int>(), 1000);
  EXPECT_DOUBLE_EQ(j["cycles_without_command_percent"].get<double>(), 0.3);
  EXPECT_EQ(j["foreign_writers"]["joint_command"]["rejected"].get<int>(), 12);
  // The status series holds the interval since the previous point.
  const StatusPoint first = core.sample_status(1.0);
  EXPECT_DOUBLE_EQ(first.e2e_latency_median_us, 305.0);
  g.latency_histogram[80] += 2000;
  g.cycles_since_first_command += 2000;
  g.cycles_without_command += 20;
  core.add_gateway_status(g);
  const StatusPoint second = core.sample_status(2.0);
  EXPECT_DOUBLE_EQ(second.e2e_latency_median_us, 805.0) << "only the new commands";
  EXPECT_DOUBLE_EQ(second.cycles_without_command_percent, 1.0);
}

TEST(MonitorCore, BusLoadSnapshotsAndTopicGaps) {
  MonitorCore core(MonitorConfig{});
  for (double load : {50.0, 60.0, 70.0}) core.add_gateway_status({0.0, 0, 0, 3, load, 0xF});
  EXPECT_DOUBLE_EQ(core.mean_bus_load_percent(), 60.0);
  EXPECT_DOUBLE_EQ(core.max_bus_load_percent(), 70.0);
  core.add_policy_snapshot({1.0, 7, 1024});
  EXPECT_EQ(core.policy_version_last().value(), 7U);  // no controller status: the snapshot's
  core.set_topic_counters("joint_state", {1000, 4, 1, 0});
  core.set_topic_counters("sim_truth", {990, 10, 0, 2});
  EXPECT_EQ(core.total_messages_lost(), 14U);
  const std::string line = core.live_line(12.0);
  EXPECT_NE(line.find("t=12s"), std::string::npos) << line;
  EXPECT_NE(line.find("policy v7"), std::string::npos) << line;
  EXPECT_NE(line.find("bus 70%"), std::string::npos) << line;
  EXPECT_NE(line.find("lost 14"), std::string::npos) << line;
  EXPECT_NE(line.find("nMSE lh --"), std::string::npos) << line;
}

// Heel strikes at 200, 1200 and 2200 (the left leg entering stance from swing); the error is
// 0.01 rad and the interaction torque 2 N m in the first cycle, 0.03 rad and 5 N m in the second.
TEST(MonitorCore, RmsPerGaitCycleBetweenLeftHeelStrikes) {
  MonitorCore core(MonitorConfig{});
  core.add_gait_phase({LegPhase::kStance, LegPhase::kSwing, 50});  // unknown -> stance: no strike
  for (std::uint64_t k = 0; k < 2600; ++k) {
    SimTruthSample s = truth_at(k, 0.0, 0.0);
    const bool second = k >= 1200;
    for (std::size_t j = 0; j < 4; ++j) {
      s.exo_position_rad[j] = s.pilot_position_rad[j] - (second ? 0.03 : 0.01) * (j + 1);
      s.interaction_torque_nm[j] = (second ? 5.0 : 2.0) * (j + 1);
    }
    core.add_sim_truth(s);
    const bool stance = (k >= 200 && k < 700) || (k >= 1200 && k < 1700) || k >= 2200;
    if (k >= 100) core.add_gait_phase({stance ? LegPhase::kStance : LegPhase::kSwing,
                                       stance ? LegPhase::kSwing : LegPhase::kStance, k});
  }
  EXPECT_EQ(core.left_heel_strikes(), (std::vector<std::uint64_t>{200, 1200, 2200}));
  EXPECT_TRUE(core.cycles_from_gait());
  const std::vector<CycleRms> cycles = core.cycle_rms();
  ASSERT_EQ(cycles.size(), 2U);  // the running third cycle is left out
  EXPECT_DOUBLE_EQ(cycles[0].start_s, 0.2);
  EXPECT_DOUBLE_EQ(cycles[0].end_s, 1.2);
  EXPECT_DOUBLE_EQ(cycles[1].start_s, 1.2);
  for (std::size_t j = 0; j < 4; ++j) {
    const double n = static_cast<double>(j + 1);
    EXPECT_NEAR(cycles[0].tracking_error_rad[j], 0.01 * n, 1e-12) << j;
    EXPECT_NEAR(cycles[0].interaction_torque_nm[j], 2.0 * n, 1e-12) << j;
    EXPECT_NEAR(cycles[1].tracking_error_rad[j], 0.03 * n, 1e-12) << j;
    EXPECT_NEAR(cycles[1].interaction_torque_nm[j], 5.0 * n, 1e-12) << j;
  }
  // The band series: one point per decimated sample, stance = 1 / swing = 2 (LegPhase values).
  ASSERT_FALSE(core.left_phase_series().y().empty());
  EXPECT_DOUBLE_EQ(core.left_phase_series().y().back(), 1.0);
  EXPECT_DOUBLE_EQ(core.right_phase_series().y().back(), 2.0);
}

TEST(MonitorCore, WithoutGaitPhasesCyclesAreFixedWindows) {
  MonitorConfig config;
  config.joint_count = 1;
  MonitorCore core(config);
  for (std::uint64_t k = 0; k < 2500; ++k) {
    SimTruthSample s = truth_at(k, 0.0, 0.0);
    s.joint_count = 1;
    s.exo_position_rad[0] = s.pilot_position_rad[0] - (k < 1000 ? 0.02 : 0.04);
    core.add_sim_truth(s);
  }
  EXPECT_FALSE(core.cycles_from_gait());
  const std::vector<CycleRms> cycles = core.cycle_rms();
  ASSERT_EQ(cycles.size(), 2U);  // [0, 1000), [1000, 2000); [2000, 2500) still running
  EXPECT_NEAR(cycles[0].tracking_error_rad[0], 0.02, 1e-12);
  EXPECT_NEAR(cycles[1].tracking_error_rad[0], 0.04, 1e-12);
  EXPECT_NEAR(cycles[1].interaction_torque_nm[0], 3.0, 1e-12);
  EXPECT_TRUE(std::isnan(cycles[0].tracking_error_rad[1]));  // not a joint of this run
}

TEST(MonitorCore, GainsInForceRecentWindowAndTopicAges) {
  MonitorConfig config;
  config.recent_points = 5;
  MonitorCore core(config);
  for (std::uint64_t k = 0; k < 100; ++k) {
    JointCommandSample c;
    c.joint_count = 4;
    c.sample_index = k;
    for (std::size_t j = 0; j < 4; ++j) c.gains[j] = {1.0 + 0.01 * k, 10.0 * (j + 1), 0.5 * (j + 1)};
    core.add_joint_command(c);
    core.add_sim_truth(truth_at(k, 0.02, 0.02));
  }
  EXPECT_DOUBLE_EQ(core.last_gains(2).alpha, 1.99);
  EXPECT_DOUBLE_EQ(core.last_gains(2).p, 30.0);
  EXPECT_DOUBLE_EQ(core.last_gains(3).d, 2.0);
  EXPECT_EQ(core.alpha_series(0).x().size(), 10U);  // every tracking_decimation-th command
  EXPECT_DOUBLE_EQ(core.alpha_series(0).y().back(), 1.9);
  // gains.png: the mean per 1 s window (here one window, of the 10 decimated values 1.0 .. 1.9).
  const plot::Figure gains = gains_figure(core);
  ASSERT_EQ(gains.panels.size(), 3U);
  ASSERT_EQ(gains.panels[0].series.size(), 4U);
  ASSERT_EQ(gains.panels[0].series[0].y.size(), 1U);
  EXPECT_NEAR(gains.panels[0].series[0].y[0], 1.45, 1e-12);
  EXPECT_DOUBLE_EQ(gains.panels[0].series[0].x[0], 0.5);
  EXPECT_DOUBLE_EQ(gains.panels[1].series[2].y[0], 30.0);
  EXPECT_EQ(gains.panels[2].y_label, "D (N m s/rad)");
  ASSERT_EQ(core.recent().size(), 5U);  // bounded, oldest first
  EXPECT_DOUBLE_EQ(core.recent().front().time_s, 0.05);
  EXPECT_DOUBLE_EQ(core.recent().back().time_s, 0.09);
  EXPECT_NEAR(core.recent().back().tracking_error_rad[1], 0.02, 1e-12);
  EXPECT_DOUBLE_EQ(core.recent().back().interaction_torque_nm[1], 6.0);

  EXPECT_TRUE(std::isnan(core.topic_age_s("joint_state", 1.0)));  // never heard
  core.set_topic_counters("joint_state", {10, 0, 0, 0}, 1.0);
  core.set_topic_counters("joint_state", {10, 0, 0, 0}, 3.0);  // nothing new since 1.0
  EXPECT_DOUBLE_EQ(core.topic_age_s("joint_state", 3.5), 2.5);
  core.set_topic_counters("joint_state", {11, 0, 0, 0}, 4.0);
  EXPECT_DOUBLE_EQ(core.topic_age_s("joint_state", 4.25), 0.25);
  // The live line: RMS interaction torque rounded to 3 significant digits, with its unit.
  const std::string line = core.live_line(5.0);
  EXPECT_NE(line.find("tau_rms lh 3 lk 6 rh 9 rk 12 N m"), std::string::npos) << line;
}

TEST(MonitorReport, SummaryJsonHasTheClusterFields) {
  MonitorCore core = core_with_truth(0.02, 0.005);
  ControllerStatusSample s;
  s.stamp_ns = 1'000'000'000ULL;
  s.loop_period_mean_us = 999.9;
  core.add_controller_status(s);
  core.set_topic_counters("gait_phase", {500, 3, 0, 0});
  const nlohmann::json j = summary_json(core, 20.5);
  for (const char* key : {"duration_s", "controller_rate_hz", "deadline_miss_percent",
                          "policy_version_last", "nmse", "nmse_first_half", "nmse_second_half",
                          "bus_load_percent", "messages_lost"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_FALSE(j.contains("processes"));  // the launcher adds it
  EXPECT_DOUBLE_EQ(j["duration_s"].get<double>(), 20.5);
  EXPECT_NEAR(j["controller_rate_hz"].get<double>(), 1e6 / 999.9, 1e-9);
  EXPECT_TRUE(j["deadline_miss_percent"].is_null());  // one status spans no time
  EXPECT_TRUE(j["bus_load_percent"].is_null());       // no gateway status
  const double var_rk = 0.8 * 0.8 / 2;
  EXPECT_NEAR(j["nmse_first_half"]["right_knee"].get<double>(), 0.02 * 0.02 / var_rk, 1e-12);
  EXPECT_NEAR(j["nmse_second_half"]["right_knee"].get<double>(), 0.005 * 0.005 / var_rk, 1e-12);
  // RMS interaction torque per half (core_with_truth: a constant 3 (j + 1) N m).
  EXPECT_NEAR(j["rms_interaction_torque_nm_first_half"]["left_hip"].get<double>(), 3.0, 1e-12);
  EXPECT_NEAR(j["rms_interaction_torque_nm_second_half"]["right_knee"].get<double>(), 12.0, 1e-12);
  EXPECT_EQ(j["nmse"].size(), 4U);
  EXPECT_EQ(j["messages_lost"]["gait_phase"].get<std::uint64_t>(), 3U);
  EXPECT_EQ(j["messages_lost"].size(), monitored_topics().size());
  EXPECT_EQ(j["policy_source_last"].get<std::string>(), "default_gains");
}

// The sensor_frame readers' input checks: null until their status arrived, then the last one.
TEST(MonitorReport, SummaryJsonHasTheEstimatorAndGaitInputChecks) {
  MonitorCore core = core_with_truth(0.02, 0.005);
  nlohmann::json j = summary_json(core, 1.0);
  EXPECT_TRUE(j["estimator"].is_null());
  EXPECT_TRUE(j["gait"].is_null());

  EstimatorStatusSample e;
  e.frames_received = 100;
  e.frames_accepted = 94;
  e.frames_rejected = 6;
  e.joint_count_mismatches = 1;
  e.node_status_invalid = 2;
  e.future_stamps = 3;
  e.imu_rejected = 4;
  e.encoder_readings_rejected = 5;
  e.sensor_frames_lost = 7;
  e.last_rejection = "imu";
  e.last_rejection_sample_index = 99;
  core.add_estimator_status(e);
  e.frames_received = 200;  // a newer status replaces the older one
  core.add_estimator_status(e);
  GaitStatusSample g;
  g.frames_received = 50;
  g.frames_rejected = 9;
  g.plantar_pressure_invalid = 8;
  g.future_stamps = 1;
  g.left_strides = 3;
  g.last_rejection = "plantar_pressure";
  g.last_rejection_sample_index = 48;
  core.add_gait_status(g);

  j = summary_json(core, 1.0);
  ASSERT_TRUE(j["estimator"].is_object()) << j.dump();
  EXPECT_EQ(j["estimator"]["frames_received"].get<std::uint64_t>(), 200U);
  EXPECT_EQ(j["estimator"]["frames_accepted"].get<std::uint64_t>(), 94U);
  EXPECT_EQ(j["estimator"]["frames_rejected"].get<std::uint64_t>(), 6U);
  EXPECT_EQ(j["estimator"]["rejected"]["joint_count"].get<std::uint64_t>(), 1U);
  EXPECT_EQ(j["estimator"]["rejected"]["node_status"].get<std::uint64_t>(), 2U);
  EXPECT_EQ(j["estimator"]["rejected"]["future_stamp"].get<std::uint64_t>(), 3U);
  EXPECT_EQ(j["estimator"]["rejected"]["imu"].get<std::uint64_t>(), 4U);
  EXPECT_EQ(j["estimator"]["rejected"]["encoder_reading"].get<std::uint64_t>(), 5U);
  EXPECT_EQ(j["estimator"]["sensor_frames_lost"].get<std::uint64_t>(), 7U);
  EXPECT_EQ(j["estimator"]["last_rejection"].get<std::string>(), "imu");
  EXPECT_EQ(j["estimator"]["last_rejection_sample_index"].get<std::uint64_t>(), 99U);
  ASSERT_TRUE(j["gait"].is_object()) << j.dump();
  EXPECT_EQ(j["gait"]["frames_received"].get<std::uint64_t>(), 50U);
  EXPECT_EQ(j["gait"]["frames_rejected"].get<std::uint64_t>(), 9U);
  EXPECT_EQ(j["gait"]["rejected"]["plantar_pressure"].get<std::uint64_t>(), 8U);
  EXPECT_EQ(j["gait"]["rejected"]["future_stamp"].get<std::uint64_t>(), 1U);
  EXPECT_EQ(j["gait"]["strides"]["left"].get<std::uint64_t>(), 3U);
  EXPECT_EQ(j["gait"]["last_rejection"].get<std::string>(), "plantar_pressure");
  EXPECT_EQ(j["gait"]["last_rejection_sample_index"].get<std::uint64_t>(), 48U);
}

TEST(MonitorReport, RecorderWritesCsvPngAndSummary) {
  const std::filesystem::path dir = std::filesystem::path(EXO_BINARY_DIR) /
                                    ("monitor_report_test_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  MonitorConfig config;
  config.joint_count = 1;
  MonitorCore core(config);
  MonitorRecorder recorder(dir.string(), core);
  for (std::uint64_t k = 0; k < 1000; ++k) {
    SimTruthSample s = truth_at(k, 0.01, 0.01);
    s.joint_count = 1;
    if (core.add_sim_truth(s)) recorder.write_tracking_row(core);
  }
  recorder.write_status_row(core, core.sample_status(1.0));
  recorder.flush();
  recorder.write_plots(core);
  recorder.write_summary(core, 1.0);
  for (const char* file : {"tracking.csv", "status.csv", "tracking.png", "interaction_torque.png",
                           "learner.png", "timing.png", "summary.json", "cycle_rms.png",
                           "gains.png", "tracking_zoom.png", "latency.png"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / file)) << file;
  }
  std::ifstream csv(dir / "tracking.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "time_s,sample_index,rig_joint_pilot_rad,rig_joint_exo_rad,"
                    "rig_joint_interaction_torque_nm");
  std::size_t rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 100U);
  const auto summary = nlohmann::json::parse(std::ifstream(dir / "summary.json"));
  EXPECT_NEAR(summary["nmse"]["rig_joint"].get<double>(), 1e-4 / (0.2 * 0.2 / 2), 1e-12);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace exo::monitor
