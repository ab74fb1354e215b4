#pragma once
// The entry point of exo-controller (1 kHz multi-controller), defined in main.cpp. The
// exo-controller executable's main() calls it (process_main.cpp), and exo-chain runs it as a
// component on a thread of its own (services/chain): the same code either way.
namespace exo::services {
int controller_main(int argc, char** argv);
}  // namespace exo::services
