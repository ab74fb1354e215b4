// exo-controller as a process of its own (exo-chain runs the same entry point as a component).
#include "controller_main.hpp"

int main(int argc, char** argv) { return exo::services::controller_main(argc, argv); }
