#pragma once
// exo-chain's command line: its own options, then one group per component, each introduced by
// "--" and holding exactly the options the component's executable takes:
//
//   exo-chain [--log-level LEVEL] -- gateway --domain 7 --joints 4 -- estimator --domain 7 ...
#include <stdexcept>
#include <string>
#include <vector>

namespace exo::chain {

// A service entry point (e.g. exo::services::gateway_main): main()'s signature and exit codes.
using EntryPoint = int (*)(int argc, char** argv);

// A service exo-chain can run.
struct ComponentType {
  std::string name;        // on the command line: "gateway" (or its executable's name)
  std::string executable;  // "exo-gateway": the component's argv[0], the same options
  std::string summary;     // one line for --help
  EntryPoint entry = nullptr;
};

// One component to run: its type and its own arguments (without argv[0]).
struct ComponentSpec {
  const ComponentType* type = nullptr;
  std::vector<std::string> args;
  std::string label;  // the name in logs and thread names: "estimator", "estimator-2" for a second
};

// Fast DDS's library setting intraprocess_delivery for the whole process.
enum class IntraProcess { user_data, full, off };

struct ChainArguments {
  bool help = false;
  bool list = false;
  bool print_config = false;  // every component's effective configuration, then exit
  std::string log_level = "info";
  IntraProcess intraprocess = IntraProcess::user_data;
  std::vector<ComponentSpec> components;
};

// A bad exo-chain command line (exit 2); the message names the problem.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// `args` without argv[0]. Throws UsageError: an unknown option or component, an empty group, no
// component at all (unless --help or --list).
ChainArguments parse_chain_arguments(const std::vector<std::string>& args,
                                     const std::vector<ComponentType>& known);

// The --help text.
std::string chain_usage(const std::vector<ComponentType>& known);

}  // namespace exo::chain
