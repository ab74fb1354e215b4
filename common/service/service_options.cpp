#include "service/service_options.hpp"

#include <unistd.h>

#include <array>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>

#include "service/realtime_setup.hpp"

namespace exo::service {

dds::DdsContextConfig CommonSettings::dds_config(const std::string& participant_name) const {
  dds::DdsContextConfig c;
  c.domain_id = domain_id;
  c.topic_prefix = topic_prefix;
  c.qos_file = qos_file.empty() ? default_qos_file() : qos_file;
  c.participant_profile = participant_profile;
  c.participant_name = participant_name;
  c.transport.kind = dds::parse_transport_kind(transport);
  c.transport.interface_whitelist = interfaces;
  c.transport.initial_peers = peers;
  c.transport = dds::transport_config_from_env(c.transport);
  c.security.enabled = !insecure;
  if (c.security.enabled) {
    c.security.dir = security_dir.empty() ? default_security_dir() : security_dir;
    c.security.role = security_role(participant_name);
  }
  return c;
}

std::string security_role(const std::string& service_name) {
  const std::string prefix = "exo-";
  return service_name.rfind(prefix, 0) == 0 ? service_name.substr(prefix.size()) : service_name;
}

std::string default_security_dir() {
  if (const char* env = std::getenv("EXO_SECURITY_DIR"); env != nullptr && *env != '\0') return env;
  namespace fs = std::filesystem;
  std::vector<fs::path> candidates;
  // Under systemd: the unit's LoadCredential= files (flat layout, readable by the service alone).
  if (const char* env = std::getenv("CREDENTIALS_DIRECTORY"); env != nullptr && *env != '\0') {
    candidates.emplace_back(env);
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  // Installed: <prefix>/bin/exo-x -> <prefix>/etc/hualex/security.
  if (!ec) candidates.push_back(exe.parent_path().parent_path() / "etc/hualex/security");
  // Build tree: <build>/bin/exo-x (or a test binary deeper in <build>) -> <build>/security,
  // made by the build; up to four levels above the executable's directory.
  if (!ec) {
    fs::path p = exe.parent_path().parent_path();
    for (int level = 0; level < 4 && !p.empty() && p != p.root_path(); ++level, p = p.parent_path()) {
      candidates.push_back(p / "security");
    }
  }
  candidates.push_back("/etc/hualex/security");
  // systemd's credentials directory is the answer when set, readable or not (an unreadable one
  // is then a clear error naming it, not a silent fall-back to other credentials).
  if (const char* env = std::getenv("CREDENTIALS_DIRECTORY"); env != nullptr && *env != '\0' &&
      std::getenv("EXO_SECURITY_DIR") == nullptr) {
    std::error_code exists_ec;
    if (fs::exists(fs::path(env) / "ca.pem", exists_ec) || exists_ec) return env;
  }
  for (const auto& c : candidates) {
    if (fs::is_regular_file(c / "ca.pem", ec)) return c.string();
  }
  std::string looked;
  for (const auto& c : candidates) looked += (looked.empty() ? "" : ", ") + c.string();
  throw ConfigError("no DDS-Security credentials (looked in " + looked +
                    "): create them with deploy/exo-security init --dir DIR and pass "
                    "--security-dir DIR, or run with --insecure (then any process on this host "
                    "can command the actuators)");
}

void check_security(const CommonSettings& common, const std::string& service_name) {
  if (common.insecure) return;
  dds::SecurityConfig security;
  security.enabled = true;
  security.dir = common.security_dir.empty() ? default_security_dir() : common.security_dir;
  security.role = security_role(service_name);
  try {
    (void)dds::security_properties(security);
  } catch (const dds::DdsError& e) {
    throw ConfigError(e.what());
  }
}

std::string default_qos_file() {
  if (const char* env = std::getenv("EXO_QOS_FILE"); env != nullptr && *env != '\0') return env;
  namespace fs = std::filesystem;
  std::vector<fs::path> candidates;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    // Installed: <prefix>/bin/exo-x -> <prefix>/share/hualex/qos/exo_qos.xml
    candidates.push_back(exe.parent_path().parent_path() / "share/hualex/qos/exo_qos.xml");
    // Build tree: <repo>/build/services/x/exo-x -> <repo>/deploy/qos/exo_qos.xml
    for (fs::path p = exe.parent_path(); !p.empty() && p != p.root_path(); p = p.parent_path()) {
      candidates.push_back(p / "deploy/qos/exo_qos.xml");
    }
  }
  candidates.push_back("/etc/hualex/qos/exo_qos.xml");
  for (const auto& c : candidates) {
    if (fs::exists(c, ec)) return c.string();
  }
  throw ConfigError("no QoS file found: pass --qos-file or set EXO_QOS_FILE (deploy/qos/exo_qos.xml)");
}

std::string ServiceOptions::dashed(std::string key) {
  for (char& c : key) {
    if (c == '_') c = '-';
  }
  return key;
}

ServiceOptions::ServiceOptions(std::string service_name, std::string description)
    : service_name_(std::move(service_name)), app_(std::move(description), service_name_) {
  app_.add_option("--config", common_.config_file, "YAML configuration file (command line wins)")
      ->check(CLI::ExistingFile);
  app_.add_flag("--print-config", print_config_,
                "print the effective configuration (command line over --config file over defaults) "
                "as YAML in the --config schema, then exit 0");
  add("domain", common_.domain_id, "DDS domain id (0..232); clusters sharing a host need distinct ids");
  add("topic_prefix", common_.topic_prefix, "prefix of every topic name");
  add("qos_file", common_.qos_file, "Fast DDS QoS XML (default: deploy/qos/exo_qos.xml)");
  add("participant_profile", common_.participant_profile, "participant profile of the QoS file");
  add("transport", common_.transport, "profile | localhost | udp (udp: for network namespaces)")
      ->check(CLI::IsMember({"profile", "localhost", "udp"}));
  add("interfaces", common_.interfaces, "udp transport: interface whitelist (addresses)");
  add("peers", common_.peers, "udp transport: initial peers (addresses)");
  add("log_level", common_.log_level, "trace | debug | info | warn | error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  add("notify_systemd", common_.notify_systemd, "send sd_notify READY/WATCHDOG under systemd");
  common_.rt_priority = default_rt_priority(service_name_);
  add("rt", common_.rt,
      "real-time path: auto (lock memory and run SCHED_FIFO where permitted, else one warning) | "
      "on (the same; refused is an error, exit 1) | off")
      ->check(CLI::IsMember({"auto", "on", "off"}));
  add("rt_priority", common_.rt_priority,
      "SCHED_FIFO priority 1..99 of the real-time threads, 0: not real-time (chain order: "
      "sim-nodes 80 > gateway 70 > estimator 60 > controller 50 > gait 40; learner, monitor 0)")
      ->check(CLI::Range(0, 99));
  add("cpu_affinity", common_.cpu_affinity,
      "pin the real-time threads to these CPUs, e.g. 1 or 0,1 (empty: no pinning)");
  add("security_dir", common_.security_dir,
      "DDS-Security credentials made by deploy/exo-security (default: $EXO_SECURITY_DIR, else "
      "<build>/security, else /etc/hualex/security); this service uses role " +
          security_role(service_name_));
  add_flag("insecure", common_.insecure,
           "run WITHOUT DDS-Security (debugging only): any process on this host can then join, "
           "command the actuators and read every topic; every log line says security=OFF");
}

CLI::Option* ServiceOptions::add_flag(const std::string& key, bool& value, const std::string& help) {
  CLI::Option* opt = app_.add_flag("--" + dashed(key), value, help);
  bindings_.push_back({key, opt, [&value] { return yaml_value(value); }, [&value] { value = false; }});
  return opt;
}

std::string ServiceOptions::yaml_value(const std::string& value) {
  YAML::Emitter out;
  out << YAML::DoubleQuoted << value;
  return out.c_str();
}

std::string ServiceOptions::yaml_value(double value) {
  // Shortest text that reads back to the same double ("0.1", not "0.10000000000000001").
  std::array<char, 64> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  std::string text(buffer.data(), result.ptr);
  if (text.find_first_of(".eEn") == std::string::npos) text += ".0";  // 10 -> 10.0 (nan, inf: as is)
  return text;
}

void ServiceOptions::apply_yaml(const Binding& binding, const YAML::Node& node) {
  const std::string where = "config key '" + binding.key + "': ";
  std::vector<std::string> values;
  if (node.IsScalar()) {
    values.push_back(node.Scalar());
  } else if (node.IsSequence()) {
    if (binding.option->get_items_expected_max() <= 1) {
      throw ConfigError(where + "expected one value, got a list");
    }
    for (const auto& item : node) {
      if (!item.IsScalar()) throw ConfigError(where + "expected a list of plain values");
      values.push_back(item.Scalar());
    }
    if (values.empty()) {
      binding.clear();
      return;
    }
  } else if (node.IsNull()) {
    throw ConfigError(where + "no value (write \"\" for an empty string)");
  } else {
    throw ConfigError(where + "expected a value, got a mapping");
  }
  try {
    binding.option->add_result(values);
    binding.option->run_callback();
  } catch (const CLI::ParseError& e) {
    throw ConfigError(where + e.what());
  }
}

std::string ServiceOptions::effective_config_yaml() const {
  std::string text = "# " + service_name_ + ": effective configuration (--print-config); " +
                     service_name_ + " --config FILE reads it back\n";
  for (const auto& b : bindings_) text += b.key + ": " + b.to_yaml() + "\n";
  return text;
}

bool ServiceOptions::parse(int argc, char** argv) {
  try {
    app_.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app_.help().c_str(), stdout);
    exit_code_ = kExitOk;
    return false;
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: %s\n", service_name_.c_str(), e.what());
    exit_code_ = kExitConfig;
    return false;
  }
  if (!common_.config_file.empty()) {
    try {
      const YAML::Node root = YAML::LoadFile(common_.config_file);
      if (!root.IsMap() && !root.IsNull()) throw ConfigError("top level must be a mapping of key: value");
      std::set<std::string> known;
      for (const auto& b : bindings_) known.insert(b.key);
      for (const auto& item : root) {
        const auto key = item.first.as<std::string>();
        if (!known.count(key)) {
          throw ConfigError("unknown config key '" + key + "' (" + service_name_ + " --print-config lists the keys)");
        }
      }
      for (const auto& b : bindings_) {
        if (b.option->count() == 0 && root[b.key]) apply_yaml(b, root[b.key]);
      }
    } catch (const YAML::Exception& e) {
      std::fprintf(stderr, "%s: %s: %s\n", service_name_.c_str(), common_.config_file.c_str(), e.what());
      exit_code_ = kExitConfig;
      return false;
    } catch (const ConfigError& e) {
      std::fprintf(stderr, "%s: %s: %s\n", service_name_.c_str(), common_.config_file.c_str(), e.what());
      exit_code_ = kExitConfig;
      return false;
    }
  }
  if (print_config_) {
    std::fputs(effective_config_yaml().c_str(), stdout);
    std::fflush(stdout);
    exit_code_ = kExitOk;
    return false;
  }
  return true;
}

}  // namespace exo::service
