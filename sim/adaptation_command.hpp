#pragma once

namespace exo::sim {

// exo-sim experiment adaptation [--json] [--out DIR] [--seed N] [--seeds K] ...: fixed gains
// tuned before a change of walking conditions vs the learner continuing online, the learner
// frozen at the change and fixed gains re-tuned for the new condition
// (sim/adaptation_experiment.hpp).
int adaptation_command(int argc, char** argv);

}  // namespace exo::sim
