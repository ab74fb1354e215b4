#pragma once

// One DDS participant per process, configured from the QoS XML file by profile name.

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <fastdds/dds/topic/TypeSupport.hpp>

#include "dds/network_hygiene.hpp"
#include "dds/transport_config.hpp"

namespace eprosima::fastdds::dds {
class DomainParticipant;
class Publisher;
class Subscriber;
class Topic;
}  // namespace eprosima::fastdds::dds

namespace exo::dds {

// Errors a user can act on: missing/invalid QoS file, unknown profile, unusable domain, ...
class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// DDS-Security of a participant (README, "Security"): PKI-DH authentication, access control by
// signed governance and permissions, AES-GCM-GMAC crypto. The credentials are those made by
// deploy/exo-security: <dir>/ca.pem (identity and permissions CA), <dir>/governance.p7s, and per
// role <dir>/<role>/cert.pem, key.pem, permissions.p7s (or flat: <dir>/<role>-cert.pem, ...,
// as systemd's LoadCredential= provides them). Off in this struct's default (test
// participants choose); the services turn it on unless run with --insecure.
struct SecurityConfig {
  bool enabled = false;
  std::string dir;   // credentials directory (required when enabled)
  std::string role;  // gateway, estimator, gait, controller, learner, monitor, sim-nodes, recorder, ...
};

// The files of `config` (ca, governance, cert, key, permissions), checked to exist: throws
// DdsError naming the first missing one and how to create it. Empty when not enabled.
std::vector<std::pair<std::string, std::string>> security_properties(const SecurityConfig& config);

struct DdsContextConfig {
  std::uint32_t domain_id = 0;  // 0..232 (UDP port range); several clusters need distinct ids
  // Every topic is "<topic_prefix>/<name>", so clusters that share a domain stay apart too.
  std::string topic_prefix = "exo";
  std::string qos_file;  // path of deploy/qos/exo_qos.xml (required)
  std::string participant_profile = "exo_localhost";
  std::string participant_name;  // announced in discovery (e.g. "exo-controller"); optional
  TransportConfig transport;     // kind profile: the XML profile as is
  SecurityConfig security;       // DDS-Security; off unless enabled
};

// Shared by a context and its endpoints, so an endpoint outliving its context does not touch
// freed entities (it finds participant == nullptr and does nothing). Internal.
struct ParticipantState {
  std::mutex mutex;
  std::atomic<bool> alive{false};  // false once the context has deleted the participant
  eprosima::fastdds::dds::DomainParticipant* participant = nullptr;
  eprosima::fastdds::dds::Publisher* publisher = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber = nullptr;
};

// Owns the process's DomainParticipant plus one Publisher and one Subscriber. Create it once
// at startup (it loads the XML and may throw DdsError), create Writers/Readers from it, and
// destroy them before it (one that outlives it becomes inert). Endpoint creation is thread-safe.
class DdsContext {
 public:
  explicit DdsContext(const DdsContextConfig& config);
  ~DdsContext();
  DdsContext(const DdsContext&) = delete;
  DdsContext& operator=(const DdsContext&) = delete;

  // "<topic_prefix>/<name>". Throws DdsError for an empty name.
  std::string topic_name(const std::string& name) const;

  // The topic "<prefix>/<name>" of the given type, created on first use (registering the type)
  // and shared by all endpoints of this context. Throws DdsError if the name is already used
  // with another type.
  eprosima::fastdds::dds::Topic& topic(const std::string& name,
                                       const eprosima::fastdds::dds::TypeSupport& type);

  eprosima::fastdds::dds::DomainParticipant& participant();
  eprosima::fastdds::dds::Publisher& publisher();
  eprosima::fastdds::dds::Subscriber& subscriber();
  const std::shared_ptr<ParticipantState>& state() const { return state_; }

  // Locators announced by every participant this one discovered (network hygiene check).
  DiscoveryRecorder& discovery() { return *discovery_; }
  const DiscoveryRecorder& discovery() const { return *discovery_; }

  const DdsContextConfig& config() const { return config_; }

 private:
  DdsContextConfig config_;
  std::unique_ptr<DiscoveryRecorder> discovery_;
  std::shared_ptr<ParticipantState> state_;
  std::mutex topics_mutex_;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
};

// Loads a Fast DDS XML profile file into the process-wide profile store (idempotent per path).
// Throws DdsError naming the path if it is missing, unreadable or not valid Fast DDS XML.
void load_qos_file(const std::string& path);

// Default location of the QoS file: $EXO_QOS_FILE if set, else `fallback`.
std::string qos_file_from_env(const std::string& fallback);

}  // namespace exo::dds
