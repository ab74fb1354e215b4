// Must compile: the control for sim_include_probe.cpp, with the same libraries and a header of
// common/ that they export.
#include "controller/controller_core.hpp"

int main() { return 0; }
