// exo-gait as a process of its own (exo-chain runs the same entry point as a component).
#include "gait_main.hpp"

int main(int argc, char** argv) { return exo::services::gait_main(argc, argv); }
