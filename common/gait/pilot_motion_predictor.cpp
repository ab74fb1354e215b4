#include "gait/pilot_motion_predictor.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

namespace exo::gait {

PilotMotionPredictor::PilotMotionPredictor(GaitPatternGenerator patterns,
                                           const PilotMotionPredictorConfig& config)
    : patterns_(std::move(patterns)),
      config_(config),
      environment_(walking_environment(config.terrain)) {
  if (!(config_.lead_s >= 0.0) || !std::isfinite(config_.lead_s)) {
    throw std::invalid_argument("pilot motion prediction: the lead must be finite and >= 0 s");
  }
  (void)patterns_.predict(environment_, 0.0,
                          1.0);  // throws std::logic_error without a demonstration
}

bool PilotMotionPredictor::predict(double gait_progress, bool progress_valid,
                                   double cycle_frequency_hz, LegJointPrediction& out) const {
  if (!progress_valid || !std::isfinite(gait_progress) || !std::isfinite(cycle_frequency_hz) ||
      !(cycle_frequency_hz > 0.0)) {
    return false;
  }
  const double progress = gait_progress + config_.lead_s * cycle_frequency_hz;
  const auto p =
      patterns_.predict(environment_, progress - std::floor(progress), cycle_frequency_hz);
  out = {p.hip.y, p.hip.yd, p.knee.y, p.knee.yd};
  return true;
}

}  // namespace exo::gait
