#pragma once
// The pilot's intended hip and knee motion for the auxiliary PD controller: the rhythmic DMPs of
// the terrain, evaluated at the gait classifier's progress and stride frequency, a little ahead.
//
// Why ahead: the classifier reports a heel strike only after the loading heel cell crossed its
// adaptive threshold and the debounce ran out, so its progress lags the pilot. Measured on pilot
// B, flat: the prediction matched the pilot best shifted by 20-25 ms (hip and knee, both legs; RMS
// error 0.043 -> 0.025 rad hip, 0.089 -> 0.048 rad knee), hence the default lead of 20 ms.
#include "gait/gait_pattern_generator.hpp"
#include "gait/terrain.hpp"

namespace exo::gait {

struct PilotMotionPredictorConfig {
  Terrain terrain = Terrain::kFlat;
  double lead_s = 0.02;  // >= 0
};

struct LegJointPrediction {
  double hip_rad = 0.0, hip_rate_rad_s = 0.0;
  double knee_rad = 0.0, knee_rate_rad_s = 0.0;
};

class PilotMotionPredictor {
 public:
  // Throws std::invalid_argument for a negative or non-finite lead, std::logic_error when the
  // patterns have no demonstration of the terrain.
  PilotMotionPredictor(GaitPatternGenerator patterns, const PilotMotionPredictorConfig& config);

  // The prediction for one leg; false (and `out` untouched) without a usable progress: not yet
  // valid, non-finite, or no positive finite stride frequency. Allocation-free, never throws.
  bool predict(double gait_progress, bool progress_valid, double cycle_frequency_hz,
               LegJointPrediction& out) const;

  const PilotMotionPredictorConfig& config() const { return config_; }

 private:
  GaitPatternGenerator patterns_;
  PilotMotionPredictorConfig config_;
  WalkingEnvironment environment_;
};

}  // namespace exo::gait
