#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/allocation_counter.hpp"
#include "gait/gait_phase_classifier.hpp"
#include "synthetic_gait_traces.hpp"

namespace exo::gait {
namespace {

using exo::test::GaitTraceSpec;
using exo::test::make_gait_trace;
using exo::test::PlantarSignal;
using exo::test::SyntheticGaitTrace;

// The classifier needs one step of each foot to learn the levels; samples in the first
// kWarmUpS are not scored.
constexpr double kWarmUpS = 3.0;

struct Score {
  double agreement = 0.0;  // fraction of scored samples (both legs) whose phase equals the truth
  std::size_t missed_heel_strikes = 0;
  std::size_t extra_heel_strikes = 0;
  double worst_heel_strike_error_s = 0.0;
  double mean_heel_strike_error_s = 0.0;  // detected - true
  std::vector<LegPhase> left_phases;
  std::vector<LegPhase> right_phases;
};

Score classify(const SyntheticGaitTrace& trace, GaitPhaseClassifier& classifier) {
  Score score;
  std::array<std::vector<double>, 2> detected;
  std::size_t agree = 0, scored = 0;
  for (std::size_t k = 0; k < trace.time_s.size(); ++k) {
    const GaitPhaseEstimate estimate = classifier.step(trace.pressures[k], trace.time_s[k]);
    score.left_phases.push_back(estimate.left().phase);
    score.right_phases.push_back(estimate.right().phase);
    for (std::size_t leg = 0; leg < 2; ++leg) {
      const LegPhaseEstimate& phase = estimate.legs[leg];
      if (phase.heel_strike) detected[leg].push_back(phase.last_heel_strike_time_s);
      if (trace.time_s[k] < kWarmUpS) continue;
      const bool truth = leg == 0 ? trace.left_stance[k] : trace.right_stance[k];
      ++scored;
      if (phase.phase == (truth ? LegPhase::stance : LegPhase::swing)) ++agree;
    }
  }
  score.agreement = static_cast<double>(agree) / static_cast<double>(scored);
  // Match heel strikes (after the warm-up, and not the last 0.1 s which may be unconfirmed).
  double error_sum = 0.0;
  std::size_t matched = 0;
  const double end = trace.time_s.back() - 0.1;
  for (std::size_t leg = 0; leg < 2; ++leg) {
    const auto& truth = leg == 0 ? trace.left_heel_strikes_s : trace.right_heel_strikes_s;
    std::vector<bool> used(detected[leg].size(), false);
    for (const double true_time : truth) {
      if (true_time < kWarmUpS || true_time > end) continue;
      std::size_t best = detected[leg].size();
      for (std::size_t d = 0; d < detected[leg].size(); ++d) {
        if (std::abs(detected[leg][d] - true_time) < 0.15 &&
            (best == detected[leg].size() ||
             std::abs(detected[leg][d] - true_time) < std::abs(detected[leg][best] - true_time))) {
          best = d;
        }
      }
      if (best == detected[leg].size()) {
        ++score.missed_heel_strikes;
        continue;
      }
      used[best] = true;
      const double error = detected[leg][best] - true_time;
      score.worst_heel_strike_error_s = std::max(score.worst_heel_strike_error_s, std::abs(error));
      error_sum += error;
      ++matched;
    }
    for (std::size_t d = 0; d < detected[leg].size(); ++d) {
      if (!used[d] && detected[leg][d] > kWarmUpS + 0.15 && detected[leg][d] < end) {
        ++score.extra_heel_strikes;
      }
    }
  }
  score.mean_heel_strike_error_s = matched > 0 ? error_sum / static_cast<double>(matched) : 0.0;
  return score;
}

void print(const char* name, const Score& score) {
  std::printf(
      "%s: agreement %.2f %%, heel strikes: missed %zu extra %zu, error mean %+.1f ms "
      "worst %.1f ms\n",
      name, 100.0 * score.agreement, score.missed_heel_strikes, score.extra_heel_strikes,
      1e3 * score.mean_heel_strike_error_s, 1e3 * score.worst_heel_strike_error_s);
}

GaitPhaseClassifierConfig insole_config() {
  GaitPhaseClassifierConfig config;
  config.cells_per_foot = 2;
  config.heel_cell = 0;
  config.toe_cell = 1;
  return config;
}

TEST(GaitPhaseClassifier, ForcePlateSlowWalking) {
  GaitTraceSpec spec;
  spec.start_stride_hz = spec.end_stride_hz = 0.7;
  spec.seed = 11;
  GaitPhaseClassifier classifier;
  const Score score = classify(make_gait_trace(spec), classifier);
  print("force plate 0.7 Hz", score);
  EXPECT_GT(score.agreement, 0.95);
  EXPECT_EQ(score.missed_heel_strikes, 0u);
  EXPECT_EQ(score.extra_heel_strikes, 0u);
  EXPECT_LT(score.worst_heel_strike_error_s, 0.040);
  const LegPhaseEstimate& left = classifier.estimate().left();
  ASSERT_TRUE(left.progress_valid);
  EXPECT_NEAR(left.cycle_frequency_hz, 0.7, 0.7 * 0.02);
}

TEST(GaitPhaseClassifier, ForcePlateFastWalking) {
  GaitTraceSpec spec;
  spec.start_stride_hz = spec.end_stride_hz = 1.2;
  spec.seed = 12;
  GaitPhaseClassifier classifier;
  const Score score = classify(make_gait_trace(spec), classifier);
  print("force plate 1.2 Hz", score);
  EXPECT_GT(score.agreement, 0.95);
  EXPECT_EQ(score.missed_heel_strikes, 0u);
  EXPECT_EQ(score.extra_heel_strikes, 0u);
  EXPECT_LT(score.worst_heel_strike_error_s, 0.040);
  EXPECT_NEAR(classifier.estimate().right().cycle_frequency_hz, 1.2, 1.2 * 0.02);
}

TEST(GaitPhaseClassifier, InsoleCountsWithDriftingOffsetAndChangingSpeed) {
  GaitTraceSpec spec;
  spec.signal = PlantarSignal::insole_adc_counts;
  spec.sample_rate_hz = 100.0;  // typical insole rate
  spec.duration_s = 40.0;
  spec.start_stride_hz = 0.7;
  spec.end_stride_hz = 1.2;
  spec.noise = 12.0;
  spec.offset_counts = 800.0;
  spec.offset_drift_counts_per_s = 10.0;  // 400 counts over the trace: ~20 % of full scale
  spec.seed = 13;
  const SyntheticGaitTrace trace = make_gait_trace(spec);
  GaitPhaseClassifier classifier(insole_config());
  const Score score = classify(trace, classifier);
  print("insole 100 Hz, drifting offset, 0.7 -> 1.2 Hz", score);
  EXPECT_GT(score.agreement, 0.95);
  EXPECT_EQ(score.missed_heel_strikes, 0u);
  EXPECT_EQ(score.extra_heel_strikes, 0u);
  EXPECT_LT(score.worst_heel_strike_error_s, 0.050);  // 10 ms samples
  // The filtered stride frequency follows the speed change (filter lag: a few strides).
  EXPECT_NEAR(classifier.estimate().left().cycle_frequency_hz, 1.2, 0.06);
}

TEST(GaitPhaseClassifier, StanceSubPhasesFollowHeelAndToeCells) {
  GaitTraceSpec spec;
  spec.signal = PlantarSignal::insole_adc_counts;
  spec.sample_rate_hz = 500.0;
  spec.noise = 10.0;
  spec.seed = 14;
  const SyntheticGaitTrace trace = make_gait_trace(spec);
  GaitPhaseClassifier classifier(insole_config());
  // In every stance the sub-phases must come in the order heel contact, foot flat, push off.
  std::vector<StanceSubPhase> sequence;
  std::size_t well_ordered = 0, stances = 0;
  bool scoring = false;  // from the first swing after the warm-up: whole stances only
  for (std::size_t k = 0; k < trace.time_s.size(); ++k) {
    const LegPhaseEstimate left = classifier.step(trace.pressures[k], trace.time_s[k]).left();
    if (trace.time_s[k] < kWarmUpS) continue;
    if (!scoring) {
      scoring = left.phase == LegPhase::swing;
      continue;
    }
    if (left.phase == LegPhase::stance) {
      if (sequence.empty() || sequence.back() != left.sub_phase) sequence.push_back(left.sub_phase);
    } else if (!sequence.empty()) {
      ++stances;
      if (sequence == std::vector<StanceSubPhase>{StanceSubPhase::heel_contact,
                                                  StanceSubPhase::foot_flat,
                                                  StanceSubPhase::push_off}) {
        ++well_ordered;
      } else {
        ADD_FAILURE() << "stance ending at " << trace.time_s[k] << " s: " << sequence.size()
                      << " sub-phases, first " << to_string(sequence.front());
      }
      sequence.clear();
    }
  }
  EXPECT_GE(stances, 25u);
  EXPECT_EQ(well_ordered, stances);
}

TEST(GaitPhaseClassifier, IgnoresABriefKnockOnASwingingFoot) {
  GaitTraceSpec spec;
  spec.start_stride_hz = spec.end_stride_hz = 1.0;
  spec.left_knock_times_s = {5.0, 10.0, 15.0, 20.0};
  spec.knock_fraction_of_peak = 0.6;  // a hard knock: 60 % of the stance peak, 20 ms
  spec.seed = 15;
  const SyntheticGaitTrace trace = make_gait_trace(spec);
  ASSERT_EQ(trace.knock_times_s.size(), 4u);
  GaitPhaseClassifier classifier;
  const Score score = classify(trace, classifier);
  print("force plate with 20 ms knocks", score);
  EXPECT_EQ(classifier.counters(Foot::left).rejected_knocks, 4u);
  EXPECT_EQ(score.extra_heel_strikes, 0u);
  EXPECT_GT(score.agreement, 0.95);
  for (const double knock : trace.knock_times_s) {
    for (std::size_t k = 0; k < trace.time_s.size(); ++k) {
      if (trace.time_s[k] >= knock && trace.time_s[k] < knock + 0.05) {
        EXPECT_EQ(score.left_phases[k], LegPhase::swing) << "at " << trace.time_s[k] << " s";
      }
    }
  }
  // Without the debounce the same knocks are taken as steps: the test can fail.
  GaitPhaseClassifierConfig no_debounce;
  no_debounce.min_stance_onset_s = 0.0;
  GaitPhaseClassifier naive(no_debounce);
  EXPECT_GT(classify(trace, naive).extra_heel_strikes, 0u);
}

TEST(GaitPhaseClassifier, SeesEveryDoubleSupport) {
  GaitTraceSpec spec;
  spec.start_stride_hz = spec.end_stride_hz = 0.9;
  spec.seed = 16;
  const SyntheticGaitTrace trace = make_gait_trace(spec);
  GaitPhaseClassifier classifier;
  std::size_t truth_intervals = 0, detected_intervals = 0;
  bool in_truth = false, seen = false;
  for (std::size_t k = 0; k < trace.time_s.size(); ++k) {
    const GaitPhaseEstimate estimate = classifier.step(trace.pressures[k], trace.time_s[k]);
    const bool truth = trace.left_stance[k] && trace.right_stance[k];
    if (trace.time_s[k] < kWarmUpS) continue;
    if (truth && !in_truth) seen = false;
    if (truth && estimate.double_support()) seen = true;
    if (!truth && in_truth) {
      ++truth_intervals;
      if (seen) ++detected_intervals;
    }
    in_truth = truth;
  }
  EXPECT_GE(truth_intervals, 40u);
  EXPECT_EQ(detected_intervals, truth_intervals);
}

TEST(GaitPhaseClassifier, GaitProgressTracksTheCycle) {
  GaitTraceSpec spec;
  spec.start_stride_hz = spec.end_stride_hz = 1.0;
  spec.seed = 17;
  const SyntheticGaitTrace trace = make_gait_trace(spec);
  GaitPhaseClassifier classifier;
  double error_sum = 0.0;
  std::size_t scored = 0;
  std::size_t next_truth = 0;
  const auto& truth = trace.left_heel_strikes_s;
  for (std::size_t k = 0; k < trace.time_s.size(); ++k) {
    const double t = trace.time_s[k];
    const LegPhaseEstimate left = classifier.step(trace.pressures[k], t).left();
    while (next_truth < truth.size() && truth[next_truth] <= t) ++next_truth;
    if (t < kWarmUpS || next_truth == 0 || !left.progress_valid) continue;
    const double true_progress = (t - truth[next_truth - 1]) * 1.0;  // 1 Hz stride
    // Circular distance (progress wraps at 1).
    double error = std::abs(left.gait_progress - true_progress);
    error = std::min(error, 1.0 - error);
    error_sum += error;
    ++scored;
  }
  const double mean_error = error_sum / static_cast<double>(scored);
  std::printf(
      "mean |progress error| %.4f, clamped samples %llu\n", mean_error,
      static_cast<unsigned long long>(classifier.counters(Foot::left).clamped_progress_samples));
  EXPECT_LT(mean_error, 0.03);
}

TEST(GaitPhaseClassifier, UnitAndOffsetDoNotMatter) {
  GaitTraceSpec spec;
  spec.seed = 18;
  SyntheticGaitTrace newtons = make_gait_trace(spec);
  SyntheticGaitTrace counts = newtons;
  for (auto& sample : counts.pressures) {
    sample.left[0] = 3.7 * sample.left[0] + 12345.0;
    sample.right[0] = 3.7 * sample.right[0] + 12345.0;
  }
  GaitPhaseClassifier a, b;
  const Score first = classify(newtons, a);
  const Score second = classify(counts, b);
  std::size_t same = 0;
  for (std::size_t k = 0; k < first.left_phases.size(); ++k) {
    same += first.left_phases[k] == second.left_phases[k];
  }
  EXPECT_GT(static_cast<double>(same) / static_cast<double>(first.left_phases.size()), 0.999);
}

TEST(GaitPhaseClassifier, StandingStillHoldsStanceAndCountsTheOverdueStride) {
  GaitTraceSpec spec;
  spec.duration_s = 15.0;
  spec.seed = 19;
  const SyntheticGaitTrace walking = make_gait_trace(spec);
  GaitPhaseClassifier classifier;
  classify(walking, classifier);
  // Then 10 s standing on both feet, half the body weight each, with noise.
  std::mt19937 random(5);
  std::normal_distribution<double> noise(0.0, spec.noise);
  std::size_t transitions = 0;
  LegPhase previous = classifier.estimate().left().phase;
  for (int k = 1; k <= 10000; ++k) {
    FootPressures standing;
    standing.left[0] = 0.5 * spec.body_weight_n + noise(random);
    standing.right[0] = 0.5 * spec.body_weight_n + noise(random);
    const GaitPhaseEstimate estimate = classifier.step(standing, walking.time_s.back() + 1e-3 * k);
    if (k > 200 && estimate.left().phase != previous) ++transitions;
    previous = estimate.left().phase;
    if (k > 200) {
      EXPECT_EQ(estimate.left().phase, LegPhase::stance);
      EXPECT_EQ(estimate.right().phase, LegPhase::stance);
    }
  }
  EXPECT_EQ(transitions, 0u);
  EXPECT_TRUE(classifier.estimate().left().progress_clamped);
  EXPECT_EQ(classifier.counters(Foot::left).overdue_strides, 1u);
  EXPECT_LT(classifier.estimate().left().gait_progress, 1.0);
}

TEST(GaitPhaseClassifier, StepAllocatesNothingAndRejectsBadTime) {
  GaitTraceSpec spec;
  spec.duration_s = 5.0;
  const SyntheticGaitTrace trace = make_gait_trace(spec);
  GaitPhaseClassifier classifier;
  const auto before = exo::test::allocations_so_far();
  for (std::size_t k = 0; k < trace.time_s.size(); ++k) {
    classifier.step(trace.pressures[k], trace.time_s[k]);
  }
  EXPECT_EQ(exo::test::allocations_so_far(), before);
  EXPECT_THROW(classifier.step(trace.pressures[0], trace.time_s.back()), std::invalid_argument);
  GaitPhaseClassifierConfig bad;
  bad.load_off_fraction = 0.5;  // above the on fraction: no hysteresis
  EXPECT_THROW(GaitPhaseClassifier{bad}, std::invalid_argument);
}

TEST(GaitPhaseClassifier, UnknownUntilAStepIsSeen) {
  GaitPhaseClassifier classifier;
  FootPressures flat;
  flat.left[0] = flat.right[0] = 400.0;
  for (int k = 0; k < 100; ++k) {
    const GaitPhaseEstimate estimate = classifier.step(flat, 0.001 * k);
    EXPECT_EQ(estimate.left().phase, LegPhase::unknown);
    EXPECT_FALSE(estimate.left().progress_valid);
  }
}

// The cluster's SensorFrames come at 1 kHz and the insoles' frames at 100 Hz: the gateway sends
// each reading once, in the sample after it was taken, and NaN (not measured) in the 9 between.
// Classified that way, the insole trace scores at least as its own 100 Hz samples do (the cells'
// trackers run on their readings' times, not on the samples'). The HUALEX run with the CAN link
// shows what the newest reading repeated in every sample cost instead (test_hualex_sim).
TEST(GaitPhaseClassifier, ReadingsSentOnceAmongNotMeasuredSamplesScoreAsTheReadingsAlone) {
  GaitTraceSpec spec;
  spec.signal = PlantarSignal::insole_adc_counts;
  spec.sample_rate_hz = 100.0;
  spec.duration_s = 20.0;
  spec.noise = 10.0;
  spec.seed = 21;
  const SyntheticGaitTrace trace = make_gait_trace(spec);
  // Phase agreement from 1 s on (the first step teaches each cell its levels), scored at every
  // 1 kHz sample; interleaved: the readings among NaN samples, else the readings alone (each
  // estimate holding for the 10 samples until the next reading).
  const auto agreement = [&](bool interleaved) {
    GaitPhaseClassifier classifier(insole_config());
    FootPressures not_measured;
    for (std::size_t c = 0; c < 2; ++c) {
      not_measured.left[c] = not_measured.right[c] = std::numeric_limits<double>::quiet_NaN();
    }
    GaitPhaseEstimate estimate;
    std::size_t agree = 0, scored = 0;
    for (std::size_t k = 1; k < 10 * trace.time_s.size(); ++k) {
      const std::size_t newest = (k - 1) / 10;  // the reading taken at sample 10 x newest
      const bool arrives = (k - 1) % 10 == 0;
      const double t = 0.001 * static_cast<double>(k);
      if (arrives) {
        estimate = classifier.step(trace.pressures[newest], t);
      } else if (interleaved) {
        estimate = classifier.step(not_measured, t);
      }
      if (k < 1000) continue;
      for (std::size_t leg = 0; leg < 2; ++leg) {
        const bool truth = leg == 0 ? trace.left_stance[newest] : trace.right_stance[newest];
        ++scored;
        agree += estimate.legs[leg].phase == (truth ? LegPhase::stance : LegPhase::swing);
      }
    }
    return static_cast<double>(agree) / static_cast<double>(scored);
  };
  const double interleaved = agreement(true), alone = agreement(false);
  std::printf(
      "insole 100 Hz, phase agreement from 1 s: among NaN samples at 1 kHz %.2f %%, "
      "alone %.2f %%\n",
      100.0 * interleaved, 100.0 * alone);
  EXPECT_GT(interleaved, 0.95);
  // At least as well: between readings the phase machine's debounce still runs on the 1 kHz clock.
  EXPECT_GE(interleaved, alone - 0.005);
}

// The left foot's plantar source stops for 2 s (NaN: what the gateway sends when no frame
// comes) in mid-walk while the right foot's goes on: the left leg holds its phase for up to
// max_unmeasured_s (0.1 s), then reads `unknown` with no load (stale, one episode), the right leg
// is untouched; when the readings come back the left leg is classified again from its load and
// agrees with the truth as before. With the rule off the left leg held its last phase and load
// for the whole 2 s.
TEST(GaitPhaseClassifier, AFootWhosePlantarSourceStopsGoesUnknownAfterTheTimeout) {
  GaitTraceSpec spec;
  spec.signal = PlantarSignal::insole_adc_counts;
  spec.duration_s = 16.0;
  spec.noise = 10.0;
  spec.seed = 5;
  const SyntheticGaitTrace trace = make_gait_trace(spec);
  const double stop_s = 8.0, resume_s = 10.0;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Run {
    double held_max_s = 0.0;          // longest time the left leg kept a known phase while stopped
    std::size_t unknown_samples = 0;  // left unknown while stopped
    double load_while_stopped = 0.0;  // largest left load fraction 0.2 s after the stop
    double right_agreement = 0.0;     // while the left was stopped
    double left_agreement_after = 0.0;  // from 1.5 s after the readings came back
    GaitPhaseCounters counters;
  };
  const auto run = [&](double max_unmeasured_s, bool stop = true) {
    GaitPhaseClassifierConfig config = insole_config();
    config.max_unmeasured_s = max_unmeasured_s;
    GaitPhaseClassifier classifier(config);
    Run r;
    std::size_t right_agree = 0, right_scored = 0, left_agree = 0, left_scored = 0;
    for (std::size_t k = 0; k < trace.time_s.size(); ++k) {
      const double t = trace.time_s[k];
      FootPressures p = trace.pressures[k];
      const bool stopped = stop && t >= stop_s && t < resume_s;
      if (stopped) std::fill(p.left.begin(), p.left.end(), nan);
      const GaitPhaseEstimate e = classifier.step(p, t);
      if (t >= stop_s && t < resume_s) {
        if (e.left().phase == LegPhase::unknown) {
          ++r.unknown_samples;
        } else {
          r.held_max_s = std::max(r.held_max_s, t - stop_s);
        }
        if (t > stop_s + 0.2)
          r.load_while_stopped = std::max(r.load_while_stopped, e.left().load_fraction);
        ++right_scored;
        right_agree +=
            e.right().phase == (trace.right_stance[k] ? LegPhase::stance : LegPhase::swing);
      } else if (t >= resume_s + 1.5) {
        ++left_scored;
        left_agree += e.left().phase == (trace.left_stance[k] ? LegPhase::stance : LegPhase::swing);
      }
    }
    r.right_agreement = static_cast<double>(right_agree) / static_cast<double>(right_scored);
    r.left_agreement_after = static_cast<double>(left_agree) / static_cast<double>(left_scored);
    r.counters = classifier.counters(Foot::left);
    return r;
  };
  const Run on = run(0.1), off = run(0.0), never_stopped = run(0.1, false);
  std::printf(
      "left plantar source stopped 2 s: known phase held %.3f s, then unknown %zu samples "
      "(%llu episode); right leg agreement %.3f; left agreement after %.3f (never stopped %.3f; "
      "rule off: held %.3f s, %zu unknown)\n",
      on.held_max_s, on.unknown_samples,
      static_cast<unsigned long long>(on.counters.stale_episodes), on.right_agreement,
      on.left_agreement_after, never_stopped.left_agreement_after, off.held_max_s,
      off.unknown_samples);
  // The last reading at 7.999 s: stale once more than 0.1 s later (the sample at 8.099 or 8.100,
  // by rounding), so 1900 +- 1 of the 2000 stopped samples are unknown.
  EXPECT_LE(on.held_max_s, 0.1 + 1e-9);
  EXPECT_GE(on.held_max_s, 0.098);
  EXPECT_NEAR(static_cast<double>(on.unknown_samples), 1900.0, 1.0);
  EXPECT_EQ(on.load_while_stopped, 0.0);
  EXPECT_EQ(on.counters.stale_episodes, 1U);
  EXPECT_EQ(on.counters.stale_samples, on.unknown_samples);
  EXPECT_GT(on.right_agreement, 0.95);
  // Classified again as well as in the same window of a walk whose source never stopped.
  EXPECT_GE(on.left_agreement_after, never_stopped.left_agreement_after - 0.01);
  EXPECT_EQ(never_stopped.counters.stale_episodes, 0U);
  EXPECT_EQ(never_stopped.unknown_samples, 0U);
  EXPECT_EQ(off.unknown_samples, 0U);  // the rule off: the last phase held throughout
  EXPECT_GT(off.held_max_s, 1.99);
  EXPECT_EQ(off.counters.stale_episodes, 0U);
  EXPECT_THROW(GaitPhaseClassifier([] {
                 GaitPhaseClassifierConfig c;
                 c.max_unmeasured_s = -1.0;
                 return c;
               }()),
               std::invalid_argument);
}

}  // namespace
}  // namespace exo::gait
