#pragma once
// Command line + YAML configuration of every service, the same way for all of them:
//   exo-<name> [--config FILE.yaml] [--domain N] [--topic-prefix P] [--qos-file F] ... [--help]
// A value comes from the command line if given there, else from the YAML file (same key as the
// long option without dashes, '-' replaced by '_'), else the built-in default. Unknown YAML keys,
// values of the wrong type and values outside an option's range are errors (exit 2, one line
// naming the file and the key): a typo in a config must not be silently ignored.
// --print-config prints the effective configuration in that schema and exits 0.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include <CLI/CLI.hpp>
#include <yaml-cpp/yaml.h>

#include "dds/context.hpp"
#include "service/option_checks.hpp"

namespace exo::service {

// Exit codes of the services: 0 clean shutdown, 1 runtime failure, 2 bad command line/config.
constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitConfig = 2;

struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Settings every service shares.
struct CommonSettings {
  std::string config_file;
  uint32_t domain_id = 0;
  std::string topic_prefix = "exo";
  std::string qos_file;  // default: $EXO_QOS_FILE, else <install or repo>/deploy/qos/exo_qos.xml
  std::string participant_profile = "exo_localhost";
  std::string transport = "profile";          // profile | localhost | udp
  std::vector<std::string> interfaces;        // udp: interface whitelist
  std::vector<std::string> peers;             // udp: initial peers
  std::string log_level = "info";
  bool notify_systemd = true;                 // sd_notify READY/WATCHDOG when under systemd
  // Real time (service/realtime_setup.hpp): auto | on | off; SCHED_FIFO priority (default: the
  // service's own, default_rt_priority; 0: not real-time); CPUs to pin to ("" : none).
  std::string rt = "auto";
  int rt_priority = 0;
  std::string cpu_affinity;
  // DDS-Security (README, "Security"): on unless `insecure`; credentials from `security_dir`
  // (default: default_security_dir()), the role from the service's name (exo-<role>).
  std::string security_dir;
  bool insecure = false;

  dds::DdsContextConfig dds_config(const std::string& participant_name) const;
};

class ServiceOptions {
 public:
  ServiceOptions(std::string service_name, std::string description);

  CLI::App& app() { return app_; }

  // Registers an option bound to `value`, configurable as YAML key `key` too. A YAML value goes
  // through the option's own conversion and checks (CLI::Range, CLI::IsMember, ...), exactly as
  // the same value on the command line would.
  template <typename T>
  CLI::Option* add(const std::string& key, T& value, const std::string& help) {
    CLI::Option* opt = app_.add_option("--" + dashed(key), value, help)->capture_default_str();
    // CLI11 2.1 reads "-4" into an unsigned as 2^64 - 4: a negative count or seed is an error.
    if constexpr (std::is_integral_v<T> && std::is_unsigned_v<T> && !std::is_same_v<T, bool>) {
      opt->check(non_negative());
    }
    bindings_.push_back({key, opt, [&value] { return yaml_value(value); }, [&value] { value = T{}; }});
    return opt;
  }
  CLI::Option* add_flag(const std::string& key, bool& value, const std::string& help);

  // Parses argv and the config file. Returns false when the caller should exit with
  // `exit_code()` (--help or --print-config printed: 0; an error printed as one line: 2).
  bool parse(int argc, char** argv);
  int exit_code() const { return exit_code_; }

  // The effective configuration (command line over --config file over defaults) as YAML, one
  // `key: value` line per option in the schema --config reads: fed back with --config it gives
  // the same configuration. What --print-config prints.
  std::string effective_config_yaml() const;

  const CommonSettings& common() const { return common_; }
  const std::string& service_name() const { return service_name_; }

  // A value as YAML text: strings double-quoted, numbers in the shortest form that reads back
  // to the same value, lists in flow style.
  static std::string yaml_value(const std::string& value);
  static std::string yaml_value(bool value) { return value ? "true" : "false"; }
  static std::string yaml_value(double value);
  template <typename T, typename = std::enable_if_t<std::is_integral_v<T>>>
  static std::string yaml_value(T value) {
    return std::to_string(value);
  }
  template <typename T>
  static std::string yaml_value(const std::vector<T>& values) {
    std::string text = "[";
    for (size_t i = 0; i < values.size(); ++i) text += (i == 0 ? "" : ", ") + yaml_value(values[i]);
    return text + "]";
  }

 private:
  static std::string dashed(std::string key);
  struct Binding {
    std::string key;
    CLI::Option* option;
    std::function<std::string()> to_yaml;
    std::function<void()> clear;  // an empty YAML list
  };
  // Hands the YAML value of `binding` to its option; throws ConfigError naming the key.
  static void apply_yaml(const Binding& binding, const YAML::Node& node);
  std::string service_name_;
  CLI::App app_;
  CommonSettings common_;
  std::vector<Binding> bindings_;
  bool print_config_ = false;
  int exit_code_ = 0;
};

// The QoS file to use when none is configured: $EXO_QOS_FILE, else the installed one, else the
// source tree's (next to the executable's build tree). Throws ConfigError if none exists.
std::string default_qos_file();

// The DDS-Security credentials directory when none is configured: $EXO_SECURITY_DIR, else the
// build tree's (<build>/security, made by the build with deploy/exo-security; looked for in the
// four directories above the executable's), else the installed /etc/hualex/security. Throws ConfigError, saying how to create them or that
// --insecure exists, if none exists.
std::string default_security_dir();

// "exo-controller" -> "controller": a service's DDS-Security role.
std::string security_role(const std::string& service_name);

// Checks before any DDS thread that the service's credentials exist (no-op when insecure);
// throws ConfigError naming the missing file.
void check_security(const CommonSettings& common, const std::string& service_name);

}  // namespace exo::service
