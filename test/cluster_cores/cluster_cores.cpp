#include "cluster_cores.hpp"

#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>

#include "can/protocol.hpp"
#include "controller/controller_core.hpp"
#include "controller/hualex_joint_controller.hpp"
#include "controller/stability_margin.hpp"
#include "estimator_core.hpp"
#include "gait_core.hpp"
#include "gateway_core.hpp"
#include "hualex/pilot.hpp"
#include "hualex/pilot_scaling.hpp"
#include "nodes/hualex_node_plant.hpp"
#include "nodes/node_emulator.hpp"

namespace exo::test {

const char* to_string(StalledComponent component) {
  switch (component) {
    case StalledComponent::kNodes:
      return "nodes";
    case StalledComponent::kGateway:
      return "gateway";
    case StalledComponent::kEstimator:
      return "estimator";
    case StalledComponent::kGait:
      return "gait";
    case StalledComponent::kController:
      return "controller";
    case StalledComponent::kMachine:
      return "machine";
  }
  return "?";
}

namespace {

constexpr std::uint64_t kMillisecond_ns = 1'000'000;
// Offsets of each component's pass within a millisecond (header comment).
constexpr std::uint64_t kGatewayFramesAt_ns = 50'000;
constexpr std::uint64_t kSubscribersAt_ns = 100'000;
constexpr std::uint64_t kControllerAt_ns = 300'000;
constexpr std::uint64_t kGatewayCommandsAt_ns = 400'000;
constexpr std::uint64_t kStateTimeout_ns =
    20 * kMillisecond_ns;  // controller.yaml state_timeout_ms

// The HUALEX node plant with an optional runaway actuator torque added at the nodes.
class RunawayPlant final : public sim::NodePlant {
 public:
  RunawayPlant(sim::NodePlant& plant, const std::vector<ActuatorRunaway>& runaways)
      : plant_(plant), runaways_(runaways) {}
  int joint_count() const override { return plant_.joint_count(); }
  double time_s() const override { return plant_.time_s(); }
  void step(const std::array<double, sim::kMaxNodeJoints>& torque_nm, double dt_s) override {
    std::array<double, sim::kMaxNodeJoints> applied = torque_nm;
    const double t = plant_.time_s();
    for (const auto& r : runaways_) {
      if (t >= r.start_s && t < r.start_s + r.duration_s) {
        applied[static_cast<std::size_t>(r.joint)] += r.extra_torque_nm;
      }
    }
    plant_.step(applied, dt_s);
  }
  sim::NodeSensorReadings sense() const override { return plant_.sense(); }
  sim::NodeTruth truth() const override { return plant_.truth(); }
  bool diverged() const override { return plant_.diverged(); }

 private:
  sim::NodePlant& plant_;
  const std::vector<ActuatorRunaway>& runaways_;
};

controller::LegPhaseInput to_leg_phase_input(gait::LegPhase phase) {
  return phase == gait::LegPhase::stance  ? controller::LegPhaseInput::kStance
         : phase == gait::LegPhase::swing ? controller::LegPhaseInput::kSwing
                                          : controller::LegPhaseInput::kUnknown;
}

// exo-controller's to_gait_input of the GaitPhase exo-gait publishes.
controller::GaitInput to_gait_input(const gait::GaitPhaseSample& g) {
  controller::GaitInput input;
  input.valid = true;
  input.phase = {to_leg_phase_input(g.left), to_leg_phase_input(g.right)};
  input.progress = {g.left_progress, g.right_progress};
  input.progress_valid = {g.left_progress_valid, g.right_progress_valid};
  input.cycle_frequency_hz = {g.left_cycle_frequency_hz, g.right_cycle_frequency_hz};
  input.load_fraction = {g.left_load_fraction, g.right_load_fraction};
  return input;
}

// The SensorFrame message between exo-gateway and its readers carries floats for the plantar and
// IMU values (idl/common.idl): the same conversions here.
estimator::SensorSample to_estimator_sample(const gateway::SensorSample& s, std::uint64_t now_ns) {
  estimator::SensorSample out;
  out.joint_count = s.joint_count;
  out.encoder_ticks = s.encoder_ticks;
  out.node_ok_mask = s.node_ok_mask;
  for (std::size_t i = 0; i < 3; ++i) {
    out.imu_acceleration_mps2[i] = s.imu_acceleration_mps2[i];
    out.imu_angular_rate_radps[i] = s.imu_angular_rate_radps[i];
  }
  out.sample_index = s.sample_index;
  out.node_status = s.node_status;
  out.stamp_ns = s.stamp_ns;
  out.received_ns = now_ns;
  return out;
}

gait::PlantarSample to_plantar_sample(const gateway::SensorSample& s, std::uint64_t now_ns) {
  gait::PlantarSample out;
  for (std::size_t i = 0; i < 4; ++i) out.pressure[i] = s.plantar_pressure[i];
  out.sample_index = s.sample_index;
  out.joint_count = s.joint_count;
  out.node_status = s.node_status;
  out.stamp_ns = s.stamp_ns;
  out.received_ns = now_ns;
  return out;
}

bool is_stalled(const ClusterCoresConfig& config, StalledComponent component,
                std::uint64_t now_ns) {
  const double t = static_cast<double>(now_ns) * 1e-9;
  for (const auto& s : config.stalls) {
    if ((s.component == component || s.component == StalledComponent::kMachine) && t >= s.start_s &&
        t < s.start_s + s.duration_s) {
      return true;
    }
  }
  return false;
}

}  // namespace

ClusterCoresResult run_cluster_cores(const hualex::HualexAssets& assets,
                                     const ClusterCoresConfig& config, double duration_s) {
  if (!(duration_s > 0.0)) throw std::invalid_argument("cluster cores: duration must be > 0 s");
  for (const auto& s : config.stalls) {
    if (!(s.start_s >= 0.0) || !(s.duration_s > 0.0))
      throw std::invalid_argument("cluster cores: a stall needs start >= 0 and duration > 0");
  }
  for (const auto& r : config.runaways) {
    if (r.joint < 0 || r.joint > 3)
      throw std::invalid_argument("cluster cores: runaway joint 0..3");
  }

  // exo-sim-nodes --plant hualex --seed S --model-error E (pilot B, flat ground).
  const hualex::PilotAnthropometrics pilot = hualex::standard_pilot(hualex::PilotId::kB);
  const hualex::ExoModel identified = hualex::scale_to_pilot(assets.nominal_exo, pilot);
  sim::HualexPlantConfig plant_config;
  plant_config.model_error = config.model_error;
  plant_config.pilot_motion.seed = config.seed;
  plant_config.pilot_motion.terrain = gait::Terrain::kFlat;
  plant_config.sensor_seed = config.seed;
  plant_config.max_duration_s = duration_s + 1.0;
  sim::HualexNodePlant hualex_plant(identified, pilot, assets.gait_data, plant_config);
  RunawayPlant plant(hualex_plant, config.runaways);
  sim::NodeEmulator nodes(plant, sim::NodeEmulatorConfig{});  // real time, 20 ms watchdog

  // exo-controller --plant hualex --mode realtime, controller.yaml's safety settings.
  controller::HualexJointControllerConfig law_config;
  auto law = std::make_unique<controller::HualexJointController>(assets, law_config);
  const controller::SafetyLimits actuator =
      controller::hualex_safety_limits(law->controller().config());
  controller::ControllerCoreConfig core_config;
  core_config.default_gains = controller::ControllerCoreConfig::uniform_gains(config.gains);
  core_config.safety.limits.torque_limit_nm = actuator.torque_limit_nm;
  core_config.safety.limits.torque_rate_limit_nm_per_s = actuator.torque_rate_limit_nm_per_s;
  core_config.safety.fault_persistence_samples = 20;
  core_config.safety.fault_clear_samples = 500;
  core_config.safety.gait_timeout_s = 0.020;
  core_config.stability_check = controller::StabilityCheck::kReport;  // auto on HUALEX
  core_config.stability_models = controller::stability_models_for("hualex");
  controller::ControllerCore core(core_config, std::move(law));

  // exo-gateway --joints 4 with the plant's torque limits; exo-estimator; exo-gait.
  gateway::GatewayConfig gateway_config;
  for (std::size_t j = 0; j < 4; ++j)
    gateway_config.torque_limit_Nm[j] = actuator.torque_limit_nm[j];
  gateway::GatewayCore gateway(gateway_config);
  estimator::EstimatorCore estimator{estimator::EstimatorConfig{}};
  gait::GaitCore classifier{gait::GaitCoreConfig{}};

  // The transports.
  std::vector<can_frame> to_gateway, to_nodes;    // the CAN bus, per receiver
  std::vector<gateway::CommandRequest> commands;  // joint_command (reliable, queued)
  std::optional<gateway::SensorSample> estimator_slot, gait_slot;  // KEEP_LAST 1 while stalled
  std::optional<estimator::JointStateSample> state_mailbox;
  estimator::JointStateSample newest_state{};
  controller::GaitInput gait_input;
  bool have_gait = false;
  std::uint64_t gait_received_ns = 0;

  ClusterCoresResult result;
  const auto steps = static_cast<std::uint64_t>(std::llround(duration_s * 1000.0));
  result.trace.reserve(static_cast<std::size_t>(steps));

  auto estimator_take = [&](const gateway::SensorSample& s, std::uint64_t now) {
    const auto& out = estimator.step(to_estimator_sample(s, now));
    if (!estimator.rejected()) state_mailbox = out;
  };
  auto gait_take = [&](const gateway::SensorSample& s, std::uint64_t now) {
    const auto& out = classifier.step(to_plantar_sample(s, now));
    if (!classifier.rejected()) {
      gait_input = to_gait_input(out);
      have_gait = true;
      gait_received_ns = now;
    }
  };
  // A reader that runs again first takes what its history kept.
  auto run_subscribers = [&](std::uint64_t now) {
    if (estimator_slot && !is_stalled(config, StalledComponent::kEstimator, now)) {
      estimator_take(*estimator_slot, now);
      estimator_slot.reset();
    }
    if (gait_slot && !is_stalled(config, StalledComponent::kGait, now)) {
      gait_take(*gait_slot, now);
      gait_slot.reset();
    }
  };
  auto publish_sensor_frame = [&](const gateway::SensorSample& s, std::uint64_t now) {
    run_subscribers(now);
    if (is_stalled(config, StalledComponent::kEstimator, now)) {
      estimator_slot = s;
    } else {
      estimator_take(s, now);
    }
    if (is_stalled(config, StalledComponent::kGait, now)) {
      gait_slot = s;
    } else {
      gait_take(s, now);
    }
  };
  // One pass of exo-gateway's loop: the frames queued, the commands queued, poll, send, publish.
  auto gateway_pass = [&](std::uint64_t now) {
    if (is_stalled(config, StalledComponent::kGateway, now)) return;
    for (const auto& frame : to_gateway) gateway.on_frame_received(frame, now);
    to_gateway.clear();
    for (const auto& command : commands) gateway.on_command(command, now);
    commands.clear();
    gateway.poll(now);
    can_frame frame{};
    while (gateway.take_frame_to_send(frame)) {
      gateway.on_frame_sent(frame, now);
      to_nodes.push_back(frame);
    }
    gateway::SensorSample sample;
    while (gateway.take_sample(sample)) publish_sensor_frame(sample, now);
    gateway::GatewayEvent event;
    while (gateway.take_event(event)) {
    }
  };

  std::uint64_t last_state_sample = 0;
  std::uint64_t controller_waiting_since_ns = 0;
  controller::ControllerStepOutput last_output{};
  auto send_command = [&](const controller::ControllerStepOutput& out, std::uint64_t sample_index) {
    gateway::CommandRequest command;
    command.joint_count = 4;
    command.torque_Nm = out.torques.torque;
    command.enable = out.enable;
    command.sample_index = sample_index;
    commands.push_back(command);
    ++result.commands;
    if (!out.enable) ++result.disabled_commands;
    last_output = out;
  };
  // One pass of exo-controller's loop: the newest state if one came, else the state timeout.
  auto controller_pass = [&](std::uint64_t now) {
    if (is_stalled(config, StalledComponent::kController, now)) return;
    if (state_mailbox) {
      newest_state = *state_mailbox;
      state_mailbox.reset();
      controller::JointStateInput input;
      input.sample_index = newest_state.sample_index;
      input.joint_count = 4;
      for (std::size_t j = 0; j < 4; ++j) {
        input.joints[j] = {newest_state.position_rad[j], newest_state.velocity_radps[j],
                           newest_state.acceleration_radps2[j]};
      }
      const double gait_age_s =
          have_gait ? static_cast<double>(now - std::min(now, gait_received_ns)) * 1e-9 : -1.0;
      const auto out = core.step(input, gait_input, controller::TruthInput{},
                                 static_cast<double>(now) * 1e-9, gait_age_s);
      send_command(out, input.sample_index);
      last_state_sample = input.sample_index;
      controller_waiting_since_ns = now;
    } else if (now - controller_waiting_since_ns >= kStateTimeout_ns) {
      send_command(core.on_state_timeout(), last_state_sample);
      controller_waiting_since_ns = now;
    }
  };

  bool nodes_started = false;
  for (std::uint64_t k = 0; k < steps; ++k) {
    const std::uint64_t t0 = k * kMillisecond_ns;
    if (!is_stalled(config, StalledComponent::kNodes, t0)) {
      for (const auto& frame : to_nodes) nodes.on_frame(frame);
      to_nodes.clear();
      if (!nodes_started) {
        nodes.start();
        nodes_started = true;
      } else {
        nodes.realtime_tick();
      }
      can_frame frame{};
      while (nodes.take_frame(frame)) to_gateway.push_back(frame);
    }
    gateway_pass(t0 + kGatewayFramesAt_ns);
    run_subscribers(t0 + kSubscribersAt_ns);
    controller_pass(t0 + kControllerAt_ns);
    gateway_pass(t0 + kGatewayCommandsAt_ns);

    ClusterCoresSample s;
    s.time_s = static_cast<double>(t0) * 1e-9;
    s.node_sample = nodes.sample_index();
    const sim::NodeTruth truth = plant.truth();
    s.estimate_sample = newest_state.sample_index;
    for (std::size_t j = 0; j < 4; ++j) {
      s.exo_velocity[j] = truth.exo_velocity[j];
      s.estimated_velocity[j] = newest_state.velocity_radps[j];
      s.estimated_acceleration[j] = newest_state.acceleration_radps2[j];
      s.sac_torque[j] = last_output.torques.sac[j];
      s.applied_torque[j] = nodes.applied_torque()[j];
    }
    s.mode = core.safety().mode();
    s.reason = core.safety().reason();
    s.command_enabled = last_output.enable;
    if (s.mode == controller::SafetyMode::kFault &&
        s.reason == controller::SafetyReason::kJointVelocity)
      ++result.velocity_fault_samples;
    result.trace.push_back(s);
    if (plant.diverged()) {
      result.plant_diverged = true;
      break;
    }
  }
  const auto gs = gateway.statistics();
  result.gateway_outputs_dropped = gs.outputs_dropped;
  result.gateway_samples_dropped = gs.samples_dropped;
  result.gateway_node_timeouts = gs.node_timeouts;
  result.estimator_skipped_samples = estimator.counters().skipped_samples;
  result.estimator_long_gaps = estimator.counters().long_gaps;
  for (std::size_t j = 0; j < 4; ++j)
    result.estimator_rejected_readings += estimator.rejected_readings(j);
  return result;
}

}  // namespace exo::test
