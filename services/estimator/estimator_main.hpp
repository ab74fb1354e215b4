#pragma once
// The entry point of exo-estimator (joint state estimator), defined in main.cpp. The exo-estimator
// executable's main() calls it (process_main.cpp), and exo-chain runs it as a component on a thread
// of its own (services/chain): the same code either way.
namespace exo::services {
int estimator_main(int argc, char** argv);
}  // namespace exo::services
