#include "estimation/absolute_encoder.hpp"

#include <cmath>

namespace exo::estimation {

int32_t angle_to_ticks(double angle_rad, int32_t bits) {
  const int64_t per_revolution = ticks_per_revolution(bits);
  const auto ticks = static_cast<int64_t>(std::llround(angle_rad / radians_per_tick(bits)));
  int64_t wrapped = ticks % per_revolution;
  if (wrapped < 0) wrapped += per_revolution;
  return static_cast<int32_t>(wrapped);
}

namespace {

// The resolutions the feedback frame can carry, and a reading's range at one of them.
bool fits_feedback_frame(int32_t ticks, int32_t bits) {
  return fits_feedback_frame_bits(bits) && ticks >= 0 && ticks < ticks_per_revolution(bits);
}

}  // namespace

int32_t to_feedback_ticks(int32_t ticks, int32_t bits) {
  return fits_feedback_frame(ticks, bits) ? ticks << (kFeedbackTickBits - bits) : -1;
}

int32_t from_feedback_ticks(int32_t feedback_ticks, int32_t bits) {
  if (!fits_feedback_frame(feedback_ticks, kFeedbackTickBits) || !fits_feedback_frame_bits(bits)) {
    return -1;
  }
  const int32_t shift = kFeedbackTickBits - bits;
  const int32_t half = shift == 0 ? 0 : int32_t{1} << (shift - 1);
  return ((feedback_ticks + half) >> shift) & (ticks_per_revolution(bits) - 1);
}

int32_t tick_difference(int32_t from, int32_t to, int32_t bits) {
  const int32_t per_revolution = ticks_per_revolution(bits);
  int32_t d = (to - from) % per_revolution;
  if (d > per_revolution / 2) d -= per_revolution;
  if (d <= -per_revolution / 2) d += per_revolution;
  return d;
}

}  // namespace exo::estimation
