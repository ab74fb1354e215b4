// exo-sim: the in-process simulator and experiments of the HUALEX control stack.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "cli_error.hpp"
#include "experiment_command.hpp"
#include "gait_classify_command.hpp"
#include "run_command.hpp"

namespace {

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: exo-sim COMMAND [OPTIONS]\n\n"
               "commands:\n"
               "  run            one simulation run and its tracking metrics (see exo-sim run --help)\n"
               "  experiment     the paper's tables and the adaptation experiment: table-b1, table-c1,\n"
               "                 adaptation (see exo-sim experiment --help)\n"
               "  gait-classify  stance/swing phases of a recorded plantar-load CSV\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "exo-sim: missing command: run, experiment or gait-classify (try exo-sim --help)\n");
    return exo::sim::kExitUsage;
  }
  const std::string command = argv[1];
  if (command == "-h" || command == "--help" || command == "help") {
    usage(stdout);
    return 0;
  }
  try {
    if (command == "run") return exo::sim::run_command(argc - 1, argv + 1);
    if (command == "experiment") return exo::sim::experiment_command(argc - 1, argv + 1);
    if (command == "gait-classify") return exo::sim::gait_classify_command(argc - 1, argv + 1);
    std::fprintf(stderr, "exo-sim: unknown command '%s' (try exo-sim --help)\n", command.c_str());
    return exo::sim::kExitUsage;
  } catch (const exo::sim::UsageError& e) {
    std::fprintf(stderr, "exo-sim %s: %s\n", command.c_str(), e.what());
    return exo::sim::kExitUsage;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "exo-sim %s: %s\n", command.c_str(), e.what());
    return exo::sim::kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "exo-sim %s: error: %s\n", command.c_str(), e.what());
    return 1;
  }
}
