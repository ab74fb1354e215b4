#pragma once
// The ground a HUALEX pilot walks on, as both the controller (which DMPs to predict with, the
// slope the stance foot stands on) and the simulator (the pilot's gait) need it.
#include <string>

#include "gait/gait_data.hpp"

namespace exo::gait {

enum class Terrain { kFlat, kSlope, kStairs };

// "flat" | "slope" | "stairs"; throws std::invalid_argument naming the choices.
Terrain parse_terrain(const std::string& name);
const char* to_string(Terrain terrain);
// The gait data's environment of a terrain: flat, ramp, stair.
WalkingEnvironment walking_environment(Terrain terrain);
// The ground pitch under a stance foot: the data's 10 degree ramp on the slope, 0 on the flat and
// on a stair tread.
double terrain_slope_rad(Terrain terrain);

}  // namespace exo::gait
