#include "gait/gait_phase_classifier.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace exo::gait {
namespace {

// The noise tracker's update count stops here (its step is then noise_tracker_step long since).
constexpr std::uint32_t kNoiseTrackerWarmup = 1'000'000;

// Fraction of the way an exponential filter with time constant tau moves in dt.
double smoothing(double dt_s, double tau_s) { return 1.0 - std::exp(-dt_s / tau_s); }

const double kLargestProgress = std::nextafter(1.0, 0.0);

}  // namespace

const char* to_string(LegPhase phase) {
  switch (phase) {
    case LegPhase::unknown:
      return "unknown";
    case LegPhase::stance:
      return "stance";
    case LegPhase::swing:
      return "swing";
  }
  return "unknown";
}

const char* to_string(StanceSubPhase sub_phase) {
  switch (sub_phase) {
    case StanceSubPhase::none:
      return "none";
    case StanceSubPhase::heel_contact:
      return "heel_contact";
    case StanceSubPhase::foot_flat:
      return "foot_flat";
    case StanceSubPhase::push_off:
      return "push_off";
    case StanceSubPhase::unresolved:
      return "unresolved";
  }
  return "unresolved";
}

GaitPhaseClassifier::GaitPhaseClassifier(const GaitPhaseClassifierConfig& config)
    : config_(config) {
  const auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("GaitPhaseClassifier: ") + what);
  };
  require(config_.cells_per_foot >= 1 && config_.cells_per_foot <= kMaxCellsPerFoot,
          "cells_per_foot must be 1..8");
  const auto valid_role = [&](int cell) {
    return cell == -1 || (cell >= 0 && static_cast<std::size_t>(cell) < config_.cells_per_foot);
  };
  require(valid_role(config_.heel_cell) && valid_role(config_.toe_cell),
          "heel_cell / toe_cell must be -1 or a cell index below cells_per_foot");
  require(config_.heel_cell == -1 || config_.heel_cell != config_.toe_cell,
          "heel_cell and toe_cell must differ");
  require(config_.load_off_fraction > 0.0 && config_.load_off_fraction < config_.load_on_fraction &&
              config_.load_on_fraction < 1.0,
          "need 0 < load_off_fraction < load_on_fraction < 1 (hysteresis)");
  require(config_.min_stance_onset_s >= 0.0 && config_.min_swing_onset_s >= 0.0 &&
              config_.min_expected_stance_onset_s >= 0.0,
          "debounce durations must be >= 0");
  require(
      config_.expected_heel_strike_progress > 0.0 && config_.expected_heel_strike_progress <= 1.0,
      "expected_heel_strike_progress must lie in (0, 1]");
  require(config_.floor_drop_s > 0.0 && config_.floor_rise_s > 0.0 && config_.loaded_rise_s > 0.0 &&
              config_.loaded_decay_s > 0.0,
          "tracking time constants must be positive");
  require(config_.min_contrast_to_noise > 0.0, "min_contrast_to_noise must be positive");
  require(config_.noise_tracker_step > 0.0 && config_.noise_tracker_step < 1.0,
          "noise_tracker_step must lie in (0, 1)");
  require(config_.stride_period_gain > 0.0 && config_.stride_period_gain <= 1.0,
          "stride_period_gain must lie in (0, 1]");
  require(config_.min_stride_period_s > 0.0 &&
              config_.max_stride_period_s > config_.min_stride_period_s,
          "need 0 < min_stride_period_s < max_stride_period_s");
  require(config_.overdue_stride_factor >= 1.0, "overdue_stride_factor must be >= 1");
  require(config_.max_unmeasured_s >= 0.0 && std::isfinite(config_.max_unmeasured_s),
          "max_unmeasured_s must be >= 0 (0: off)");
}

void GaitPhaseClassifier::seed(CellState& cell, double reading, double time_s) {
  cell = CellState{};
  cell.floor = cell.loaded = cell.previous = reading;
  cell.time_s = time_s;
  cell.seeded = true;
}

void GaitPhaseClassifier::update_cell(CellState& cell, double reading, double dt_s,
                                      LegPhase phase) const {
  const double change = std::abs(reading - cell.previous);
  cell.previous = reading;
  // Median tracker: steps up when the change is above the estimate, down when below; it rests
  // where both are equally likely. The step starts at 1 and falls as 1/n to noise_tracker_step,
  // so the tracker soon forgets its first value (one change, which may be far off).
  if (cell.noise <= 0.0) {
    cell.noise = change;
  } else {
    if (cell.noise_updates < kNoiseTrackerWarmup) ++cell.noise_updates;
    const double step =
        std::max(config_.noise_tracker_step, 1.0 / static_cast<double>(cell.noise_updates));
    cell.noise *= change > cell.noise ? 1.0 + step : 1.0 - std::min(step, 0.5);
  }
  // The floor may rise (offset drift) only while the foot is unloaded or not yet classified; the
  // loaded level may decay only while the foot is loaded or not yet classified.
  if (reading < cell.floor) {
    cell.floor += (reading - cell.floor) * smoothing(dt_s, config_.floor_drop_s);
  } else if (phase != LegPhase::stance) {
    cell.floor += (reading - cell.floor) * smoothing(dt_s, config_.floor_rise_s);
  }
  if (reading > cell.loaded) {
    cell.loaded += (reading - cell.loaded) * smoothing(dt_s, config_.loaded_rise_s);
  } else if (phase != LegPhase::swing) {
    cell.loaded += (reading - cell.loaded) * smoothing(dt_s, config_.loaded_decay_s);
  }
}

void GaitPhaseClassifier::record_heel_strike(FootState& foot, LegPhaseEstimate& leg,
                                             double event_time_s) {
  if (leg.stride_count > 0 && !foot.period_broken) {
    const double period = event_time_s - leg.last_heel_strike_time_s;
    if (period >= config_.min_stride_period_s && period <= config_.max_stride_period_s) {
      leg.stride_period_s =
          leg.progress_valid
              ? leg.stride_period_s + config_.stride_period_gain * (period - leg.stride_period_s)
              : period;
      leg.cycle_frequency_hz = 1.0 / leg.stride_period_s;
      leg.progress_valid = true;
    } else {
      ++foot.counters.rejected_stride_periods;
    }
  }
  foot.period_broken = false;
  leg.last_heel_strike_time_s = event_time_s;
  ++leg.stride_count;
  leg.heel_strike = true;
  foot.overdue_counted = false;
}

void GaitPhaseClassifier::update_foot(FootState& foot, LegPhaseEstimate& leg,
                                      const std::array<double, kMaxCellsPerFoot>& readings,
                                      double time_s) {
  leg.heel_strike = false;
  leg.toe_off = false;
  // Cells adapt with the phase decided at the previous sample; a pending heel-strike candidate
  // counts as loaded so that the first milliseconds of a load do not raise the floor.
  const LegPhase adapt_phase =
      (leg.phase == LegPhase::swing && foot.candidate) ? LegPhase::stance : leg.phase;
  double foot_load = -std::numeric_limits<double>::infinity();
  bool established = false;
  // The foot's newest reading is its seeded cells' newest (a cell's time_s is its last reading's).
  bool any_reading = false;
  double last_reading_s = -std::numeric_limits<double>::infinity();  // none yet: never stale
  for (std::size_t c = 0; c < config_.cells_per_foot; ++c) {
    any_reading |= std::isfinite(readings[c]);
    if (foot.cells[c].seeded) last_reading_s = std::max(last_reading_s, foot.cells[c].time_s);
  }
  if (any_reading) {
    foot.stale = false;
  } else if (std::isfinite(last_reading_s) && config_.max_unmeasured_s > 0.0 &&
             time_s - last_reading_s > config_.max_unmeasured_s) {
    // Stale (header comment): unknown, no load, until the next reading.
    if (!foot.stale) ++foot.counters.stale_episodes;
    foot.stale = true;
    foot.period_broken = true;
    ++foot.counters.stale_samples;
    foot.candidate = false;
    leg.phase = LegPhase::unknown;
  }
  for (std::size_t c = 0; c < config_.cells_per_foot; ++c) {
    CellState& cell = foot.cells[c];
    double reading = readings[c];
    if (!std::isfinite(reading)) {
      // Not measured in this sample (header comment): the cell keeps its state and its load.
      ++foot.counters.non_finite_readings;
      if (cell.established) {
        established = true;
        foot_load = std::max(foot_load, cell.fraction);
      }
      continue;
    }
    if (!cell.seeded) {
      seed(cell, reading, time_s);
      continue;  // its first reading seeds it, as the first sample seeds the others
    }
    // After a gap longer than the stale timeout the trackers step as if max_unmeasured_s had
    // passed: a 2 s silence must not pull a floor 86 % of the way up to a stance reading.
    double dt_s = time_s - cell.time_s;
    if (config_.max_unmeasured_s > 0.0) dt_s = std::min(dt_s, config_.max_unmeasured_s);
    update_cell(cell, reading, dt_s, adapt_phase);
    cell.time_s = time_s;
    const double contrast = cell.loaded - cell.floor;
    cell.established = contrast > config_.min_contrast_to_noise * cell.noise && contrast > 0.0;
    if (cell.established) {
      const double fraction = (reading - cell.floor) / contrast;
      cell.fraction = fraction;
      established = true;
      if (fraction > foot_load) foot_load = fraction;
      if (fraction > config_.load_on_fraction) cell.loaded_flag = true;
      if (fraction < config_.load_off_fraction) cell.loaded_flag = false;
    }
  }
  if (!established || foot.stale) {
    // No usable contrast (not yet seen a step, or standing still for long): keep the last
    // decided phase. Stale: `unknown`, set above.
    leg.load_fraction = 0.0;
  } else {
    leg.load_fraction = foot_load;
    switch (leg.phase) {
      case LegPhase::unknown:
        leg.phase = foot_load >= 0.5 * (config_.load_on_fraction + config_.load_off_fraction)
                        ? LegPhase::stance
                        : LegPhase::swing;
        foot.candidate = false;
        break;
      case LegPhase::swing: {
        // Progress at the candidate's start decides how much evidence a heel strike needs.
        const bool heel_strike_due =
            leg.progress_valid &&
            (foot.candidate ? foot.candidate_start_s : time_s) - leg.last_heel_strike_time_s >=
                config_.expected_heel_strike_progress * leg.stride_period_s;
        const double stance_onset_s =
            heel_strike_due ? config_.min_expected_stance_onset_s : config_.min_stance_onset_s;
        if (!foot.candidate) {
          if (foot_load > config_.load_on_fraction) {
            foot.candidate = true;
            foot.candidate_start_s = time_s;
          }
        } else if (foot_load < config_.load_off_fraction) {
          foot.candidate = false;
          ++foot.counters.rejected_knocks;
        }
        if (foot.candidate && time_s - foot.candidate_start_s >= stance_onset_s) {
          foot.candidate = false;
          leg.phase = LegPhase::stance;
          record_heel_strike(foot, leg, foot.candidate_start_s);
        }
        break;
      }
      case LegPhase::stance:
        if (!foot.candidate) {
          if (foot_load < config_.load_off_fraction) {
            foot.candidate = true;
            foot.candidate_start_s = time_s;
          }
        } else if (foot_load > config_.load_on_fraction) {
          foot.candidate = false;
          ++foot.counters.rejected_unloadings;
        }
        if (foot.candidate && time_s - foot.candidate_start_s >= config_.min_swing_onset_s) {
          foot.candidate = false;
          leg.phase = LegPhase::swing;
          leg.toe_off = true;
          leg.last_toe_off_time_s = foot.candidate_start_s;
        }
        break;
    }
  }

  // Sub-phase from the heel and toe cells' own hysteresis states.
  if (leg.phase != LegPhase::stance) {
    leg.sub_phase = StanceSubPhase::none;
  } else if (config_.heel_cell < 0 || config_.toe_cell < 0) {
    leg.sub_phase = StanceSubPhase::unresolved;
  } else {
    const bool heel = foot.cells[static_cast<std::size_t>(config_.heel_cell)].loaded_flag;
    const bool toe = foot.cells[static_cast<std::size_t>(config_.toe_cell)].loaded_flag;
    if (heel && !toe) {
      leg.sub_phase = StanceSubPhase::heel_contact;
    } else if (heel && toe) {
      leg.sub_phase = StanceSubPhase::foot_flat;
    } else if (toe) {
      leg.sub_phase = StanceSubPhase::push_off;
    } else if (leg.sub_phase == StanceSubPhase::none) {
      leg.sub_phase = StanceSubPhase::unresolved;  // loaded foot, neither cell over threshold
    }
  }

  // Progress since the last heel strike over the filtered stride period.
  leg.progress_clamped = false;
  if (leg.progress_valid) {
    const double elapsed = time_s - leg.last_heel_strike_time_s;
    const double progress = elapsed / leg.stride_period_s;
    if (progress >= 1.0) {
      leg.gait_progress = kLargestProgress;
      leg.progress_clamped = true;
      ++foot.counters.clamped_progress_samples;
    } else {
      leg.gait_progress = progress < 0.0 ? 0.0 : progress;
    }
    if (!foot.overdue_counted && elapsed > config_.overdue_stride_factor * leg.stride_period_s) {
      foot.overdue_counted = true;
      ++foot.counters.overdue_strides;
    }
  }
}

GaitPhaseEstimate GaitPhaseClassifier::step(const FootPressures& pressures, double time_s) {
  if (!std::isfinite(time_s) || (started_ && !(time_s > last_time_s_))) {
    throw std::invalid_argument("GaitPhaseClassifier::step: sample time " + std::to_string(time_s) +
                                " s does not increase (previous " + std::to_string(last_time_s_) +
                                " s)");
  }
  const std::array<const std::array<double, kMaxCellsPerFoot>*, kFootCount> readings{
      &pressures.left, &pressures.right};
  if (!started_) {
    // Seed every tracker with its first (finite) reading: floor and loaded level then separate
    // as the first steps are seen. A cell not measured yet is seeded later (header comment).
    for (std::size_t f = 0; f < kFootCount; ++f) {
      for (std::size_t c = 0; c < config_.cells_per_foot; ++c) {
        const double value = (*readings[f])[c];
        if (std::isfinite(value)) {
          seed(feet_[f].cells[c], value, time_s);
        } else {
          ++feet_[f].counters.non_finite_readings;
        }
      }
    }
    started_ = true;
    last_time_s_ = time_s;
    return estimate_;
  }
  last_time_s_ = time_s;
  for (std::size_t f = 0; f < kFootCount; ++f) {
    update_foot(feet_[f], estimate_.legs[f], *readings[f], time_s);
  }
  return estimate_;
}

}  // namespace exo::gait
