#pragma once
#include <string>

#include "one_dof_simulation.hpp"

namespace exo::sim {

// Pilot vs exo angle, the interaction/actuator torques, the interaction torque and tracking
// error as RMS per 1 s pilot cycle and the gains of one run, as a PNG. With a baseline (the same
// scenario with the default gains, for a learning run) its RMS per cycle is drawn dashed on the
// same axes.
void write_one_dof_plot(const OneDofRunResult& run, const std::string& title,
                        const std::string& path, const OneDofRunResult* baseline = nullptr);

}  // namespace exo::sim
