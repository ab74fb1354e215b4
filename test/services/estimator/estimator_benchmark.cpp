// Cost of one estimator step (reported by `deploy/exo bench`, never asserted): EstimatorCore on a
// HUALEX SensorFrame, four Kalman filters on 19-bit encoder ticks plus the IMU walking speed.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "estimation/absolute_encoder.hpp"
#include "estimator_core.hpp"

namespace exo::estimator {
namespace {

void BM_EstimatorStep(benchmark::State& state) {
  EstimatorCore core(EstimatorConfig{});
  // One second of frames, replayed with an ever increasing sample index.
  std::vector<SensorSample> frames(1000);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const double t = 0.001 * static_cast<double>(k), w = 2 * 3.141592653589793;
    auto& f = frames[k];
    f.joint_count = 4;
    f.node_ok_mask = 0xF;
    for (std::size_t j = 0; j < kMaxJoints; ++j) {
      f.encoder_ticks[j] = estimation::angle_to_ticks(
          0.4 * std::sin(w * t + static_cast<double>(j)), estimation::kFeedbackTickBits);
    }
    f.imu_acceleration_mps2 = {0.3 * std::sin(w * t), 0.0, 9.81 + 0.5 * std::sin(2 * w * t)};
    f.imu_angular_rate_radps = {0.0, 0.1 * std::cos(w * t), 0.0};
  }
  std::uint64_t k = 0;
  for (auto _ : state) {
    SensorSample& f = frames[k % frames.size()];
    f.sample_index = k++;
    benchmark::DoNotOptimize(core.step(f).position_rad.data());
  }
}
BENCHMARK(BM_EstimatorStep)->Unit(benchmark::kNanosecond);

}  // namespace
}  // namespace exo::estimator

BENCHMARK_MAIN();
