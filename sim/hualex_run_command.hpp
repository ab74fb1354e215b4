#pragma once
// The HUALEX branch of `exo-sim run --plant hualex` (options parsed by run_command.cpp).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "estimation/absolute_encoder.hpp"
#include "hualex_simulation.hpp"

namespace exo::sim {

struct HualexRunOptions {
  std::string pilot = "B";
  std::string terrain = "flat";
  std::string controller = "multi";
  std::optional<double> alpha, p, d;  // all four joints; unset: per-joint defaults
  double model_error = 0.1;
  double duration_s = 20.0;
  uint64_t seed = 1;
  bool learn = false;
  int updates_per_step = kHualexUpdatesPerRlStep;
  std::vector<std::string> learner_settings;          // --learner-set: preset changes, FIELD=VALUE
  int encoder_bits = estimation::kHualexEncoderBits;  // the joints' encoders (plant and estimator)
  // The distributed system's CAN link as the lock-step cluster runs it (HualexScenario::
  // model_can_link): 100 Hz plantar frames, the torque as the command frame carries it.
  bool can_link = false;
  bool json = false;
  std::string csv_path, plot_path;
};

// Runs, prints the per-joint metrics (text or one JSON object), returns the exit code (1 if the
// run diverged).
int run_hualex_command(const HualexRunOptions& options);

}  // namespace exo::sim
