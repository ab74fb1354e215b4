// Must NOT compile: production code (here with the controller service's libraries) cannot see
// the simulator's headers. test_layering_sim_header_is_invisible builds this and expects the
// compiler to report the header as missing.
#include "hualex_simulation.hpp"

int main() { return 0; }
