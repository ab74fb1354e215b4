#include "control/multi_controller.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace exo::control {

bool gains_are_valid(const MultiControllerGains& g) {
  return std::isfinite(g.alpha) && std::isfinite(g.p) && std::isfinite(g.d) && g.alpha >= 1.0 &&
         g.p >= 0.0 && g.d >= 0.0;
}

ControllerMode parse_controller_mode(const char* name) {
  if (std::strcmp(name, "none") == 0) return ControllerMode::kNone;
  if (std::strcmp(name, "sac") == 0) return ControllerMode::kSac;
  if (std::strcmp(name, "pd") == 0) return ControllerMode::kPd;
  if (std::strcmp(name, "multi") == 0) return ControllerMode::kMulti;
  throw std::invalid_argument(std::string("unknown controller '") + name +
                              "' (expected none, sac, pd or multi)");
}

const char* to_string(ControllerMode mode) {
  switch (mode) {
    case ControllerMode::kNone: return "none";
    case ControllerMode::kSac: return "sac";
    case ControllerMode::kPd: return "pd";
    case ControllerMode::kMulti: return "multi";
  }
  return "?";
}

MultiController::MultiController(const MultiControllerConfig& config) : config_(config) {
  if (!(config_.torque_limit_nm > 0) || !std::isfinite(config_.torque_limit_nm)) {
    throw std::invalid_argument("controller: torque limit must be a finite number > 0");
  }
  if (!gains_are_valid(config_.safe_gains)) {
    throw std::invalid_argument("controller: safe gains must have alpha >= 1, P >= 0, D >= 0");
  }
}

MultiControllerOutput MultiController::step(const JointKinematics& state,
                                            const DesiredMotion& desired,
                                            const MultiControllerGains& requested) {
  MultiControllerOutput out;
  if (!std::isfinite(state.position) || !std::isfinite(state.velocity) ||
      !std::isfinite(state.acceleration) || !std::isfinite(desired.position) ||
      !std::isfinite(desired.velocity)) {
    ++invalid_state_steps_;
    out.state_invalid = true;
    return out;  // zero torque: never act on a state we cannot trust
  }
  MultiControllerGains gains = requested;
  if (!gains_are_valid(gains)) {
    ++invalid_gain_steps_;
    gains = config_.safe_gains;
    out.used_safe_gains = true;
  }
  const bool use_sac = config_.mode == ControllerMode::kSac || config_.mode == ControllerMode::kMulti;
  const bool use_pd = config_.mode == ControllerMode::kPd || config_.mode == ControllerMode::kMulti;
  if (use_sac) out.sac_torque = sensitivity_amplification_torque(config_.model, state, gains.alpha);
  if (use_pd) {
    out.pd_torque = auxiliary_pd_torque(gains.p, gains.d, desired, state.position, state.velocity);
  }
  const double total = out.sac_torque + out.pd_torque;
  const double limit = config_.torque_limit_nm;
  out.torque = std::clamp(total, -limit, limit);
  if (out.torque != total) {
    out.saturated = true;
    ++saturations_;
  }
  return out;
}

}  // namespace exo::control
