#include "gait/terrain.hpp"

#include <cmath>
#include <stdexcept>

namespace exo::gait {

Terrain parse_terrain(const std::string& name) {
  if (name == "flat") return Terrain::kFlat;
  if (name == "slope") return Terrain::kSlope;
  if (name == "stairs") return Terrain::kStairs;
  throw std::invalid_argument("unknown terrain '" + name + "' (expected flat, slope or stairs)");
}

const char* to_string(Terrain terrain) {
  switch (terrain) {
    case Terrain::kFlat:
      return "flat";
    case Terrain::kSlope:
      return "slope";
    case Terrain::kStairs:
      return "stairs";
  }
  return "?";
}

WalkingEnvironment walking_environment(Terrain terrain) {
  switch (terrain) {
    case Terrain::kFlat:
      return WalkingEnvironment::flat;
    case Terrain::kSlope:
      return WalkingEnvironment::ramp;
    case Terrain::kStairs:
      return WalkingEnvironment::stair;
  }
  return WalkingEnvironment::flat;
}

double terrain_slope_rad(Terrain terrain) {
  return terrain == Terrain::kSlope ? 10.0 * M_PI / 180.0 : 0.0;
}

}  // namespace exo::gait
