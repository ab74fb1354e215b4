#include "learning/convergence.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace exo::learning {

std::vector<double> trailing_moving_average(const std::vector<LossSample>& series, double window_s) {
  if (!(window_s > 0.0)) {
    throw std::invalid_argument("trailing_moving_average: window_s must be positive");
  }
  std::vector<double> average(series.size(), std::numeric_limits<double>::quiet_NaN());
  if (series.empty()) {
    return average;
  }
  // Prefix sums in long double: the difference of two large sums stays accurate over long runs.
  std::vector<long double> prefix(series.size() + 1, 0.0L);
  for (std::size_t i = 0; i < series.size(); ++i) {
    prefix[i + 1] = prefix[i] + series[i].value;
  }
  const double start = series.front().time_s;
  std::size_t first = 0;  // first sample inside the window (t_i - window_s, t_i]
  for (std::size_t i = 0; i < series.size(); ++i) {
    while (series[first].time_s <= series[i].time_s - window_s) {
      ++first;
    }
    if (series[i].time_s >= start + window_s) {
      average[i] = static_cast<double>((prefix[i + 1] - prefix[first]) / static_cast<long double>(i + 1 - first));
    }
  }
  return average;
}

std::optional<double> convergence_time_s(const std::vector<LossSample>& series, const ConvergenceCriterion& criterion) {
  if (!(criterion.window_s > 0.0) || !(criterion.tolerance_fraction >= 0.0) || !(criterion.min_hold_s >= 0.0)) {
    throw std::invalid_argument("convergence_time_s: need window_s > 0, tolerance_fraction >= 0, min_hold_s >= 0");
  }
  if (series.empty()) {
    return std::nullopt;
  }
  for (std::size_t i = 0; i < series.size(); ++i) {
    if (!std::isfinite(series[i].time_s) || !std::isfinite(series[i].value) ||
        (i > 0 && series[i].time_s < series[i - 1].time_s)) {
      return std::nullopt;
    }
  }
  const std::vector<double> average = trailing_moving_average(series, criterion.window_s);
  const double final_value = average.back();
  if (std::isnan(final_value)) {
    return std::nullopt;  // shorter than one window
  }
  double reference = std::abs(final_value);
  if (criterion.band == ConvergenceBand::kExcursion) {
    reference = 0.0;
    for (const double a : average) {
      if (!std::isnan(a)) reference = std::max(reference, std::abs(a - final_value));
    }
  }
  const double band = criterion.tolerance_fraction * reference;
  // Walk back from the end while the moving average is inside the band.
  std::size_t earliest = average.size() - 1;
  while (earliest > 0 && !std::isnan(average[earliest - 1]) && std::abs(average[earliest - 1] - final_value) <= band) {
    --earliest;
  }
  const double converged_at = series[earliest].time_s;
  if (series.back().time_s - converged_at < criterion.min_hold_s) {
    return std::nullopt;
  }
  return converged_at;
}

}  // namespace exo::learning
