#pragma once

namespace exo::sim {

// exo-sim experiment table-b1|table-c1|adaptation [--json] [--out DIR] ...
int experiment_command(int argc, char** argv);

}  // namespace exo::sim
