#pragma once

#include <optional>
#include <vector>

namespace exo::learning {

struct LossSample {
  double time_s;
  double value;
};

// What the tolerance is a fraction of.
enum class ConvergenceBand {
  // |final value|: the loss has settled to within a few per cent of itself. The band depends on
  // the loss's offset: an actor loss (-Q) near zero gets a band near zero.
  kFinalValue,
  // the largest distance of the moving average from its final value over the series: the
  // settling time of control engineering (a step response "settles" once it stays within 5 % of
  // the change it made). Independent of the loss's offset and scale.
  kExcursion,
};

// "Converged" (DESIGN.md): the loss's moving average stays within a band around its final value
// from time T onward.
//  - moving average at sample i: the mean of all samples with time in (t_i - window_s, t_i]; it is
//    defined only once a full window of history exists (t_i >= t_0 + window_s);
//  - final value: the moving average at the last sample, i.e. the mean over the last window_s;
//  - band: tolerance_fraction * |final| (kFinalValue) or tolerance_fraction * max_i |average_i -
//    final| over the defined averages (kExcursion);
//  - T is the earliest sample time (among those with a defined moving average) such that every
//    moving average from T to the end is within the band of the final value;
//  - the result is nullopt if the series is unsorted, non-finite, shorter than window_s, or if the
//    loss held for less than min_hold_s before the series ended (a curve still moving at the end of
//    the run has not converged).
struct ConvergenceCriterion {
  double window_s = 2.0;
  double tolerance_fraction = 0.05;
  double min_hold_s = 2.0;
  ConvergenceBand band = ConvergenceBand::kFinalValue;
};

std::optional<double> convergence_time_s(const std::vector<LossSample>& series,
                                         const ConvergenceCriterion& criterion = {});

// The trailing moving average used above, one value per sample (NaN where the window is not yet
// full), e.g. for plotting the learning curves.
std::vector<double> trailing_moving_average(const std::vector<LossSample>& series, double window_s);

}  // namespace exo::learning
