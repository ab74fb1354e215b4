#pragma once
// Core of exo-gait: SensorFrame plantar pressures -> per-leg gait phase. Pure (no DDS, no
// clock), around gait::GaitPhaseClassifier.
//
// Cells: SensorFrame.plantar_pressure is (left heel, left toe, right heel, right toe), so each
// foot has two cells, heel = 0, toe = 1 (sub-phases are resolved; only stance/swing and progress
// go into GaitPhase). Time is the nodes' sample clock, t = sample_index x 1 ms, so a real-time
// and a lock-step run classify identically. The classifier needs strictly increasing time: a
// frame whose index did not advance (booting nodes keep index 0, lock-step re-sends, a late
// reordered frame) is not classified; the current estimate is returned again with the frame's
// index (counted). An index far behind the last one means the nodes restarted: the classifier
// starts afresh.
//
// The 1-DOF rig has no feet: exo-gait is not needed there (it exits at startup, see main.cpp).
//
// A plantar value of NaN means "not measured": the gateway sends a leg's plantar frame (100 Hz)
// in the SensorFrame of the cycle it arrived in and NaN in the others, and before the first. The
// frame is classified; the classifier leaves that cell as it was (gait::GaitPhaseClassifier), and
// the frame is counted in pressure_unmeasured (so 9 in 10 frames on the cluster). Repeating the
// newest value instead (and a stand-in 0 before the first) made the classifier count repeats as
// measured changes of 0 and seed a cell below its sensor's offset: a swinging foot read as loaded.
//
// Input checks (a buggy or compromised gateway; the shell logs the counters when they grow): a
// frame with a plantar value that is infinite, negative or above the 12-bit ADC's 4095 counts, a
// joint_count other than 4, a node_status value no node sends (> 6), or stamped more than
// max_future_stamp_ns after it was received (when the shell passes both) is rejected whole: not
// classified, the sample clock does not move, nothing to publish (rejected() is true).
// The newest rejection's reason and frame index: counters().last_rejection (GaitStatus).
#include <array>
#include <cstdint>

#include "can/sensor_frame_checks.hpp"
#include "gait/gait_phase_classifier.hpp"

namespace exo::gait {

struct GaitCoreConfig {
  gait::GaitPhaseClassifierConfig classifier = default_classifier_config();
  double sample_period_s = 0.001;
  std::uint64_t restart_backstep_samples = 1000;
  std::uint64_t max_future_stamp_ns = 1'000'000'000;
  double max_pressure_counts = 4095.0;  // can::kMaxPlantarCounts

  static gait::GaitPhaseClassifierConfig default_classifier_config() {
    gait::GaitPhaseClassifierConfig c;
    c.cells_per_foot = 2;
    c.heel_cell = 0;
    c.toe_cell = 1;
    return c;
  }
};

struct PlantarSample {
  std::array<double, 4> pressure{};  // left heel, left toe, right heel, right toe; sensor units
  std::uint64_t sample_index = 0;
  std::uint32_t joint_count = 4;
  std::array<std::uint8_t, 4> node_status{};  // can::NodeStatus values (0..6)
  std::uint64_t stamp_ns = 0;                 // the frame's header stamp (CLOCK_MONOTONIC)
  std::uint64_t received_ns = 0;              // when it arrived (0: the future-stamp check is off)
};

struct GaitPhaseSample {
  gait::LegPhase left = gait::LegPhase::unknown;
  gait::LegPhase right = gait::LegPhase::unknown;
  double left_progress = 0.0;   // [0, 1) from heel strike; 0 until a stride period is known
  double right_progress = 0.0;
  bool left_progress_valid = false;
  bool right_progress_valid = false;
  double left_cycle_frequency_hz = 0.0;  // 0 while the stride period is unknown
  double right_cycle_frequency_hz = 0.0;
  double left_load_fraction = 0.0;  // the classifier's normalised foot loads (0 while unknown)
  double right_load_fraction = 0.0;
  std::uint64_t sample_index = 0;
};

struct GaitCoreCounters : can::SensorFrameRejections {
  std::uint64_t frames = 0;
  std::uint64_t repeated_frames = 0;  // index not advanced: not classified
  std::uint64_t restarts = 0;
  std::uint64_t left_strides = 0;
  std::uint64_t right_strides = 0;
  // Rejected frames by reason (see "Input checks"): these and can::SensorFrameRejections'.
  std::uint64_t pressure_invalid = 0;
  // Classified frames with a NaN (not measured in that cycle) plantar value: not a rejection.
  std::uint64_t pressure_unmeasured = 0;
  std::uint64_t rejected_frames() const {
    return pressure_invalid + joint_count_mismatches + node_status_invalid + future_stamps;
  }
};

class GaitCore {
 public:
  // Throws std::invalid_argument for an inconsistent classifier configuration.
  explicit GaitCore(const GaitCoreConfig& config = {});

  // One SensorFrame. Allocation-free. A rejected frame changes nothing and returns the previous
  // output; rejected() tells.
  const GaitPhaseSample& step(const PlantarSample& frame);
  bool rejected() const { return rejected_; }

  const GaitPhaseSample& output() const { return output_; }
  const GaitCoreCounters& counters() const { return counters_; }
  const gait::GaitPhaseClassifier& classifier() const { return classifier_; }

 private:
  GaitCoreConfig config_;
  gait::GaitPhaseClassifier classifier_;
  bool started_ = false;
  bool rejected_ = false;
  std::uint64_t last_index_ = 0;
  GaitPhaseSample output_{};
  GaitCoreCounters counters_{};
};

}  // namespace exo::gait
