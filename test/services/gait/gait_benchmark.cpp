// Cost of one gait-classifier step (reported by `deploy/exo bench`, never asserted): GaitCore on
// the four plantar cells of a SensorFrame, a synthetic 1.1 s stride (stance 62 %), right leg
// half a stride behind; heel strikes and toe-offs happen at the walking rate, as in the demo.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "gait_core.hpp"

namespace exo::gait {
namespace {

constexpr std::size_t kStrideSamples = 1100;
constexpr double kStanceFraction = 0.62;

void BM_GaitClassifierStep(benchmark::State& state) {
  GaitCore core;
  std::vector<PlantarSample> stride(kStrideSamples);
  for (std::size_t k = 0; k < kStrideSamples; ++k) {
    for (std::size_t leg = 0; leg < 2; ++leg) {
      const double progress =
          static_cast<double>((k + leg * kStrideSamples / 2) % kStrideSamples) / kStrideSamples;
      const double ripple =
          3.0 * std::sin(0.037 * static_cast<double>(k) + static_cast<double>(leg));
      double heel = 40.0 + ripple, toe = 40.0 + ripple;
      if (progress < kStanceFraction) {
        const double within = progress / kStanceFraction;
        if (within < 0.7) heel += 900.0;
        if (within > 0.2) toe += 700.0;
      }
      stride[k].pressure[2 * leg] = heel;
      stride[k].pressure[2 * leg + 1] = toe;
    }
  }
  std::uint64_t k = 0;
  for (auto _ : state) {
    PlantarSample& s = stride[k % kStrideSamples];
    s.sample_index = k++;
    benchmark::DoNotOptimize(core.step(s).left_progress);
  }
  state.counters["strides"] = static_cast<double>(core.counters().left_strides);
}
BENCHMARK(BM_GaitClassifierStep)->Unit(benchmark::kNanosecond);

}  // namespace
}  // namespace exo::gait

BENCHMARK_MAIN();
