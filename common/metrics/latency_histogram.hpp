#pragma once
// The end-to-end latency histogram the gateway keeps and the monitor reads (GatewayStatus):
// kLatencyBins bins of kLatencyBinWidth_ns from 0, the last bin open-ended. Fixed size so the
// gateway's bus thread fills it without allocating; 10 us resolution up to 5 ms.
#include <array>
#include <cstddef>
#include <cstdint>

namespace exo::metrics {

constexpr std::size_t kLatencyBins = 500;
constexpr std::uint64_t kLatencyBinWidth_ns = 10'000;
using LatencyHistogram = std::array<std::uint32_t, kLatencyBins>;

// The bin of a latency (the last one for everything beyond the range).
constexpr std::size_t latency_bin(std::uint64_t latency_ns) noexcept {
  const std::uint64_t bin = latency_ns / kLatencyBinWidth_ns;
  return bin < kLatencyBins ? static_cast<std::size_t>(bin) : kLatencyBins - 1;
}

// Quantile q (0..1) in nanoseconds: the centre of the smallest bin whose cumulative count reaches
// q of the total; `max_ns` when that is the open-ended last bin. 0 for an empty histogram.
double latency_quantile_ns(const LatencyHistogram& histogram, double q, std::uint64_t max_ns) noexcept;

std::uint64_t latency_samples(const LatencyHistogram& histogram) noexcept;

}  // namespace exo::metrics
