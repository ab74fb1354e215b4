#include "chain_arguments.hpp"

#include <map>

namespace exo::chain {
namespace {

const ComponentType* find_type(const std::string& name, const std::vector<ComponentType>& known) {
  for (const auto& type : known) {
    if (name == type.name || name == type.executable) return &type;
  }
  return nullptr;
}

std::string known_names(const std::vector<ComponentType>& known) {
  std::string names;
  for (const auto& type : known) names += (names.empty() ? "" : ", ") + type.name;
  return names;
}

}  // namespace

ChainArguments parse_chain_arguments(const std::vector<std::string>& args,
                                     const std::vector<ComponentType>& known) {
  ChainArguments parsed;
  std::size_t i = 0;
  for (; i < args.size() && args[i] != "--"; ++i) {
    const std::string& arg = args[i];
    if (arg == "-h" || arg == "--help") {
      parsed.help = true;
    } else if (arg == "--list") {
      parsed.list = true;
    } else if (arg == "--print-config") {
      parsed.print_config = true;
    } else if (arg == "--log-level") {
      if (i + 1 == args.size()) throw UsageError("--log-level needs a value");
      parsed.log_level = args[++i];
      static const char* const kLevels[] = {"trace", "debug", "info", "warn", "error"};
      bool valid = false;
      for (const char* level : kLevels) valid = valid || parsed.log_level == level;
      if (!valid) {
        throw UsageError("--log-level must be trace, debug, info, warn or error, not '" +
                         parsed.log_level + "'");
      }
    } else if (arg == "--intraprocess") {
      if (i + 1 == args.size()) throw UsageError("--intraprocess needs a value");
      const std::string& kind = args[++i];
      if (kind == "user-data") {
        parsed.intraprocess = IntraProcess::user_data;
      } else if (kind == "full") {
        parsed.intraprocess = IntraProcess::full;
      } else if (kind == "off") {
        parsed.intraprocess = IntraProcess::off;
      } else {
        throw UsageError("--intraprocess must be user-data, full or off, not '" + kind + "'");
      }
    } else if (find_type(arg, known) != nullptr) {
      throw UsageError("put '--' before the component '" + arg + "': exo-chain [OPTIONS] -- " +
                       arg + " [ITS OPTIONS] [-- COMPONENT ...]");
    } else {
      throw UsageError("unknown option '" + arg + "'");
    }
  }
  if (parsed.help || parsed.list) return parsed;

  std::map<std::string, int> seen;
  while (i < args.size()) {
    ++i;  // the "--"
    if (i == args.size() || args[i] == "--") {
      throw UsageError("'--' must be followed by a component name (one of " + known_names(known) +
                       ")");
    }
    ComponentSpec spec;
    spec.type = find_type(args[i], known);
    if (spec.type == nullptr) {
      throw UsageError("unknown component '" + args[i] + "' (known: " + known_names(known) + ")");
    }
    const int count = ++seen[spec.type->name];
    spec.label = count == 1 ? spec.type->name : spec.type->name + "-" + std::to_string(count);
    for (++i; i < args.size() && args[i] != "--"; ++i) spec.args.push_back(args[i]);
    parsed.components.push_back(std::move(spec));
  }
  if (parsed.components.empty()) {
    throw UsageError(
        "no component given: exo-chain [OPTIONS] -- COMPONENT [ITS OPTIONS] "
        "[-- COMPONENT ...] (components: " +
        known_names(known) + ")");
  }
  return parsed;
}

std::string chain_usage(const std::vector<ComponentType>& known) {
  std::string text =
      "exo-chain: runs services as components of one process, each on a thread of its own with\n"
      "its own options, logger and DDS participant. Fast DDS delivers between participants of one\n"
      "process intra-process: no shared memory or UDP, the reader's callback runs in the writer's\n"
      "call on the writer's thread.\n"
      "\n"
      "usage: exo-chain [--log-level LEVEL] [--intraprocess KIND] [--print-config]\n"
      "                 -- COMPONENT [ITS OPTIONS...] [-- COMPONENT [ITS OPTIONS...]]...\n"
      "       exo-chain --help | --list\n"
      "\n"
      "  --log-level LEVEL    exo-chain's own lines: trace | debug | info | warn | error (info)\n"
      "  --intraprocess KIND  Fast DDS intra-process delivery between the components:\n"
      "                       user-data (default): the topics intra-process, discovery and\n"
      "                         liveliness through the transport as between processes;\n"
      "                       full: also discovery and liveliness (Fast DDS's default; 2.9.1\n"
      "                         deadlocks in its liveliness protocol between participants of one\n"
      "                         process within seconds: eProsima/Fast-DDS#3115, not in 2.9.x);\n"
      "                       off: no intra-process delivery (data-sharing and shared memory as\n"
      "                         between processes; for comparison)\n"
      "  --list               the components, one per line\n"
      "  --print-config       each component's effective configuration (its --print-config:\n"
      "                       YAML, one document per component, its label in a comment), exit 0;\n"
      "                       a component's bad option: its error, exit 2\n"
      "\n"
      "components (each takes exactly the options of its executable, e.g. exo-gateway --help,\n"
      "--config FILE included; COMPONENT may also be the executable's name):\n";
  for (const auto& type : known) {
    text += "  " + type.name + std::string(type.name.size() < 12 ? 12 - type.name.size() : 1, ' ') +
            type.executable + ": " + type.summary + "\n";
  }
  text +=
      "\n"
      "example:\n"
      "  exo-chain -- gateway --domain 7 --joints 4 -- estimator --domain 7 --joints 4 \\\n"
      "            -- gait --domain 7 --joints 4 -- controller --domain 7 --plant hualex\n"
      "\n"
      "SIGINT/SIGTERM stop every component (exit 0). A component that exits non-zero stops the\n"
      "others: exo-chain logs which one and exits with its code. A component that exits 0 by\n"
      "itself (gait --joints 1) leaves the others running. Exit 2: bad exo-chain arguments.\n"
      "Under systemd: READY=1 once every component is ready, WATCHDOG=1 only while every running\n"
      "component pings; a component's --notify-systemd is ignored (exo-chain speaks for all).\n";
  return text;
}

}  // namespace exo::chain
