#include "controller/safety_supervisor.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace exo::controller {

const char* to_string(SafetyMode mode) {
  switch (mode) {
    case SafetyMode::kActive:
      return "active";
    case SafetyMode::kDegraded:
      return "degraded";
    case SafetyMode::kPassive:
      return "passive";
    case SafetyMode::kFault:
      return "fault";
  }
  return "?";
}

const char* to_string(SafetyReason reason) {
  switch (reason) {
    case SafetyReason::kNone:
      return "";
    case SafetyReason::kStarting:
      return "no joint state yet";
    case SafetyReason::kNoJointState:
      return "no joint state within the state timeout";
    case SafetyReason::kNoGaitPhase:
      return "no gait phase within the gait timeout";
    case SafetyReason::kNonFiniteState:
      return "non-finite joint state";
    case SafetyReason::kJointRange:
      return "joint out of range";
    case SafetyReason::kJointVelocity:
      return "joint velocity above the fault limit";
    case SafetyReason::kNoLearnedAction:
      return "default gains: no usable learned action (learning off, policy stale or non-finite)";
    case SafetyReason::kStabilityMargin:
      return "default gains: the learned gains fail the small-gain stability check";
  }
  return "?";
}

SafetySupervisor::SafetySupervisor(const SafetySupervisorConfig& config, int joints)
    : config_(config), joints_(joints) {
  const auto& l = config_.limits;
  if (joints_ < 1 || joints_ > kMaxJoints) throw std::invalid_argument("safety: 1-4 joints");
  if (!(config_.sample_period_s > 0) || !(config_.gait_timeout_s >= 0) ||
      config_.fault_persistence_samples < 1 || config_.fault_clear_samples < 1) {
    throw std::invalid_argument(
        "safety: sample period > 0, gait timeout >= 0, fault persistence and clear >= 1 sample");
  }
  if (!(l.torque_rate_limit_nm_per_s > 0) || !(l.soft_stop_margin_rad >= 0) ||
      !(l.range_fault_margin_rad >= 0) || !(l.velocity_fault_factor >= 1)) {
    throw std::invalid_argument(
        "safety: torque rate limit > 0, margins >= 0, velocity fault factor >= 1");
  }
  for (int j = 0; j < joints_; ++j) {
    const auto k = static_cast<size_t>(j);
    if (!(l.torque_limit_nm[k] > 0) || !(l.velocity_limit_rad_s[k] > 0) ||
        !(l.position_max_rad[k] - l.position_min_rad[k] > 2 * l.soft_stop_margin_rad)) {
      throw std::invalid_argument("safety: joint " + std::to_string(j) +
                                  ": torque and velocity limits > 0, range wider than twice the "
                                  "soft-stop margin");
    }
  }
}

void SafetySupervisor::set(SafetyMode mode, SafetyReason reason) {
  if (mode != mode_ || reason != reason_) ++counters_.transitions;
  mode_ = mode;
  reason_ = reason;
}

void SafetySupervisor::settle() {
  if (gains_known_ && !gains_learned_) {
    set(SafetyMode::kDegraded, SafetyReason::kNoLearnedAction);
  } else if (gains_known_ && !gains_stable_) {
    set(SafetyMode::kDegraded, SafetyReason::kStabilityMargin);
  } else {
    set(SafetyMode::kActive, SafetyReason::kNone);
  }
}

SafetyMode SafetySupervisor::on_state(const JointStateInput& state, double gait_age_s) {
  const auto& l = config_.limits;
  SafetyReason bad = SafetyReason::kNone;
  for (int j = 0; j < joints_ && bad == SafetyReason::kNone; ++j) {
    const auto k = static_cast<size_t>(j);
    const auto& s = state.joints[k];
    if (!std::isfinite(s.position) || !std::isfinite(s.velocity) || !std::isfinite(s.acceleration)) {
      bad = SafetyReason::kNonFiniteState;
    } else if (s.position < l.position_min_rad[k] - l.range_fault_margin_rad ||
               s.position > l.position_max_rad[k] + l.range_fault_margin_rad) {
      bad = SafetyReason::kJointRange;
    } else if (std::abs(s.velocity) > l.velocity_limit_rad_s[k] * l.velocity_fault_factor) {
      bad = SafetyReason::kJointVelocity;
    }
  }
  if (bad != SafetyReason::kNone) {
    bad_samples_ = bad == bad_reason_ ? bad_samples_ + 1 : 1;
    bad_reason_ = bad;
    good_samples_ = 0;
  } else {
    bad_samples_ = 0;
    bad_reason_ = SafetyReason::kNone;
    ++good_samples_;
  }

  if (mode_ == SafetyMode::kFault && good_samples_ < config_.fault_clear_samples) {
    // Latched; the reason stays the one that caused it.
  } else if (bad != SafetyReason::kNone && bad_samples_ >= config_.fault_persistence_samples) {
    set(SafetyMode::kFault, bad);
  } else if (bad == SafetyReason::kNonFiniteState) {
    set(SafetyMode::kPassive, bad);
  } else if (config_.gait_timeout_s > 0 && (gait_age_s < 0 || gait_age_s > config_.gait_timeout_s)) {
    set(SafetyMode::kPassive, SafetyReason::kNoGaitPhase);
  } else {
    // Out of range or too fast, not yet persisting: the limits cut the torque that makes it worse.
    settle();
  }
  return mode_;
}

void SafetySupervisor::on_state_timeout() {
  if (mode_ != SafetyMode::kFault) set(SafetyMode::kPassive, SafetyReason::kNoJointState);
  good_samples_ = 0;
  previous_torque_.fill(0.0);
}

void SafetySupervisor::on_gains(bool learned_action, bool stable) {
  gains_known_ = true;
  gains_learned_ = learned_action;
  gains_stable_ = stable;
  if (mode_ == SafetyMode::kActive || mode_ == SafetyMode::kDegraded) settle();
}

void SafetySupervisor::limit(const JointStateInput& state, ControlTorques& torques) {
  const auto& l = config_.limits;
  switch (mode_) {
    case SafetyMode::kPassive:
    case SafetyMode::kFault:
      ++(mode_ == SafetyMode::kFault ? counters_.fault_samples : counters_.passive_samples);
      torques.torque.fill(0.0);
      torques.sac.fill(0.0);
      torques.pd.fill(0.0);
      previous_torque_.fill(0.0);
      return;
    case SafetyMode::kDegraded:
      ++counters_.degraded_samples;
      break;
    case SafetyMode::kActive:
      break;
  }
  const double max_step = l.torque_rate_limit_nm_per_s * config_.sample_period_s;
  for (int j = 0; j < joints_; ++j) {
    const auto k = static_cast<size_t>(j);
    const auto& s = state.joints[k];
    double tau = torques.torque[k];
    if (std::abs(s.velocity) > l.velocity_limit_rad_s[k] && tau * s.velocity > 0) {
      tau = 0.0;
      ++counters_.velocity_cuts;
    }
    const bool near_max = s.position > l.position_max_rad[k] - l.soft_stop_margin_rad;
    const bool near_min = s.position < l.position_min_rad[k] + l.soft_stop_margin_rad;
    if ((near_max && tau > 0) || (near_min && tau < 0)) {
      tau = 0.0;
      ++counters_.soft_stop_cuts;
    }
    const double limited = std::clamp(tau, -l.torque_limit_nm[k], l.torque_limit_nm[k]);
    if (limited != tau) ++counters_.torque_clips;
    const double ramped =
        std::clamp(limited, previous_torque_[k] - max_step, previous_torque_[k] + max_step);
    if (ramped != limited) ++counters_.rate_clips;
    torques.torque[k] = ramped;
    previous_torque_[k] = ramped;
  }
}

}  // namespace exo::controller
