#pragma once
// Builds the plant exo-sim-nodes emulates from its settings: "1dof" (OneDofNodePlant) or "hualex"
// (HualexNodePlant).
#include <cstdint>
#include <memory>
#include <string>

#include "nodes/node_plant.hpp"

namespace exo::sim {

struct NodePlantSettings {
  std::string plant = "1dof";   // 1dof | hualex
  std::string pilot = "sine";   // 1dof: sine | variable
  double model_error = 0.0;     // true J, B, m (HUALEX: link masses/inertias) = (1 + E) x identified
  std::uint64_t seed = 1;
  double amplitude = 0.5;       // 1dof: pilot amplitude, rad
  double frequency = 1.0;       // 1dof: sine frequency, Hz
  double variability = 0.03;    // 1dof: pilot's deviation from the prediction
  std::string hualex_pilot = "B";  // hualex: pilot A | B | C
  std::string terrain = "flat";    // hualex: flat | slope | stairs
  double duration_s = 0.0;         // hualex: the pilot's schedule is precomputed this long (0: 600 s)
  int encoder_bits = 0;  // the joints' encoders, 10..19; 0: the plant's (1dof 17, hualex 19)
};

// Throws std::invalid_argument with a message a user can act on (unknown plant, bad value), and
// std::runtime_error for missing model or gait-data files.
std::unique_ptr<NodePlant> make_node_plant(const NodePlantSettings& settings);


}  // namespace exo::sim
