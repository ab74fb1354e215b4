// exo-gateway as a process of its own (exo-chain runs the same entry point as a component).
#include "gateway_main.hpp"

int main(int argc, char** argv) { return exo::services::gateway_main(argc, argv); }
