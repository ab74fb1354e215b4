#pragma once

// Gait phase classifier core: plantar pressure (or vertical load) per foot -> per leg stance /
// swing, stance sub-phases from heel and toe cells, heel-strike events and gait-cycle progress for
// the DMPs. Pure: no I/O, no clocks; allocation-free after construction.
//
// The input unit, offset and scale are unknown (newtons from a force plate, ADC counts from an
// insole), so every cell normalises itself online:
//   floor   (unloaded level): follows the signal down quickly (a minimum tracker); rises slowly,
//           and only while its foot is in swing, so a drifting offset is followed without
//           stance loads being mistaken for offset;
//   loaded  (loaded level):   follows the signal up quickly (a maximum tracker); decays slowly
//           towards the signal, only in stance, so a lighter load (ramp, slower walking) is
//           followed;
//   noise:  median of |x[k] - x[k-1]| over the cell's measured readings (quantile tracker). Its
//           step falls from 1 as 1/n to noise_tracker_step, so its first value (one change, which
//           may be far off) is soon forgotten: with 100 Hz readings a fixed 2 % step took seconds
//           to get from a first change of 1 count to the sensor's ~10.
// A cell's load fraction is (x - floor) / (loaded - floor); it is used only once the contrast
// loaded - floor exceeds min_contrast_to_noise x noise (until then the leg's phase is `unknown`).
// A foot's load fraction is the largest of its cells' (heel at heel strike, toe at push-off).
//
// Phase decisions use hysteresis (on / off fractions) and debouncing: a load must stay above the
// off fraction for min_stance_onset_s after crossing the on fraction to count as a heel strike (a
// shorter knock on a swinging foot is rejected and counted), and symmetrically for toe off. The
// event time is the first threshold crossing, so confirmation latency does not bias event times
// or progress. Once the stride period is known, a load that starts when the next heel strike is
// due (progress >= expected_heel_strike_progress) needs only min_expected_stance_onset_s: a knock
// on a swinging foot comes in mid swing (progress ~0.8), a heel strike at ~1; a knock in
// terminal swing cannot be told from an early heel strike by any causal rule anyway. This halves
// the phase latency at heel strike, which dominates the disagreement with ground truth. Each foot
// is classified on its own, so double support needs no special case.
//
// Gait progress = (t - last heel strike) / filtered stride period, in [0, 1). It is clamped just
// below 1 when a stride runs longer than the filtered period (counted in clamped_progress_samples;
// a few samples per stride are normal because a heel strike is confirmed after the debounce), and
// a stride longer than overdue_stride_factor x period is counted in overdue_strides.
//
// A non-finite reading means "not measured in this sample": the gateway sends NaN in a
// SensorFrame whose cycle brought no new plantar frame from that foot (the frames come at 100 Hz,
// the SensorFrames at 1 kHz), and before the foot's first frame. Such a cell is not updated: it
// keeps its trackers and its last load fraction, and its trackers' next dt runs from its last
// reading. (Fed the newest frame again as if measured, a cell counted 9 changes of 0 in every
// 10; its noise median went to 0 and any wobble passed for contrast: a swinging foot classified
// as loaded for its whole first stride.) A cell is seeded (floor = loaded = its reading) by its
// own first finite reading, not by the first sample; until seeded it gives no load.
//
// A foot whose cells have all been unmeasured for longer than max_unmeasured_s, after it was
// measured once, is stale: its plantar source stopped (a lost frame stream, a dead sensor or
// node), so its last phase and load say nothing about the foot now. Its phase becomes `unknown`
// and its load 0 (the law then treats the leg as at its start-up, with the swing model and no
// load share, rather than holding a stance model on a leg that may swing), counted once per
// episode in stale_episodes and per sample in stale_samples. Its next finite reading ends the
// episode and classifies the foot again from its load, as at start-up; the trackers then step by
// at most max_unmeasured_s, not by the whole gap (which pulled a floor up to a stance reading),
// and the first heel strike after it gives no stride period (the strides in the silence were not
// seen: the gap would pass for one long stride).

#include <array>
#include <cstddef>
#include <cstdint>

namespace exo::gait {

inline constexpr std::size_t kMaxCellsPerFoot = 8;
inline constexpr std::size_t kFootCount = 2;
enum class Foot : std::size_t { left = 0, right = 1 };

// Raw readings of each foot's pressure cells (any unit; only the first cells_per_foot are read).
struct FootPressures {
  std::array<double, kMaxCellsPerFoot> left{};
  std::array<double, kMaxCellsPerFoot> right{};
};

enum class LegPhase : std::uint8_t { unknown, stance, swing };
// Needs heel and toe cells: heel_contact = heel loaded, toe not (loading response); foot_flat =
// both loaded (mid stance); push_off = toe loaded, heel not (terminal stance, pre-swing). Without
// cell roles every stance is `unresolved`.
enum class StanceSubPhase : std::uint8_t { none, heel_contact, foot_flat, push_off, unresolved };

const char* to_string(LegPhase phase);
const char* to_string(StanceSubPhase sub_phase);

struct GaitPhaseClassifierConfig {
  std::size_t cells_per_foot = 1;     // 1..kMaxCellsPerFoot, same layout for both feet
  int heel_cell = -1;                 // index of the heel cell, -1 if none
  int toe_cell = -1;                  // index of the toe cell, -1 if none
  double load_on_fraction = 0.15;     // of (loaded - floor): swing -> stance candidate
  double load_off_fraction = 0.08;    // stance -> swing candidate
  double min_stance_onset_s = 0.030;  // > a 20 ms knock, < the ~0.1 s loading response
  double min_swing_onset_s = 0.015;
  double expected_heel_strike_progress = 0.9;
  double min_expected_stance_onset_s = 0.010;
  double floor_drop_s = 0.02;
  double floor_rise_s = 1.0;
  double loaded_rise_s = 0.05;
  double loaded_decay_s = 10.0;
  double min_contrast_to_noise = 10.0;
  double noise_tracker_step = 0.02;  // relative step of the median tracker per sample
  double stride_period_gain = 0.3;   // exponential filter of stride periods
  double min_stride_period_s = 0.3;  // periods outside [min, max] are rejected (counted)
  double max_stride_period_s = 4.0;
  double overdue_stride_factor = 1.5;
  // Longer without a finite reading from any of its cells: the foot is stale (header comment).
  // 0.1 s is 10 of the 100 Hz plantar frames in a row; 0 turns the rule off.
  double max_unmeasured_s = 0.1;
};

struct LegPhaseEstimate {
  LegPhase phase = LegPhase::unknown;
  StanceSubPhase sub_phase = StanceSubPhase::none;
  bool heel_strike = false;              // a heel strike was confirmed at this sample
  bool toe_off = false;                  // a toe off was confirmed at this sample
  double last_heel_strike_time_s = 0.0;  // valid once stride_count > 0
  double last_toe_off_time_s = 0.0;
  bool progress_valid = false;  // a stride period has been measured
  bool progress_clamped = false;
  double gait_progress = 0.0;    // [0, 1) from the last heel strike
  double stride_period_s = 0.0;  // filtered; valid with progress_valid
  double cycle_frequency_hz = 0.0;
  double load_fraction = 0.0;      // foot load normalised to the adapted range (0 while unknown)
  std::uint64_t stride_count = 0;  // heel strikes seen
};

struct GaitPhaseEstimate {
  std::array<LegPhaseEstimate, kFootCount> legs;
  const LegPhaseEstimate& left() const { return legs[0]; }
  const LegPhaseEstimate& right() const { return legs[1]; }
  bool double_support() const {
    return legs[0].phase == LegPhase::stance && legs[1].phase == LegPhase::stance;
  }
};

struct GaitPhaseCounters {
  std::uint64_t rejected_knocks = 0;      // loads shorter than min_stance_onset_s in swing
  std::uint64_t rejected_unloadings = 0;  // unloadings shorter than min_swing_onset_s in stance
  std::uint64_t rejected_stride_periods = 0;
  std::uint64_t clamped_progress_samples = 0;
  std::uint64_t overdue_strides = 0;
  std::uint64_t non_finite_readings = 0;  // not measured: the cell not updated (header comment)
  std::uint64_t stale_episodes = 0;       // the foot unmeasured for > max_unmeasured_s
  std::uint64_t stale_samples = 0;        // samples classified `unknown` for it
};

class GaitPhaseClassifier {
 public:
  // Throws std::invalid_argument for an inconsistent configuration.
  explicit GaitPhaseClassifier(const GaitPhaseClassifierConfig& config = {});

  // One sample of both feet at time_s (s, strictly increasing; throws std::invalid_argument
  // otherwise). Allocation-free.
  GaitPhaseEstimate step(const FootPressures& pressures, double time_s);

  const GaitPhaseEstimate& estimate() const { return estimate_; }
  const GaitPhaseCounters& counters(Foot foot) const {
    return feet_[static_cast<std::size_t>(foot)].counters;
  }
  const GaitPhaseClassifierConfig& config() const { return config_; }

 private:
  struct CellState {
    double floor = 0.0;
    double loaded = 0.0;
    double noise = 0.0;
    double previous = 0.0;
    bool loaded_flag = false;  // cell-level hysteresis, for sub-phases
    bool seeded = false;       // has had a finite reading (header comment)
    std::uint32_t noise_updates = 0;  // changes seen, up to kNoiseTrackerWarmup (the step 1/n)
    double time_s = 0.0;              // of its last reading (the trackers' dt runs from there)
    bool established = false;         // its contrast was usable at its last reading
    double fraction = 0.0;            // its load fraction at its last reading (when established)
  };
  static void seed(CellState& cell, double reading, double time_s);
  struct FootState {
    std::array<CellState, kMaxCellsPerFoot> cells{};
    bool candidate = false;
    double candidate_start_s = 0.0;
    bool overdue_counted = false;
    bool stale = false;           // in a stale episode (header comment)
    bool period_broken = false;   // a stale episode since the last heel strike: no period from it
    GaitPhaseCounters counters;
  };

  void update_cell(CellState& cell, double reading, double dt_s, LegPhase phase) const;
  void update_foot(FootState& foot, LegPhaseEstimate& leg,
                   const std::array<double, kMaxCellsPerFoot>& readings, double time_s);
  void record_heel_strike(FootState& foot, LegPhaseEstimate& leg, double event_time_s);

  GaitPhaseClassifierConfig config_;
  std::array<FootState, kFootCount> feet_{};
  GaitPhaseEstimate estimate_{};
  bool started_ = false;
  double last_time_s_ = 0.0;
};

}  // namespace exo::gait
