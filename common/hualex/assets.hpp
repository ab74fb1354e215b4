#pragma once
// The files every HUALEX component reads: the exoskeleton's URDF and the normative gait data (with
// the DMPs fitted to it by LWR), loaded once and shared read-only; and where to find them.
#include <string>

#include "gait/gait_data.hpp"
#include "gait/gait_pattern_generator.hpp"
#include "hualex/exo_model.hpp"

namespace exo::hualex {

struct HualexAssets {
  ExoModel nominal_exo;  // as in the URDF (nominal link lengths)
  gait::NormativeGaitData gait_data;
  gait::GaitPatternGenerator gait_patterns;  // DMPs fitted to gait_data by LWR

  // Reads <deploy_dir>/models/hualex.urdf and <deploy_dir>/data/normative_gait.csv; throws
  // std::runtime_error naming the file that is missing or malformed.
  static HualexAssets load(const std::string& deploy_dir);
};

// The deploy/ folder: $EXO_DEPLOY_DIR, else next to the executable (<bin>/../share/hualex when
// installed, <build>/bin/../../deploy in a build tree), else ./deploy. Throws std::runtime_error
// listing the places tried.
std::string find_deploy_dir();

}  // namespace exo::hualex
