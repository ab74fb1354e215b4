#pragma once
// The joints' absolute encoders: one revolution is 2^bits ticks, 0 ticks is the joint zero, and
// negative angles wrap to the top of the range (two's-complement style modulo 2^bits).
//
// The 1-DOF rig's encoder has kEncoderBits (17) bits, HUALEX's four have kHualexEncoderBits (19):
// at 17 the estimator's quantisation noise leaves SAC short of the HUALEX goal (README,
// "Assistance, measured"). The JointFeedback frame carries every angle in kFeedbackTickBits (19)
// ticks whatever the encoder resolves (can/protocol.hpp, kEncoderTickBits): a node sends its ticks
// with to_feedback_ticks() and the estimator reads them back with from_feedback_ticks() at the
// encoder's resolution, which its noise model needs. The in-process simulations can model other
// encoders (`exo-sim run --encoder-bits N`).
#include <cstdint>

namespace exo::estimation {

inline constexpr int32_t kEncoderBits = 17;        // the 1-DOF rig's (and the default)
inline constexpr int32_t kHualexEncoderBits = 19;  // HUALEX's four joints
inline constexpr int32_t kFeedbackTickBits = 19;   // the JointFeedback frame's scale
inline constexpr int32_t kTicksPerRevolution = 1 << kEncoderBits;  // 131072
inline constexpr double kRadiansPerTick = 6.283185307179586 / kTicksPerRevolution;
// The resolutions the functions below accept (a 10-bit encoder is coarser than any joint uses;
// 24 bits keeps ticks and their differences well inside int32).
inline constexpr int32_t kMinEncoderBits = 10;
inline constexpr int32_t kMaxEncoderBits = 24;

constexpr bool valid_encoder_bits(int32_t bits) {
  return bits >= kMinEncoderBits && bits <= kMaxEncoderBits;
}
// The resolutions a feedback frame can carry: valid_encoder_bits() and at most its 19 bits.
constexpr bool fits_feedback_frame_bits(int32_t bits) {
  return valid_encoder_bits(bits) && bits <= kFeedbackTickBits;
}
constexpr int32_t ticks_per_revolution(int32_t bits) { return int32_t{1} << bits; }
constexpr double radians_per_tick(int32_t bits) {
  return 6.283185307179586 / ticks_per_revolution(bits);
}

// Quantises an angle (rad) to the ticks a `bits`-bit encoder reports (0 .. 2^bits - 1). `bits`
// must be valid_encoder_bits().
int32_t angle_to_ticks(double angle_rad, int32_t bits = kEncoderBits);

// A `bits`-bit reading in the feedback frame's 19-bit scale (ticks << (19 - bits)); -1 (nothing to
// send) when `bits` is not fits_feedback_frame_bits() or `ticks` is outside
// 0 .. 2^bits - 1.
int32_t to_feedback_ticks(int32_t ticks, int32_t bits);
// A feedback frame's 19-bit value as a `bits`-bit reading, rounded to the nearest tick of that
// encoder (modulo 2^bits): exact for what to_feedback_ticks() sent. -1 (an out-of-range reading,
// which the estimator rejects) when `feedback_ticks` is outside 0 .. 2^19 - 1 or `bits` is not
// fits_feedback_frame_bits().
int32_t from_feedback_ticks(int32_t feedback_ticks, int32_t bits);

// Shortest signed difference b - a of two tick readings, in (-2^(bits-1), 2^(bits-1)].
int32_t tick_difference(int32_t from, int32_t to, int32_t bits = kEncoderBits);

}  // namespace exo::estimation
