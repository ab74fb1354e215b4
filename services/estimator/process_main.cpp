// exo-estimator as a process of its own (exo-chain runs the same entry point as a component).
#include "estimator_main.hpp"

int main(int argc, char** argv) { return exo::services::estimator_main(argc, argv); }
