#pragma once
// The controller's safety supervisor: one explicit mode per sample, the reason for it, and the
// limits every command passes through. Part of the controller core (controller_core.hpp), so the
// controller service and the in-process simulator run the same rules; pure (time and inputs are
// arguments), no allocation.
//
// Modes (what the command carries):
//   active    the gains the RL agent chose (learned policy, or exploration before the first one);
//   degraded  the joints' default gains, no learned policy: the agent had no usable action
//             (learning off, policy stale, non-finite action) or the learned gains fail the
//             small-gain check (stability_margin.hpp) while the defaults pass it;
//   passive   zero torque, enable off (the node controllers hold zero torque: actuators compliant);
//   fault     like passive, latched: only a run of good states clears it.
//
// Transitions, checked in this order at every new joint state (step) or timeout (on_state_timeout):
//   -> passive  no joint state for the shell's state timeout (on_state_timeout; reason no_joint_state: the estimator or the bus
//               is gone); no gait phase for gait_timeout where the plant needs one (HUALEX; reason
//               no_gait_phase); a non-finite state (non_finite_state, at once);
//   -> fault    a non-finite state, a joint beyond its range by more than range_fault_margin, or a
//               joint faster than velocity_limit x velocity_fault_factor, for fault_persistence
//               consecutive samples (the reason names which);
//   fault ->    after fault_clear_samples consecutive good states (finite, in range, not too
//               fast): the mode the other rules give (active / degraded);
//   passive ->  at the first good state with a fresh gait phase;
//   active <-> degraded  at every RL step, from the agent's answer and the stability check.
// Every change of mode or reason counts one transition.
//
// Command limits (active and degraded; in order, each counted when it changed the torque):
//   velocity  a joint faster than velocity_limit: torque that accelerates it further is cut to 0;
//   soft stop within soft_stop_margin of a range end (or beyond it): torque that pushes further
//             out is cut to 0; torque back into the range passes;
//   torque    |tau| <= torque_limit;
//   rate      |tau - tau_previous| <= torque_rate_limit x sample period, from 0 after passive or
//             fault (so re-enabling ramps, never jumps).
#include <array>
#include <cstdint>

#include "controller/joint_space_controller.hpp"

namespace exo::controller {

enum class SafetyMode : uint8_t { kActive, kDegraded, kPassive, kFault };
const char* to_string(SafetyMode mode);

enum class SafetyReason : uint8_t {
  kNone,               // active: nothing to report
  kStarting,           // passive: no joint state yet
  kNoJointState,       // passive: none for the state timeout
  kNoGaitPhase,        // passive: none for gait_timeout (the plant needs it)
  kNonFiniteState,     // passive at once; fault when it persists
  kJointRange,         // fault: out of range (beyond the fault margin), persisting
  kJointVelocity,      // fault: too fast, persisting
  kNoLearnedAction,    // degraded: learning off, policy stale or a non-finite action
  kStabilityMargin,    // degraded: the learned gains fail the small-gain check
};
const char* to_string(SafetyReason reason);

struct SafetyLimits {
  std::array<double, kMaxJoints> torque_limit_nm{100.0, 100.0, 100.0, 100.0};
  double torque_rate_limit_nm_per_s = 20000.0;  // 20 N m per 1 ms sample
  std::array<double, kMaxJoints> position_min_rad{-2.0, -2.0, -2.0, -2.0};
  std::array<double, kMaxJoints> position_max_rad{2.0, 2.0, 2.0, 2.0};
  double soft_stop_margin_rad = 0.05;
  std::array<double, kMaxJoints> velocity_limit_rad_s{15.0, 15.0, 15.0, 15.0};
  double range_fault_margin_rad = 0.2;  // beyond the range by this, persisting: fault
  double velocity_fault_factor = 1.5;   // faster than this x the limit, persisting: fault
};

struct SafetySupervisorConfig {
  SafetyLimits limits;
  double sample_period_s = 0.001;  // the rate limit's step (the controller core sets its own)
  double gait_timeout_s = 0.0;  // 0: the plant needs no gait phase
  int fault_persistence_samples = 20;
  int fault_clear_samples = 500;
};

struct SafetyCounters {
  uint64_t transitions = 0;  // changes of mode or reason
  uint64_t passive_samples = 0, fault_samples = 0, degraded_samples = 0;
  uint64_t velocity_cuts = 0, soft_stop_cuts = 0, torque_clips = 0, rate_clips = 0;
};

class SafetySupervisor {
 public:
  // Throws std::invalid_argument for a limit that is not positive, a range with min >= max, or
  // a margin that does not fit inside it.
  explicit SafetySupervisor(const SafetySupervisorConfig& config, int joints);

  // A new joint state: the mode for this sample (before the law runs). `gait_age_s` is how old
  // the newest gait phase is (negative: none yet); used only when gait_timeout_s > 0.
  SafetyMode on_state(const JointStateInput& state, double gait_age_s);
  // The loop waited its state timeout (20 ms by default) without a state: passive.
  void on_state_timeout();
  // At an RL step: whether the agent's gains are in force and whether they pass the stability
  // check. Sets active / degraded when no other rule holds.
  void on_gains(bool learned_action, bool stable);
  // Limits the law's torques in place (active / degraded) or zeroes them (passive / fault).
  void limit(const JointStateInput& state, ControlTorques& torques);

  SafetyMode mode() const { return mode_; }
  SafetyReason reason() const { return reason_; }
  bool enabled() const { return mode_ == SafetyMode::kActive || mode_ == SafetyMode::kDegraded; }
  // Default gains must be used (degraded).
  bool use_default_gains() const { return mode_ == SafetyMode::kDegraded; }
  const SafetyCounters& counters() const { return counters_; }
  const SafetySupervisorConfig& config() const { return config_; }

 private:
  void set(SafetyMode mode, SafetyReason reason);
  // The mode the gain rules give (active or degraded) once nothing unsafe holds.
  void settle();

  SafetySupervisorConfig config_;
  int joints_;
  SafetyMode mode_ = SafetyMode::kPassive;
  SafetyReason reason_ = SafetyReason::kStarting;
  SafetyReason bad_reason_ = SafetyReason::kNone;  // of the current run of bad samples
  int bad_samples_ = 0, good_samples_ = 0;
  bool gains_learned_ = false, gains_stable_ = true, gains_known_ = false;
  std::array<double, kMaxJoints> previous_torque_{};
  SafetyCounters counters_;
};

}  // namespace exo::controller
