#include <gtest/gtest.h>

#include <cmath>

#include "learning/convergence.hpp"
#include "learning/random.hpp"

namespace exo::learning {
namespace {

std::vector<LossSample> sampled(double duration_s, double step_s, const std::function<double(double)>& loss) {
  std::vector<LossSample> series;
  for (int i = 0; i * step_s <= duration_s + 1e-12; ++i) series.push_back({i * step_s, loss(i * step_s)});
  return series;
}

TEST(Convergence, ExponentialDecayConvergesWhereTheMovingAverageEntersTheBand) {
  // L(t) = 1 + 9 exp(-t / 2); final ~1 (the last 2 s window averages ~1.0000), so the band is
  // +-0.05 around it. The 2 s trailing mean of the excess 9 exp(-t/2) is
  // 9 * 2 / 2 * exp(-t/2) (e - 1) = 9 (e - 1) exp(-t / 2); entering the band means
  // 9 (e - 1) exp(-T / 2) = 0.05 (up to the ~5e-8 excess at the end), T = 2 ln(180 (e - 1)).
  const auto series = sampled(60.0, 0.01, [](double t) { return 1.0 + 9.0 * std::exp(-t / 2.0); });
  const std::optional<double> time = convergence_time_s(series);
  ASSERT_TRUE(time.has_value());
  const double expected = 2.0 * std::log(180.0 * (std::exp(1.0) - 1.0));
  EXPECT_NEAR(*time, expected, 0.05);
}

TEST(Convergence, StepCurveConvergesOneWindowAfterTheStep) {
  // 5 until t = 10 s, then 1: the 2 s moving average reaches 1 (+5 %) just before t = 12 s.
  const auto series = sampled(40.0, 0.01, [](double t) { return t < 10.0 ? 5.0 : 1.0; });
  const std::optional<double> time = convergence_time_s(series);
  ASSERT_TRUE(time.has_value());
  EXPECT_GT(*time, 11.9);
  EXPECT_LE(*time, 12.0 + 1e-9);
}

TEST(Convergence, NoisyPlateauAndNegativeLosses) {
  DeterministicRng rng(1);
  // Actor losses are -Q and can be of either sign; the band uses |final|.
  const auto series = sampled(60.0, 0.01, [&](double t) {
    return (t < 20.0 ? -10.0 + 0.4 * t : -2.0) + 0.2 * rng.uniform(-1.0, 1.0);
  });
  const std::optional<double> time = convergence_time_s(series);
  ASSERT_TRUE(time.has_value());
  EXPECT_GT(*time, 19.0);
  EXPECT_LT(*time, 22.5);
}

TEST(Convergence, CurvesThatNeverSettleOrAreTooShortHaveNoConvergenceTime) {
  // Still falling linearly at the end: only the very last samples are inside the band.
  EXPECT_FALSE(convergence_time_s(sampled(30.0, 0.01, [](double t) { return 100.0 - 3.0 * t; })).has_value());
  // Oscillating by +-50 % with a 10 s period never stays in a 5 % band.
  EXPECT_FALSE(convergence_time_s(sampled(60.0, 0.01, [](double t) { return 1.0 + 0.5 * std::sin(0.6283 * t); })).has_value());
  EXPECT_FALSE(convergence_time_s(sampled(1.0, 0.01, [](double) { return 1.0; })).has_value());
  EXPECT_FALSE(convergence_time_s({}).has_value());
  EXPECT_FALSE(convergence_time_s({{0.0, 1.0}, {2.0, NAN}, {5.0, 1.0}}).has_value());
}

TEST(Convergence, ConstantCurveConvergesAsSoonAsTheWindowIsFull) {
  const std::optional<double> time = convergence_time_s(sampled(10.0, 0.5, [](double) { return 3.0; }));
  ASSERT_TRUE(time.has_value());
  EXPECT_DOUBLE_EQ(*time, 2.0);
}

// The excursion band: the settling time of control engineering. For L(t) = c + 9 exp(-t / 2) the
// moving average's largest distance from the final value is at its first defined sample (t = 2 s):
// 9 (e - 1) exp(-1); 5 % of it is entered where 9 (e - 1) exp(-T / 2) = 0.05 * 9 (e - 1) exp(-1),
// T = 2 + 2 ln 20, whatever the offset c: the final-value band would move with c.
TEST(Convergence, TheExcursionBandIsASettlingTimeIndependentOfTheLossOffset) {
  ConvergenceCriterion settling;
  settling.band = ConvergenceBand::kExcursion;
  const double expected = 2.0 + 2.0 * std::log(20.0);
  for (const double offset : {0.0, 1.0, -50.0, 1000.0}) {
    const auto series =
        sampled(60.0, 0.01, [&](double t) { return offset + 9.0 * std::exp(-t / 2.0); });
    const std::optional<double> time = convergence_time_s(series, settling);
    ASSERT_TRUE(time.has_value()) << offset;
    EXPECT_NEAR(*time, expected, 0.05) << offset;
  }
  // The final-value band on the same curves: offset 1 is the first test's 2 ln(180 (e - 1)); a
  // large offset makes the band so wide that the curve "converged" when its window first filled,
  // and with no offset the band shrinks with the curve itself, which then never converges (the
  // excess falls by e^-1 per 2 s at any time): the reason for kExcursion.
  const auto at = [](double offset) {
    return convergence_time_s(
        sampled(60.0, 0.01, [&](double t) { return offset + 9.0 * std::exp(-t / 2.0); }));
  };
  ASSERT_TRUE(at(1000.0).has_value());
  EXPECT_DOUBLE_EQ(*at(1000.0), 2.0);
  EXPECT_FALSE(at(0.0).has_value());
}

TEST(Convergence, TheExcursionBandStillRejectsCurvesThatNeverSettle) {
  ConvergenceCriterion settling;
  settling.band = ConvergenceBand::kExcursion;
  // Linear to the end: inside 5 % of its travel only for the last 5 % of the time (1.4 s < 2 s
  // hold).
  EXPECT_FALSE(
      convergence_time_s(sampled(30.0, 0.01, [](double t) { return 100.0 - 3.0 * t; }), settling)
          .has_value());
  // A sustained oscillation keeps returning to its full excursion.
  EXPECT_FALSE(
      convergence_time_s(
          sampled(60.0, 0.01, [](double t) { return 1.0 + 0.5 * std::sin(0.6283 * t); }), settling)
          .has_value());
  // Stationary noise: the moving average wanders over its whole range to the end.
  DeterministicRng rng(7);
  EXPECT_FALSE(
      convergence_time_s(sampled(60.0, 0.01, [&](double) { return 2.0 + rng.uniform(-1.0, 1.0); }),
                         settling)
          .has_value());
  // A constant has no excursion: it settles as soon as its window is full, as with kFinalValue.
  const std::optional<double> constant =
      convergence_time_s(sampled(10.0, 0.5, [](double) { return 3.0; }), settling);
  ASSERT_TRUE(constant.has_value());
  EXPECT_DOUBLE_EQ(*constant, 2.0);
}

TEST(Convergence, MovingAverageIsTheTrailingWindowMean) {
  const std::vector<LossSample> series{{0.0, 1.0}, {1.0, 2.0}, {2.0, 3.0}, {3.0, 4.0}, {4.0, 5.0}};
  const std::vector<double> average = trailing_moving_average(series, 2.0);
  EXPECT_TRUE(std::isnan(average[0]));
  EXPECT_TRUE(std::isnan(average[1]));
  EXPECT_DOUBLE_EQ(average[2], 2.5);  // window (0, 2]: samples at 1 and 2
  EXPECT_DOUBLE_EQ(average[4], 4.5);
}

}  // namespace
}  // namespace exo::learning
