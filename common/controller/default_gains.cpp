#include "controller/default_gains.hpp"

namespace exo::controller {

control::MultiControllerGains one_dof_default_gains(control::ControllerMode mode) {
  switch (mode) {
    case control::ControllerMode::kNone:
      return {1.0, 0.0, 0.0};
    case control::ControllerMode::kSac:
      return {4.0, 0.0, 0.0};
    case control::ControllerMode::kPd:
      return {1.0, 60.0, 2.0};
    case control::ControllerMode::kMulti:
      return {4.0, 20.0, 1.0};
  }
  return {};
}

control::MultiControllerGains hualex_default_gains(control::ControllerMode mode, int joint) {
  const bool hip = joint % 2 == 0;
  switch (mode) {
    case control::ControllerMode::kNone:
      return {1.0, 0.0, 0.0};
    case control::ControllerMode::kSac:
      return {4.0, 0.0, 0.0};
    case control::ControllerMode::kPd:
      return hip ? control::MultiControllerGains{1.0, 150.0, 5.0}
                 : control::MultiControllerGains{1.0, 50.0, 1.5};
    case control::ControllerMode::kMulti:
      return hip ? control::MultiControllerGains{4.0, 60.0, 2.0}
                 : control::MultiControllerGains{4.0, 20.0, 0.8};
  }
  return {};
}

}  // namespace exo::controller
