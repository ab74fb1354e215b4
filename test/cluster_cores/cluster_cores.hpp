#pragma once
// The simulated HUALEX cluster's 1 kHz chain in one process, on a simulated clock: the cores the
// seven processes run (exo-sim-nodes' NodeEmulator with the HUALEX node plant, GatewayCore,
// EstimatorCore, GaitCore, ControllerCore with HUALEX's law and the shell's safety limits), wired
// the way their shells wire them, so a stall of any of them can be reproduced deterministically.
//
// What stands in for the transports (the only parts that are not the real thing):
//   CAN bus (udp)      a queue per receiver: frames wait while the receiver stalls (a socket
//                      buffer), nothing is lost;
//   sensor_frame       BEST_EFFORT, KEEP_LAST 1 readers with a callback (exo-estimator,
//                      exo-gait): a running reader takes every sample as it is published; a
//                      stalled one keeps only the newest, which it takes when it runs again;
//   joint_state,       the controller's rt::Mailbox: the control loop takes the newest state
//   gait_phase         once per pass, the newest gait phase with its arrival time.
// Time: each millisecond the nodes tick at +0 us (sample instant), the gateway runs at +50 us
// (frames in, poll, samples out), the estimator and the classifier at +100 us, the control loop at
// +300 us, the gateway again at +400 us (commands in, frames out), so a command reaches the nodes
// before their next tick, as in the measured cluster (e2e median ~300 us).
//
// A stall (Stall) makes a component do nothing for its duration: the nodes skip the ticks (their
// loop skips ahead after an overrun: the plant does not move), the gateway neither reads nor
// polls (then it reads the whole backlog in one pass, as its shell's drain loop does), the
// estimator and the classifier miss the samples published meanwhile except the newest, the
// control loop neither steps nor times out. kMachine stalls every component at once.
#include <array>
#include <cstdint>
#include <vector>

#include "control/multi_controller_gains.hpp"
#include "controller/safety_supervisor.hpp"
#include "hualex/assets.hpp"

namespace exo::test {

enum class StalledComponent : std::uint8_t {
  kNodes,
  kGateway,
  kEstimator,
  kGait,
  kController,
  kMachine
};
const char* to_string(StalledComponent component);

struct Stall {
  StalledComponent component = StalledComponent::kGateway;
  double start_s = 0.0;
  double duration_s = 0.0;
};

// A real over-velocity: a runaway actuator adds this torque at the nodes over the interval.
struct ActuatorRunaway {
  int joint = 0;
  double start_s = 0.0;
  double duration_s = 0.0;
  double extra_torque_nm = 0.0;
};

struct ClusterCoresConfig {
  std::uint64_t seed = 1;    // the nodes' (pilot schedule, sensor noise), as exo-demo --seed
  double model_error = 0.0;  // as exo-demo --model-error
  // Every joint's gains (no agent: the controller core runs them as its defaults).
  control::MultiControllerGains gains{4.5, 100.0, 4.0};
  std::vector<Stall> stalls;
  std::vector<ActuatorRunaway> runaways;
};

// One millisecond, as seen after the control loop's pass.
struct ClusterCoresSample {
  double time_s = 0.0;
  std::uint64_t node_sample = 0;               // the nodes' sample index
  std::array<double, 4> exo_velocity{};        // the plant's truth, rad/s
  std::uint64_t estimate_sample = 0;           // the sample index of the newest JointState
  std::array<double, 4> estimated_velocity{};  // the newest JointState, rad/s
  std::array<double, 4> estimated_acceleration{};
  std::array<double, 4> sac_torque{};      // the newest command's, N m
  std::array<double, 4> applied_torque{};  // what the nodes applied at their last tick
  controller::SafetyMode mode = controller::SafetyMode::kPassive;
  controller::SafetyReason reason = controller::SafetyReason::kStarting;
  bool command_enabled = false;
};

struct ClusterCoresResult {
  std::vector<ClusterCoresSample> trace;  // one per simulated millisecond
  bool plant_diverged = false;
  std::uint64_t commands = 0, disabled_commands = 0;  // the controller's, as its stopped line
  std::uint64_t velocity_fault_samples = 0;           // samples in fault for joint velocity
  std::uint64_t gateway_outputs_dropped = 0, gateway_samples_dropped = 0, gateway_node_timeouts = 0;
  std::uint64_t estimator_skipped_samples = 0, estimator_long_gaps = 0;
  std::uint64_t estimator_rejected_readings = 0;
};

// Runs the chain for duration_s of simulated time. Throws std::invalid_argument for a bad
// configuration.
ClusterCoresResult run_cluster_cores(const hualex::HualexAssets& assets,
                                     const ClusterCoresConfig& config, double duration_s);

}  // namespace exo::test
