// GaitCore on a synthetic walking pattern with known stance/swing: phases, progress, the
// sample-index clock (repeats) and the SensorFrame cell order (left heel, left toe, right heel,
// right toe).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "gait_core.hpp"

namespace exo::gait {
namespace {

constexpr double kStride_s = 1.1;
constexpr double kStanceFraction = 0.62;

// Leg phase at time t: stance for the first 62 % of each stride from its heel strike; the right
// leg is half a stride behind the left.
bool in_stance(double t, double offset_s) {
  const double phase = std::fmod(t - offset_s + 10.0 * kStride_s, kStride_s) / kStride_s;
  return phase < kStanceFraction;
}

double progress(double t, double offset_s) {
  return std::fmod(t - offset_s + 10.0 * kStride_s, kStride_s) / kStride_s;
}

// An insole: heel loaded in the first 70 % of stance, toe in the last 80 %; 40 counts of
// offset plus a little deterministic ripple when unloaded.
PlantarSample sample_at(std::uint64_t index) {
  const double t = 0.001 * static_cast<double>(index);
  PlantarSample s;
  s.sample_index = index;
  const double offsets[2] = {0.0, 0.5 * kStride_s};
  for (std::size_t leg = 0; leg < 2; ++leg) {
    const double ripple = 3.0 * std::sin(37.0 * t + static_cast<double>(leg));
    double heel = 40.0 + ripple, toe = 40.0 + ripple;
    if (in_stance(t, offsets[leg])) {
      const double within = progress(t, offsets[leg]) / kStanceFraction;  // 0..1 over stance
      if (within < 0.7) heel += 900.0;
      if (within > 0.2) toe += 700.0;
    }
    s.pressure[2 * leg] = heel;
    s.pressure[2 * leg + 1] = toe;
  }
  return s;
}

TEST(GaitCore, ClassifiesStanceAndSwingOfBothLegs) {
  GaitCore core;
  std::uint64_t checked = 0, agree_left = 0, agree_right = 0;
  double worst_progress_error = 0.0;
  for (std::uint64_t k = 0; k < 12000; ++k) {
    const auto& out = core.step(sample_at(k));
    ASSERT_EQ(out.sample_index, k);
    const double t = 0.001 * static_cast<double>(k);
    // Let the classifier adapt its floor/loaded levels and its filtered stride period (gain 0.3
    // per stride, from a first period measured while the levels were still adapting).
    if (t < 6.0) continue;
    ++checked;
    const auto truth_left = in_stance(t, 0.0) ? gait::LegPhase::stance : gait::LegPhase::swing;
    const auto truth_right =
        in_stance(t, 0.5 * kStride_s) ? gait::LegPhase::stance : gait::LegPhase::swing;
    agree_left += out.left == truth_left ? 1 : 0;
    agree_right += out.right == truth_right ? 1 : 0;
    // Progress is compared away from the heel strike, where it wraps.
    const double truth_progress = progress(t, 0.0);
    if (truth_progress > 0.1 && truth_progress < 0.9) {
      worst_progress_error = std::max(worst_progress_error, std::abs(out.left_progress - truth_progress));
    }
  }
  // The debounce delays each transition by up to ~30 ms of a 1.1 s stride: >= 95 % agreement.
  EXPECT_GE(static_cast<double>(agree_left) / static_cast<double>(checked), 0.95);
  EXPECT_GE(static_cast<double>(agree_right) / static_cast<double>(checked), 0.95);
  EXPECT_LT(worst_progress_error, 0.05);
  EXPECT_GE(core.counters().left_strides, 9U);
  EXPECT_GE(core.counters().right_strides, 9U);
}

TEST(GaitCore, CellOrderIsLeftHeelLeftToeRightHeelRightToe) {
  GaitCore core;
  // Only the right foot is ever loaded (heel cell index 2): the left leg must never be stance.
  for (std::uint64_t k = 0; k < 6000; ++k) {
    PlantarSample s = sample_at(k);
    s.pressure[0] = 40.0;
    s.pressure[1] = 40.0;
    const auto& out = core.step(s);
    EXPECT_NE(out.left, gait::LegPhase::stance) << "at sample " << k;
  }
  EXPECT_EQ(core.output().right == gait::LegPhase::stance ||
                core.output().right == gait::LegPhase::swing,
            true);
  EXPECT_GE(core.counters().right_strides, 3U);
}

TEST(GaitCore, RepeatedIndexIsNotClassifiedButAnswered) {
  GaitCore core;
  for (std::uint64_t k = 0; k < 3000; ++k) core.step(sample_at(k));
  const GaitPhaseSample before = core.output();
  // The booting nodes' index 0 / a lock-step re-send: the classifier would throw on a time that
  // does not increase; the core must answer with the current estimate instead.
  const auto& again = core.step(sample_at(2999));
  EXPECT_EQ(core.counters().repeated_frames, 1U);
  EXPECT_EQ(again.sample_index, 2999U);
  EXPECT_EQ(again.left, before.left);
  EXPECT_EQ(again.left_progress, before.left_progress);
}

TEST(GaitCore, IndexFarBehindRestartsTheClassifier) {
  GaitCore core;
  for (std::uint64_t k = 0; k < 5000; ++k) core.step(sample_at(k));
  EXPECT_NO_THROW(core.step(sample_at(0)));
  EXPECT_EQ(core.counters().restarts, 1U);
  EXPECT_EQ(core.counters().left_strides, 0U);  // a fresh classifier
}

// A buggy or compromised gateway: infinite / negative / beyond-12-bit plantar values, a wrong
// joint_count, a node status no node sends, a stamp from the future: rejected whole, counted, the
// classification and its sample clock exactly as without them.
TEST(GaitCore, HostileFramesAreRejectedCountedAndChangeNothing) {
  GaitCore core, clean;
  const std::uint64_t now = 7'000'000'000ULL;
  std::uint64_t sent = 0, pressure = 0;
  for (std::uint64_t k = 0; k < 8000; ++k) {
    PlantarSample good = sample_at(k);
    good.stamp_ns = now;
    good.received_ns = now;
    const GaitPhaseSample expected = clean.step(good);
    const GaitPhaseSample& out = core.step(good);
    ASSERT_FALSE(core.rejected());
    ASSERT_EQ(out.left, expected.left) << k;
    ASSERT_EQ(out.right, expected.right) << k;
    ASSERT_EQ(out.left_progress, expected.left_progress) << k;
    ASSERT_EQ(out.right_cycle_frequency_hz, expected.right_cycle_frequency_hz) << k;
    if (k % 3 != 0) continue;
    PlantarSample bad = sample_at(k + 1);
    bad.stamp_ns = now;
    bad.received_ns = now;
    switch ((k / 3) % 10) {
      case 0:
        bad.pressure[0] = -std::numeric_limits<double>::infinity();
        break;
      case 1:
        bad.pressure[1] = std::numeric_limits<double>::infinity();
        break;
      case 2:
        bad.pressure[2] = -1.0;
        break;
      case 3:
        bad.pressure[3] = 4096.0;
        break;
      case 4:
        bad.pressure[0] = 1e30;
        break;
      case 5:
        bad.joint_count = 0;
        break;
      case 6:
        bad.joint_count = 1;
        break;
      case 7:
        bad.node_status[2] = 7;
        break;
      case 8:
        bad.stamp_ns = now + 5'000'000'000ULL;
        break;
      default:
        bad.stamp_ns = std::numeric_limits<std::uint64_t>::max();
        break;
    }
    pressure += (k / 3) % 10 < 5;
    const GaitPhaseSample before = core.output();
    const GaitPhaseSample& after = core.step(bad);
    ++sent;
    ASSERT_TRUE(core.rejected()) << k;
    ASSERT_EQ(after.sample_index, before.sample_index);
    ASSERT_EQ(after.left_load_fraction, before.left_load_fraction);
  }
  const auto& c = core.counters();
  EXPECT_EQ(c.rejected_frames(), sent);
  EXPECT_EQ(c.pressure_invalid, pressure);
  EXPECT_GT(c.joint_count_mismatches, 0U);
  EXPECT_GT(c.node_status_invalid, 0U);
  EXPECT_GT(c.future_stamps, 0U);
  EXPECT_EQ(c.left_strides, clean.counters().left_strides);
  EXPECT_GT(c.left_strides, 3U);
}

// The gateway sends NaN for a leg in a cycle without its plantar frame, and before the first:
// not measured. Those frames are classified, not rejected, and counted; the classification from
// the first measured sample on is exactly that of a core that started there (a cell is seeded by
// its first measured reading, not by a stand-in: seeded with 0, its floor would sit below the
// sensor's offset for seconds). Afterwards a NaN leaves that cell as it was.
TEST(GaitCore, UnmeasuredPlantarIsClassifiedHeldAndCounted) {
  constexpr std::uint64_t kFirstMeasured = 7;  // the first plantar frame's sample
  GaitCore core, late, zero;                   // zero: a stand-in 0 where nothing was measured
  std::uint64_t compared = 0, zero_differs = 0;
  for (std::uint64_t k = 0; k < 6000; ++k) {
    PlantarSample s = sample_at(k), stand_in = s;
    if (k < kFirstMeasured) {
      s.pressure.fill(std::numeric_limits<double>::quiet_NaN());
      stand_in.pressure.fill(0.0);
    }
    const GaitPhaseSample& out = core.step(s);
    const GaitPhaseSample& zeroed = zero.step(stand_in);
    ASSERT_FALSE(core.rejected()) << k;
    ASSERT_EQ(out.sample_index, k);
    if (k < kFirstMeasured) {
      ASSERT_EQ(out.left, gait::LegPhase::unknown) << k;
      ASSERT_EQ(out.right, gait::LegPhase::unknown) << k;
      continue;
    }
    const GaitPhaseSample& expected = late.step(s);
    ++compared;
    ASSERT_EQ(out.left, expected.left) << k;
    ASSERT_EQ(out.right, expected.right) << k;
    ASSERT_EQ(out.left_load_fraction, expected.left_load_fraction) << k;
    ASSERT_EQ(out.right_load_fraction, expected.right_load_fraction) << k;
    ASSERT_EQ(out.left_progress, expected.left_progress) << k;
    ASSERT_EQ(out.right_cycle_frequency_hz, expected.right_cycle_frequency_hz) << k;
    zero_differs += zeroed.left_load_fraction != expected.left_load_fraction;
  }
  EXPECT_EQ(compared, 6000U - kFirstMeasured);
  EXPECT_GT(zero_differs, 1000U) << "a stand-in 0 should have biased the loads for seconds";
  EXPECT_EQ(core.counters().pressure_unmeasured, kFirstMeasured);
  EXPECT_EQ(core.counters().rejected_frames(), 0U);
  EXPECT_GT(core.counters().left_strides, 3U);

  // Once measured, a NaN leaves the cell as it was: still classified, counted.
  PlantarSample gap = sample_at(6000);
  gap.pressure[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(core.step(gap).sample_index, 6000U);
  EXPECT_FALSE(core.rejected());
  EXPECT_EQ(core.counters().pressure_unmeasured, kFirstMeasured + 1);
}

// The newest rejection and its frame's index, whatever the reason (GaitStatus.last_rejection).
TEST(GaitCore, NotesTheLastRejectionAndItsSampleIndex) {
  using can::SensorFrameRejection;
  GaitCore core;
  EXPECT_EQ(core.counters().last_rejection, SensorFrameRejection::none);
  const std::uint64_t now = 7'000'000'000ULL;
  PlantarSample s = sample_at(10);
  s.stamp_ns = s.received_ns = now;
  core.step(s);
  EXPECT_EQ(core.counters().last_rejection, SensorFrameRejection::none);
  const auto expect_last = [&](std::uint64_t index, SensorFrameRejection reason, auto&& spoil) {
    PlantarSample bad = sample_at(index);
    bad.stamp_ns = bad.received_ns = now;
    spoil(bad);
    core.step(bad);
    EXPECT_TRUE(core.rejected()) << index;
    EXPECT_EQ(core.counters().last_rejection, reason) << index;
    EXPECT_EQ(core.counters().last_rejection_sample_index, index);
  };
  expect_last(11, SensorFrameRejection::plantar_pressure,
              [](PlantarSample& f) { f.pressure[1] = -2.0; });
  expect_last(12, SensorFrameRejection::joint_count, [](PlantarSample& f) { f.joint_count = 5; });
  expect_last(13, SensorFrameRejection::node_status,
              [](PlantarSample& f) { f.node_status[0] = 9; });
  expect_last(14, SensorFrameRejection::future_stamp,
              [&](PlantarSample& f) { f.stamp_ns = now + 2'000'000'000ULL; });
  // An accepted frame leaves it as it was.
  PlantarSample good = sample_at(15);
  good.stamp_ns = good.received_ns = now;
  core.step(good);
  EXPECT_FALSE(core.rejected());
  EXPECT_EQ(core.counters().last_rejection, SensorFrameRejection::future_stamp);
  EXPECT_EQ(core.counters().last_rejection_sample_index, 14U);
}

}  // namespace
}  // namespace exo::gait
