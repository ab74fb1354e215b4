#pragma once
// The entry point of exo-gateway (CAN <-> DDS gateway), defined in main.cpp. The exo-gateway
// executable's main() calls it (process_main.cpp), and exo-chain runs it as a component on a thread
// of its own (services/chain): the same code either way.
namespace exo::services {
int gateway_main(int argc, char** argv);
}  // namespace exo::services
