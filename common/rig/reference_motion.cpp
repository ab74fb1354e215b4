#include "rig/reference_motion.hpp"

#include <cmath>
#include <stdexcept>

namespace exo::rig {
namespace {

constexpr double kTwoPi = 6.283185307179586;

// Smoothstep from 0 (u <= 0) to 1 (u >= 1) and its integral from 0 to u.
double smoothstep(double u) {
  if (u <= 0) return 0;
  if (u >= 1) return 1;
  return u * u * (3 - 2 * u);
}
double smoothstep_integral(double u) {
  if (u <= 0) return 0;
  if (u >= 1) return 0.5 + (u - 1);
  return u * u * u - 0.5 * u * u * u * u;
}
double smoothstep_rate(double u) {
  if (u <= 0 || u >= 1) return 0;
  return 6 * u * (1 - u);
}

// A step of width w centred at 0: S(tau) and its integral R(tau) = int_{-inf}^{tau} S.
double ramp(double tau, double w) { return smoothstep(tau / w + 0.5); }
double ramp_integral(double tau, double w) { return w * smoothstep_integral(tau / w + 0.5); }

}  // namespace

MotionPattern parse_motion_pattern(const std::string& name) {
  if (name == "sine") return MotionPattern::kSine;
  if (name == "variable") return MotionPattern::kVariable;
  throw std::invalid_argument("unknown pilot '" + name + "' (expected sine or variable)");
}

const char* to_string(MotionPattern p) { return p == MotionPattern::kSine ? "sine" : "variable"; }

ReferenceMotion::ReferenceMotion(const ReferenceMotionConfig& config) : config_(config) {
  if (!(config_.amplitude_rad > 0 && config_.amplitude_rad < 1.5)) {
    throw std::invalid_argument("pilot amplitude must be in (0, 1.5) rad");
  }
  for (double f : {config_.frequency_hz, config_.slow_frequency_hz, config_.fast_frequency_hz}) {
    if (!(f > 0 && f <= 5)) throw std::invalid_argument("pilot frequencies must be in (0, 5] Hz");
  }
  if (config_.cycles_per_segment < 1)
    throw std::invalid_argument("cycles per segment must be >= 1");
}

void ReferenceMotion::nominal_phase(double t, double& phase, double& rate) const {
  if (config_.pattern == MotionPattern::kSine) {
    phase = kTwoPi * config_.frequency_hz * t;
    rate = kTwoPi * config_.frequency_hz;
    return;
  }
  // Frequency f1 for n/f1 seconds, then f2 for n/f2 seconds, smoothstep ramps of width w centred
  // on each switch. The ramps are symmetric, so each period still holds 2n cycles on average.
  const double f1 = config_.slow_frequency_hz, f2 = config_.fast_frequency_hz;
  const double n = config_.cycles_per_segment, w = config_.switch_ramp_s;
  const double t1 = n / f1, period = n / f1 + n / f2, t2 = n / f2, delta = f2 - f1;
  const double k = std::floor(t / period);
  const double tt = t - k * period;
  double cycles = f1 * t;
  double freq = f1;
  // This period's up-switch at t1 and down-switch at its end.
  cycles += delta * (ramp_integral(tt - t1, w) - ramp_integral(tt - period, w));
  freq += delta * (ramp(tt - t1, w) - ramp(tt - period, w));
  if (k >= 1) {
    // Earlier periods' fast segments are complete, except the previous one's down-switch, which
    // straddles tt = 0.
    cycles += delta * (t2 * (k - 1) + ramp_integral(tt + t2, w) - ramp_integral(tt, w));
    freq += delta * (ramp(tt + t2, w) - ramp(tt, w));
  }
  phase = kTwoPi * cycles;
  rate = kTwoPi * freq;
}

PilotSample ReferenceMotion::sample(double t, const MotionDeviation& deviation) const {
  double phase = 0, phase_rate = 0;
  nominal_phase(t, phase, phase_rate);
  phase += deviation.phase_rad;
  phase_rate += deviation.phase_rate_rad_s;
  // Start from standing: the amplitude grows smoothly over the first start_ramp_s seconds.
  double start = 1.0, start_rate = 0.0;
  if (config_.start_ramp_s > 0) {
    const double u = t / config_.start_ramp_s;
    start = smoothstep(u);
    start_rate = smoothstep_rate(u) / config_.start_ramp_s;
  }
  const double a = config_.amplitude_rad;
  const double envelope = a * deviation.gain * start;
  const double envelope_rate = a * (deviation.gain_rate * start + deviation.gain * start_rate);
  return {envelope * std::sin(phase),
          envelope_rate * std::sin(phase) + envelope * phase_rate * std::cos(phase)};
}

}  // namespace exo::rig
