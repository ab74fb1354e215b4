#include "dds_test_support.hpp"

#include <unistd.h>

#include <cstdlib>
#include <functional>

namespace exo::dds::test {

std::string qos_file() { return std::string(EXO_SOURCE_DIR) + "/deploy/qos/exo_qos.xml"; }

std::uint32_t test_domain_id(const std::string& suite) {
  std::uint32_t base = 100;
  if (const char* text = std::getenv("EXO_TEST_DOMAIN_BASE")) {
    base = static_cast<std::uint32_t>(std::strtoul(text, nullptr, 10));
  }
  return base + static_cast<std::uint32_t>(std::hash<std::string>{}(suite) % 60U);
}

std::string test_topic_prefix(const std::string& suite) {
  return "test" + std::to_string(getpid()) + "_" + suite;
}

DdsContextConfig test_context_config(const std::string& suite, const std::string& name) {
  DdsContextConfig config;
  config.domain_id = test_domain_id(suite);
  config.topic_prefix = test_topic_prefix(suite);
  config.qos_file = qos_file();
  config.participant_profile = "exo_localhost";
  config.participant_name = name;
  return config;
}

}  // namespace exo::dds::test
