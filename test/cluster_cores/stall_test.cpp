// Stalls of the simulated cluster's components, reproduced deterministically with the real cores
// (cluster_cores.hpp), and the safety property that must survive them: a stall of 10-100 ms of
// the gateway, the estimator, the nodes, the controller, the classifier or the whole machine
// latches no safety fault while the pilot walks normally, and a real over-velocity still does.
//
// What a stall did before the estimator's fix (measured here, 8 stalls per run, gains alpha 8,
// P 200, D 8, a corner the learner visited while its P bound was 200): the gateway reads its
// backlog in one pass and its 8-sample queue keeps the oldest, so the estimator gets those and then
// a gap (42 samples for a 50 ms stall); a stopped estimator keeps only the newest frame. Through
// the gap it predicted, then (a) the steady-state gain turned the extrapolation error into an
// estimated velocity of 16-120 rad/s and an acceleration of 1e4-5e4 rad/s^2 (SAC demanded up
// to 1.2e5 N m; the supervisor's torque and rate limits kept the applied torque at +-52 N m per
// ms), and (b) where the extrapolation was more than max_step_rad (0.2 rad) off the first reading,
// that joint's filter rejected every reading from then on: its velocity estimate ramped with the
// last acceleration estimate, crossed 1.5 x 15 rad/s, and the velocity fault latched for the rest
// of the run (43 % of the commands disabled in a 19.5 s run) while the exo's true velocity never
// exceeded 10.3 rad/s.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <ostream>
#include <string>

#include "cluster_cores.hpp"

namespace exo::test {
namespace {

constexpr double kVelocityFaultLimit = 1.5 * 15.0;  // controller.yaml: 1.5 x velocity_limit_rad_s
constexpr int kFaultPersistenceSamples = 20;        // SafetyLimits::fault_persistence_samples
constexpr double kWarmUp_s = 6.0;  // boot, the classifier's stride period, the DMP prediction

const hualex::HualexAssets& assets() {
  static const hualex::HualexAssets a =
      hualex::HualexAssets::load(std::string(EXO_SOURCE_DIR) + "/deploy");
  return a;
}

// Eight stalls of one component, 1.637 s apart (different gait phases), from the warm-up on.
std::vector<Stall> stalls_of(StalledComponent component, double duration_s) {
  std::vector<Stall> stalls;
  for (int i = 0; i < 8; ++i) stalls.push_back({component, kWarmUp_s + 1.637 * i, duration_s});
  return stalls;
}
constexpr double kRunWithStalls_s = kWarmUp_s + 8 * 1.637 + 0.5;

struct RunSummary {
  std::uint64_t fault_samples = 0;
  double fastest_exo = 0.0;             // rad/s, the plant's truth
  double fastest_estimate = 0.0;        // rad/s, what the controller saw
  double largest_acceleration = 0.0;    // rad/s^2, what the controller saw
  double largest_sac = 0.0;             // N m, SAC's demand before the supervisor's limits
  double largest_velocity_error = 0.0;  // |estimate - truth of the estimate's sample|, rad/s
};

RunSummary summarise(const ClusterCoresResult& r) {
  std::map<std::uint64_t, std::array<double, 4>> truth_of_sample;
  for (const auto& s : r.trace) truth_of_sample[s.node_sample] = s.exo_velocity;
  RunSummary out;
  for (const auto& s : r.trace) {
    if (s.time_s < kWarmUp_s) continue;
    if (s.mode == controller::SafetyMode::kFault) ++out.fault_samples;
    const auto truth = truth_of_sample.find(s.estimate_sample);
    for (std::size_t j = 0; j < 4; ++j) {
      out.fastest_exo = std::max(out.fastest_exo, std::abs(s.exo_velocity[j]));
      out.fastest_estimate = std::max(out.fastest_estimate, std::abs(s.estimated_velocity[j]));
      out.largest_acceleration =
          std::max(out.largest_acceleration, std::abs(s.estimated_acceleration[j]));
      out.largest_sac = std::max(out.largest_sac, std::abs(s.sac_torque[j]));
      if (truth != truth_of_sample.end()) {
        out.largest_velocity_error = std::max(out.largest_velocity_error,
                                              std::abs(s.estimated_velocity[j] - truth->second[j]));
      }
    }
  }
  return out;
}

struct StallCase {
  StalledComponent component;
  double duration_ms;
};

void PrintTo(const StallCase& c, std::ostream* out) {
  *out << to_string(c.component) << " " << c.duration_ms << " ms";
}

class ClusterCoresStall : public ::testing::TestWithParam<StallCase> {};

// The same walk without a stall: what the gait itself gives (per gains).
const RunSummary& walk_without_stall(const control::MultiControllerGains& gains) {
  static std::map<std::array<double, 3>, RunSummary> runs;
  const std::array<double, 3> key{gains.alpha, gains.p, gains.d};
  auto it = runs.find(key);
  if (it == runs.end()) {
    ClusterCoresConfig config;
    config.gains = gains;
    it = runs.emplace(key, summarise(run_cluster_cores(assets(), config, kRunWithStalls_s))).first;
  }
  return it->second;
}

TEST_P(ClusterCoresStall, LatchesNoFaultWhileThePilotWalksNormally) {
  const StallCase c = GetParam();
  // The frozen initial actor of the demo runs measured while the learner's P bound was 200 (its
  // mid-range), and that box's corner: stiffer than the learner can choose now (P <= 100).
  for (const control::MultiControllerGains gains :
       {control::MultiControllerGains{4.5, 100.0, 4.0},
        control::MultiControllerGains{8.0, 200.0, 8.0}}) {
    ClusterCoresConfig config;
    config.gains = gains;
    config.stalls = stalls_of(c.component, c.duration_ms * 1e-3);
    const ClusterCoresResult r = run_cluster_cores(assets(), config, kRunWithStalls_s);
    const RunSummary s = summarise(r);
    const RunSummary& calm = walk_without_stall(gains);
    std::printf(
        "%s stalled 8 x %.0f ms, alpha %.1f P %.0f D %.0f: fault samples %llu, disabled "
        "commands %llu of %llu; fastest exo joint %.1f rad/s; the controller saw at most "
        "%.1f rad/s, %.0f rad/s^2, SAC %.0f N m (without stalls %.1f, %.0f, %.0f), velocity "
        "error up to %.2f rad/s; estimator: %llu samples skipped, %llu long gaps, %llu "
        "readings rejected\n",
        to_string(c.component), c.duration_ms, gains.alpha, gains.p, gains.d,
        static_cast<unsigned long long>(s.fault_samples),
        static_cast<unsigned long long>(r.disabled_commands),
        static_cast<unsigned long long>(r.commands), s.fastest_exo, s.fastest_estimate,
        s.largest_acceleration, s.largest_sac, calm.fastest_estimate, calm.largest_acceleration,
        calm.largest_sac, s.largest_velocity_error,
        static_cast<unsigned long long>(r.estimator_skipped_samples),
        static_cast<unsigned long long>(r.estimator_long_gaps),
        static_cast<unsigned long long>(r.estimator_rejected_readings));
    ASSERT_FALSE(r.plant_diverged);
    // The premise: the pilot's motion is normal (the fault limit is far away).
    ASSERT_LT(s.fastest_exo, 0.6 * kVelocityFaultLimit);
    EXPECT_EQ(s.fault_samples, 0U);
    // What the controller saw after a stall is what the walk gives: no velocity near the fault
    // limit, no acceleration spike for SAC to feed back (before the fix: 31-1100 rad/s,
    // 1.3e4-5.4e4 rad/s^2, SAC demands of 4e3-1.2e5 N m).
    EXPECT_LT(s.fastest_estimate, 0.6 * kVelocityFaultLimit);
    EXPECT_LT(s.largest_acceleration, 2.0 * calm.largest_acceleration);
    EXPECT_LT(s.largest_sac, 2.0 * calm.largest_sac);
    // Commands go on: disabled only while a stall lasts (the controller's 20 ms state timeout,
    // the classifier's 20 ms gait timeout), not for a latched fault's 500 ms and more.
    EXPECT_LT(static_cast<double>(r.disabled_commands), 8.0 * (c.duration_ms + 10.0));
  }
}

INSTANTIATE_TEST_SUITE_P(
    Stalls, ClusterCoresStall,
    ::testing::Values(
        StallCase{StalledComponent::kGateway, 10}, StallCase{StalledComponent::kGateway, 20},
        StallCase{StalledComponent::kGateway, 30}, StallCase{StalledComponent::kGateway, 50},
        StallCase{StalledComponent::kGateway, 100}, StallCase{StalledComponent::kEstimator, 30},
        StallCase{StalledComponent::kEstimator, 50}, StallCase{StalledComponent::kEstimator, 100},
        StallCase{StalledComponent::kMachine, 50}, StallCase{StalledComponent::kNodes, 50},
        StallCase{StalledComponent::kController, 50}, StallCase{StalledComponent::kGait, 50}),
    [](const ::testing::TestParamInfo<StallCase>& param) {
      return std::string(to_string(param.param.component)) + "_" +
             std::to_string(static_cast<int>(param.param.duration_ms)) + "ms";
    });

// The other half of the safety property: a real over-velocity (a runaway torque of 600 N m on the
// left knee for 150 ms, ~26 rad/s within 20 ms) latches a fault within the fault persistence (20
// samples) plus the chain's delay of the first sample beyond the limit the estimator sees:
// without a stall (the velocity fault), and with the runaway starting inside a 50 ms estimator
// or gateway stall, where the estimator restarts or reacquires its filter on the readings after
// the gap (the knee is then beyond its range too, and the range check comes first).
TEST(ClusterCoresStallSafety, ARealOverVelocityStillLatchesAFault) {
  struct Case {
    const char* name;
    std::vector<Stall> stalls;
  };
  const double runaway_at = 7.0;
  for (const Case& c :
       {Case{"no stall", {}},
        Case{"estimator stalled", {{StalledComponent::kEstimator, runaway_at + 0.005, 0.05}}},
        Case{"gateway stalled", {{StalledComponent::kGateway, runaway_at + 0.005, 0.05}}}}) {
    SCOPED_TRACE(c.name);
    ClusterCoresConfig config;
    config.stalls = c.stalls;
    config.runaways.push_back({1, runaway_at, 0.15, 600.0});
    const ClusterCoresResult r = run_cluster_cores(assets(), config, runaway_at + 1.0);
    ASSERT_FALSE(r.plant_diverged);
    double beyond_from = -1.0, fault_from = -1.0, fault_until = -1.0;
    int beyond_samples = 0;
    // The first run of samples beyond the limit long enough for the supervisor's persistence (20
    // in a row): with the 19-bit encoders the estimate follows the knee within ~0.1 rad/s, so a
    // shorter excursion (the runaway's first, ~19 ms before the knee nears its stop) does not
    // fault, as it should not; the release's does.
    double long_run_from = -1.0, run_from = -1.0;
    int run = 0;
    controller::SafetyReason reason = controller::SafetyReason::kNone;
    for (const auto& s : r.trace) {
      if (s.time_s < runaway_at) continue;
      if (std::abs(s.exo_velocity[1]) > kVelocityFaultLimit) {
        if (beyond_from < 0) beyond_from = s.time_s;
        ++beyond_samples;
        if (run++ == 0) run_from = s.time_s;
        if (run == kFaultPersistenceSamples && long_run_from < 0) long_run_from = run_from;
      } else {
        run = 0;
      }
      if (s.mode == controller::SafetyMode::kFault) {
        if (fault_from < 0) {
          fault_from = s.time_s;
          reason = s.reason;
        }
        fault_until = s.time_s;
      }
    }
    // The premise: the knee really was beyond the fault limit for longer than the persistence.
    ASSERT_GE(long_run_from, 0.0) << "the runaway did not over-speed the knee for "
                                  << kFaultPersistenceSamples << " samples in a row";
    ASSERT_GE(fault_from, 0.0) << "no fault for a real over-velocity";
    // Without a stall the fault is due once the knee has been beyond the limit for the
    // persistence. With one, the estimator sees the knee from the end of the stall on, already
    // beyond its range (no persistence for that check).
    double seen_from = c.stalls.empty() ? long_run_from : beyond_from;
    for (const auto& st : c.stalls) seen_from = std::max(seen_from, st.start_s + st.duration_s);
    std::printf(
        "%s: knee beyond %.1f rad/s from %.3f s (%d samples), fault (%s) from %.3f s (%.0f "
        "ms after the estimator could see it) until %.3f s\n",
        c.name, kVelocityFaultLimit, beyond_from, beyond_samples, controller::to_string(reason),
        fault_from, (fault_from - seen_from) * 1e3, fault_until);
    EXPECT_LE(fault_from - seen_from, 0.025);
    if (c.stalls.empty()) {
      EXPECT_EQ(reason, controller::SafetyReason::kJointVelocity);
    } else {
      EXPECT_TRUE(reason == controller::SafetyReason::kJointVelocity ||
                  reason == controller::SafetyReason::kJointRange);
    }
    // Latched: at least the fault's clear time (500 good samples; the run ends 1 s after).
    EXPECT_GE(fault_until - fault_from, 0.5);
  }
}

}  // namespace
}  // namespace exo::test
