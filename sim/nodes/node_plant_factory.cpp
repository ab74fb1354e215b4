#include "nodes/node_plant_factory.hpp"

#include <stdexcept>
#include <string>
#include <utility>

#include "estimation/absolute_encoder.hpp"
#include "hualex/pilot.hpp"
#include "hualex/pilot_scaling.hpp"
#include "hualex_simulation.hpp"
#include "nodes/hualex_node_plant.hpp"
#include "nodes/one_dof_node_plant.hpp"
#include "pilot_motion.hpp"

namespace exo::sim {
namespace {

// HualexNodePlant keeps references to the model data it was built from: own them alongside.
class OwningHualexNodePlant final : public NodePlant {
 public:
  OwningHualexNodePlant(HualexAssets assets, const hualex::PilotAnthropometrics& pilot,
                        const HualexPlantConfig& config)
      : assets_(std::move(assets)),
        pilot_(pilot),
        identified_(hualex::scale_to_pilot(assets_.nominal_exo, pilot_)),
        plant_(identified_, pilot_, assets_.gait_data, config) {}
  int joint_count() const override { return plant_.joint_count(); }
  double time_s() const override { return plant_.time_s(); }
  void step(const std::array<double, kMaxNodeJoints>& torque_nm, double dt_s) override {
    plant_.step(torque_nm, dt_s);
  }
  NodeSensorReadings sense() const override { return plant_.sense(); }
  NodeTruth truth() const override { return plant_.truth(); }
  bool diverged() const override { return plant_.diverged(); }

 private:
  HualexAssets assets_;
  hualex::PilotAnthropometrics pilot_;
  hualex::ExoModel identified_;
  HualexNodePlant plant_;
};

}  // namespace

std::unique_ptr<NodePlant> make_node_plant(const NodePlantSettings& settings) {
  if (!(settings.model_error >= 0.0 && settings.model_error <= 1.0)) {
    throw std::invalid_argument("model_error must be in [0, 1]");
  }
  if (settings.encoder_bits != 0 && !estimation::fits_feedback_frame_bits(settings.encoder_bits)) {
    throw std::invalid_argument(
        "encoder_bits must be 0 (the plant's) or " + std::to_string(estimation::kMinEncoderBits) +
        ".." + std::to_string(estimation::kFeedbackTickBits) +
        " (the feedback frame carries 19-bit ticks), got " + std::to_string(settings.encoder_bits));
  }
  if (settings.plant == "1dof") {
    // The same defaults and meaning as `exo-sim run --plant 1dof`.
    OneDofNodePlantConfig config;
    config.model_error = settings.model_error;
    config.pilot.pattern = parse_pilot_pattern(settings.pilot);
    config.pilot.seed = settings.seed;
    config.pilot.amplitude_rad = settings.amplitude;
    config.pilot.frequency_hz = settings.frequency;
    config.pilot.variability = settings.variability;
    if (settings.encoder_bits != 0) config.encoder_bits = settings.encoder_bits;
    return std::make_unique<OneDofNodePlant>(config);
  }
  if (settings.plant == "hualex") {
    HualexPlantConfig config;
    config.model_error = settings.model_error;
    config.pilot_motion.seed = settings.seed;
    config.pilot_motion.terrain = parse_hualex_terrain(settings.terrain);
    config.sensor_seed = settings.seed;
    if (settings.encoder_bits != 0) config.encoder_bits = settings.encoder_bits;
    if (settings.duration_s > 0.0) config.max_duration_s = settings.duration_s + 1.0;
    return std::make_unique<OwningHualexNodePlant>(
        HualexAssets::load(find_deploy_dir()),
        hualex::standard_pilot(hualex::parse_pilot_id(settings.hualex_pilot)), config);
  }
  throw std::invalid_argument("unknown plant '" + settings.plant + "' (expected 1dof or hualex)");
}

}  // namespace exo::sim
