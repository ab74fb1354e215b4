#pragma once
// Command line + YAML configuration of every service, the same way for all of them:
//   exo-<name> [--config FILE.yaml] [--domain N] [--topic-prefix P] [--qos-file F] ... [--help]
// A value comes from the command line if given there, else from the YAML file (same key as the
// long option without dashes, '-' replaced by '_'), else the built-in default. Unknown YAML keys
// and values of the wrong type are errors: a typo in a config must not be silently ignored.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <yaml-cpp/yaml.h>

#include "dds/context.hpp"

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

  // Registers an option bound to `value`, configurable as YAML key `key` too.
  template <typename T>
  CLI::Option* add(const std::string& key, T& value, const std::string& help) {
    CLI::Option* opt = app_.add_option("--" + dashed(key), value, help)->capture_default_str();
    bindings_.push_back({key, opt, [&value, key](const YAML::Node& node) {
                           try {
                             value = node.as<T>();
                           } catch (const YAML::Exception& e) {
                             throw ConfigError("config key '" + key + "': " + e.msg);
                           }
                         }});
    return opt;
  }
  CLI::Option* add_flag(const std::string& key, bool& value, const std::string& help);

  // Parses argv and the config file. Returns false when the caller should exit with
  // `exit_code()` (help printed: 0; an error printed as one line: 2).
  bool parse(int argc, char** argv);
  int exit_code() const { return exit_code_; }

  const CommonSettings& common() const { return common_; }
  const std::string& service_name() const { return service_name_; }

 private:
  static std::string dashed(std::string key);
  struct Binding {
    std::string key;
    CLI::Option* option;
    std::function<void(const YAML::Node&)> from_yaml;
  };
  std::string service_name_;
  CLI::App app_;
  CommonSettings common_;
  std::vector<Binding> bindings_;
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
