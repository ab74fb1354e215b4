#include "hualex_pilot.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "learning/random.hpp"

namespace exo::sim {
namespace {

constexpr double kReferenceLegLength_m = 0.90;
constexpr double kStairTread_m = 0.28;

double smoothstep(double x, double& slope) {
  x = std::clamp(x, 0.0, 1.0);
  slope = 6.0 * x * (1.0 - x);
  return x * x * (3.0 - 2.0 * x);
}

double reference_frequency_hz(HualexTerrain terrain) {
  switch (terrain) {
    case HualexTerrain::kFlat: return 0.95;
    case HualexTerrain::kSlope: return 0.85;
    case HualexTerrain::kStairs: return 0.72;
  }
  return 0.95;
}

}  // namespace


HualexPilot::HualexPilot(const gait::NormativeGaitData& data,
                         const hualex::PilotAnthropometrics& pilot, const HualexPilotConfig& config,
                         double duration_s)
    : config_(config) {
  if (!(duration_s > 0.0) || !std::isfinite(duration_s)) {
    throw std::invalid_argument("HUALEX pilot: duration must be > 0 s");
  }
  if (!(config.timing_variability >= 0.0 && config.timing_variability < 0.3) ||
      !(config.amplitude_variability >= 0.0 && config.amplitude_variability < 0.3)) {
    throw std::invalid_argument("HUALEX pilot: variabilities must be within [0, 0.3)");
  }
  if (!(config.speed_change_factor > 0.0) || !(config.speed_change_ramp_s >= 0.0) ||
      !(config.stride_frequency_hz >= 0.0)) {
    throw std::invalid_argument(
        "HUALEX pilot: speed change factor must be > 0, ramp and stride frequency >= 0");
  }
  if (!(config.cadence_factor > 0.0) || !std::isfinite(config.cadence_factor)) {
    throw std::invalid_argument("HUALEX pilot: cadence factor must be > 0");
  }
  const gait::GaitCycle& cycle = data.cycle(walking_environment(config.terrain));
  if (cycle.sample_count() < 4) throw std::invalid_argument("HUALEX pilot: gait cycle too short");
  hip_.angle_rad = cycle.hip_rad;
  knee_.angle_rad = cycle.knee_rad;
  for (JointCycle* joint : {&hip_, &knee_}) {
    double sum = 0.0;
    for (double a : joint->angle_rad) sum += a;
    joint->mean_rad = sum / static_cast<double>(joint->angle_rad.size());
  }
  stance_flags_ = cycle.stance;
  stance_fraction_ = static_cast<double>(std::count(stance_flags_.begin(), stance_flags_.end(), true)) /
                     static_cast<double>(stance_flags_.size());

  leg_length_m_ = pilot.thigh_length_m + pilot.shank_length_m + pilot.ankle_height_m;
  base_frequency_hz_ = config.cadence_factor *
                       (config.stride_frequency_hz > 0.0
                            ? config.stride_frequency_hz
                            : reference_frequency_hz(config.terrain) *
                                  std::sqrt(kReferenceLegLength_m / leg_length_m_));
  switch (config.terrain) {
    case HualexTerrain::kFlat: stride_length_m_ = 0.80 * pilot.height_m; break;
    case HualexTerrain::kSlope: stride_length_m_ = 0.70 * pilot.height_m; break;
    case HualexTerrain::kStairs: stride_length_m_ = 2.0 * kStairTread_m; break;
  }

  learning::DeterministicRng rng(config.seed * 0x9E3779B97F4A7C15ULL + 17);
  stride_start_s_.push_back(0.0);
  const double horizon = duration_s + 5.0;
  while (stride_start_s_.back() < horizon) {
    const double t = stride_start_s_.back();
    const double period = (1.0 + config.timing_variability * rng.standard_normal()) /
                          nominal_frequency_hz(t);
    stride_period_s_.push_back(std::max(period, 0.3));
    stride_start_s_.push_back(t + stride_period_s_.back());
  }
  for (auto& amplitudes : amplitude_) {
    amplitudes.resize(stride_period_s_.size() + 3);
    for (double& a : amplitudes) a = 1.0 + config.amplitude_variability * rng.standard_normal();
  }
}

double HualexPilot::nominal_frequency_hz(double time_s) const {
  double ramp = 1.0;
  if (config_.speed_change_ramp_s > 0.0) {
    ramp = std::clamp((time_s - config_.speed_change_time_s) / config_.speed_change_ramp_s, 0.0, 1.0);
  } else {
    ramp = time_s >= config_.speed_change_time_s ? 1.0 : 0.0;
  }
  return base_frequency_hz_ * (1.0 + (config_.speed_change_factor - 1.0) * ramp);
}

void HualexPilot::gait_phase(double time_s, double& phase_strides, double& rate_hz) const {
  // stride_start_s_ is sorted; the stride containing t is the last start <= t.
  const auto it = std::upper_bound(stride_start_s_.begin(), stride_start_s_.end(), time_s);
  long n = static_cast<long>(it - stride_start_s_.begin()) - 1;
  n = std::clamp<long>(n, 0, static_cast<long>(stride_period_s_.size()) - 1);
  const double period = stride_period_s_[static_cast<size_t>(n)];
  rate_hz = 1.0 / period;
  phase_strides = static_cast<double>(n) + (time_s - stride_start_s_[static_cast<size_t>(n)]) / period;
}

double HualexPilot::walking_speed_m_s(double time_s) const {
  double phase = 0.0, rate = 0.0;
  gait_phase(time_s, phase, rate);
  return stride_length_m_ * rate;
}

void HualexPilot::interpolate(const JointCycle& cycle, double progress, double& value,
                              double& slope) {
  const auto n = static_cast<long>(cycle.angle_rad.size());
  const double x = progress * static_cast<double>(n);
  const long i = static_cast<long>(std::floor(x));
  const double u = x - static_cast<double>(i);
  auto at = [&](long k) { return cycle.angle_rad[static_cast<size_t>(((k % n) + n) % n)]; };
  const double p0 = at(i - 1), p1 = at(i), p2 = at(i + 1), p3 = at(i + 2);
  // Catmull-Rom tangents (per sample), cubic Hermite basis.
  const double m1 = 0.5 * (p2 - p0), m2 = 0.5 * (p3 - p1);
  const double u2 = u * u, u3 = u2 * u;
  value = (2 * u3 - 3 * u2 + 1) * p1 + (u3 - 2 * u2 + u) * m1 + (-2 * u3 + 3 * u2) * p2 +
          (u3 - u2) * m2;
  const double d_du = (6 * u2 - 6 * u) * p1 + (3 * u2 - 4 * u + 1) * m1 + (-6 * u2 + 6 * u) * p2 +
                      (3 * u2 - 2 * u) * m2;
  slope = d_du * static_cast<double>(n);
}

double HualexPilot::amplitude(int leg, long stride, double progress, double& slope) const {
  const auto& a = amplitude_[leg];
  const long last = static_cast<long>(a.size()) - 2;
  const long k = std::clamp<long>(stride, 0, last);
  double s_slope = 0.0;
  const double s = smoothstep(progress, s_slope);
  const double from = a[static_cast<size_t>(k)], to = a[static_cast<size_t>(k + 1)];
  slope = (to - from) * s_slope;
  return from + (to - from) * s;
}

HualexLegMotion HualexPilot::leg(int leg, double time_s) const {
  double phase = 0.0, rate = 0.0;
  gait_phase(time_s, phase, rate);
  if (leg == 1) phase += 0.5;  // the right leg runs half a stride after the left
  const double stride = std::floor(phase);
  const double progress = phase - stride;
  double amp_slope = 0.0;
  const double amp = amplitude(leg, static_cast<long>(stride), progress, amp_slope);

  HualexLegMotion m;
  m.gait_progress = progress;
  double value = 0.0, slope = 0.0;
  interpolate(hip_, progress, value, slope);
  m.hip_rad = hip_.mean_rad + amp * (value - hip_.mean_rad);
  m.hip_rate_rad_s = (amp_slope * (value - hip_.mean_rad) + amp * slope) * rate;
  interpolate(knee_, progress, value, slope);
  m.knee_rad = knee_.mean_rad + amp * (value - knee_.mean_rad);
  m.knee_rate_rad_s = (amp_slope * (value - knee_.mean_rad) + amp * slope) * rate;

  const auto n = stance_flags_.size();
  const auto index = std::min(n - 1, static_cast<size_t>(progress * static_cast<double>(n)));
  m.stance = stance_flags_[index];
  m.stance_progress = m.stance ? progress / stance_fraction_ : 0.0;
  return m;
}

}  // namespace exo::sim
