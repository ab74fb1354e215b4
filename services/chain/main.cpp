// exo-chain: the sensing-to-command chain (gateway, estimator, gait classifier, controller) as
// components of one process, like a ROS 2 component container; each service also runs as a
// process of its own (exo-gateway, ...), the design's default deployment. `exo-chain --help`.
#include <fastrtps/xmlparser/XMLProfileManager.h>

#include <cstdio>
#include <string>
#include <vector>

#include "chain_arguments.hpp"
#include "component_runner.hpp"
#include "controller_main.hpp"
#include "estimator_main.hpp"
#include "gait_main.hpp"
#include "gateway_main.hpp"
#include "service/composition.hpp"
#include "service/service_options.hpp"
#include "service/service_runtime.hpp"

int main(int argc, char** argv) {
  const std::vector<exo::chain::ComponentType> known = {
      {"gateway", "exo-gateway", "CAN <-> DDS: sensor_frame out, joint_command in",
       &exo::services::gateway_main},
      {"estimator", "exo-estimator", "sensor_frame -> joint_state", &exo::services::estimator_main},
      {"gait", "exo-gait", "sensor_frame -> gait_phase", &exo::services::gait_main},
      {"controller", "exo-controller", "joint_state + gait_phase -> joint_command (1 kHz)",
       &exo::services::controller_main},
  };
  exo::chain::ChainArguments arguments;
  try {
    arguments = exo::chain::parse_chain_arguments({argv + 1, argv + argc}, known);
  } catch (const exo::chain::UsageError& e) {
    std::fprintf(stderr, "exo-chain: %s (try exo-chain --help)\n", e.what());
    return exo::service::kExitConfig;
  }
  if (arguments.help) {
    std::fputs(exo::chain::chain_usage(known).c_str(), stdout);
    return exo::service::kExitOk;
  }
  if (arguments.list) {
    for (const auto& type : known)
      std::printf("%s\t%s\n", type.name.c_str(), type.executable.c_str());
    return exo::service::kExitOk;
  }

  if (arguments.print_config) return exo::chain::print_component_configs(arguments.components);

  // Read by Fast DDS whenever two endpoints match, so set before any component has a participant.
  // user-data, not Fast DDS's default full: Fast DDS 2.9.1 (Debian 12) deadlocks when the
  // participants of one process deliver their builtin liveliness (WLP) messages to each other
  // intra-process — two participants' event threads each hold their own PDP mutex and wait for the
  // other's (eProsima/Fast-DDS#1950; fixed by #3115 in 2.10.0 and 2.8.2, never in 2.9.x). With
  // exo-chain's four participants that happened within seconds of a HUALEX demo: the monitor's
  // streams stopped and the container hung on exit. Discovery and liveliness then go through the
  // transport, as between processes; the topics stay intra-process.
  namespace xml = eprosima::fastrtps::xmlparser;
  auto settings = xml::XMLProfileManager::library_settings();
  settings.intraprocess_delivery = arguments.intraprocess == exo::chain::IntraProcess::full
                                       ? eprosima::fastrtps::INTRAPROCESS_FULL
                                   : arguments.intraprocess == exo::chain::IntraProcess::off
                                       ? eprosima::fastrtps::INTRAPROCESS_OFF
                                       : eprosima::fastrtps::INTRAPROCESS_USER_DATA_ONLY;
  xml::XMLProfileManager::library_settings(settings);

  auto log = exo::service::make_logger("exo-chain", arguments.log_level);
  std::string names;
  for (const auto& c : arguments.components) names += (names.empty() ? "" : " ") + c.label;
  static const char* const kIntraProcess[] = {"user-data", "full", "off"};
  log->info("starting {} components: {} (intra-process delivery: {})", arguments.components.size(),
            names, kIntraProcess[static_cast<int>(arguments.intraprocess)]);
  exo::service::Composition composition;
  const int code = exo::chain::run_components(arguments.components, composition, *log);
  log->info("stopped, exit code {}", code);
  log->flush();
  return code;
}
