#include "metrics/latency_histogram.hpp"

namespace exo::metrics {

std::uint64_t latency_samples(const LatencyHistogram& histogram) noexcept {
  std::uint64_t total = 0;
  for (const std::uint32_t count : histogram) total += count;
  return total;
}

double latency_quantile_ns(const LatencyHistogram& histogram, double q, std::uint64_t max_ns) noexcept {
  const std::uint64_t total = latency_samples(histogram);
  if (total == 0) return 0.0;
  const double wanted = q * static_cast<double>(total);
  std::uint64_t cumulative = 0;
  for (std::size_t bin = 0; bin < kLatencyBins; ++bin) {
    cumulative += histogram[bin];
    if (histogram[bin] != 0 && static_cast<double>(cumulative) >= wanted) {
      if (bin == kLatencyBins - 1) return static_cast<double>(max_ns);
      return (static_cast<double>(bin) + 0.5) * static_cast<double>(kLatencyBinWidth_ns);
    }
  }
  return static_cast<double>(max_ns);
}

}  // namespace exo::metrics
