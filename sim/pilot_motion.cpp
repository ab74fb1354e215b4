#include "pilot_motion.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

namespace exo::sim {
namespace {

constexpr double kTwoPi = 6.283185307179586;

// Deterministic uniform in [0, 1) from a 64-bit generator (identical on every standard library).
double uniform01(std::mt19937_64& rng) { return (rng() >> 11) * (1.0 / 9007199254740992.0); }

}  // namespace

PilotMotion::PilotMotion(const PilotMotionConfig& config) : config_(config), reference_(config) {
  if (!(config_.variability >= 0 && config_.variability <= 0.3)) {
    throw std::invalid_argument("pilot variability must be in [0, 0.3]");
  }
  std::mt19937_64 rng(config_.seed * 0x9E3779B97F4A7C15ULL + 12345);
  // Weights normalised so each perturbation has an RMS of `variability` (amplitude, relative) and
  // `variability` of a cycle (phase: variability * 2 pi rad).
  for (size_t k = 0; k < 3; ++k) {
    amp_freq_[k] = kTwoPi * (0.05 + 0.25 * uniform01(rng));
    amp_phase_[k] = kTwoPi * uniform01(rng);
    amp_weight_[k] = std::sqrt(2.0 / 3.0) * config_.variability;
    phase_freq_[k] = kTwoPi * (0.05 + 0.25 * uniform01(rng));
    phase_phase_[k] = kTwoPi * uniform01(rng);
    phase_weight_[k] = std::sqrt(2.0 / 3.0) * config_.variability * kTwoPi;
  }
}

rig::PilotSample PilotMotion::actual(double t) const {
  rig::MotionDeviation d;
  for (size_t k = 0; k < 3; ++k) {
    d.gain += amp_weight_[k] * std::sin(amp_freq_[k] * t + amp_phase_[k]);
    d.gain_rate += amp_weight_[k] * amp_freq_[k] * std::cos(amp_freq_[k] * t + amp_phase_[k]);
    d.phase_rad += phase_weight_[k] * std::sin(phase_freq_[k] * t + phase_phase_[k]);
    d.phase_rate_rad_s +=
        phase_weight_[k] * phase_freq_[k] * std::cos(phase_freq_[k] * t + phase_phase_[k]);
  }
  return reference_.sample(t, d);
}

rig::PilotSample PilotMotion::predicted(double t) const { return reference_.sample(t); }

}  // namespace exo::sim
