#include "dds/context.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>

#include <fastdds/dds/core/status/StatusMask.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

namespace exo::dds {
namespace fdds = eprosima::fastdds::dds;
namespace {

// RTPS well-known ports are 7400 + 250 * domain + offsets (< 250); above 232 they overflow the
// 16-bit UDP port space.
constexpr std::uint32_t kMaxDomainId = 232;

std::mutex& loaded_files_mutex() {
  static std::mutex mutex;
  return mutex;
}

}  // namespace

void load_qos_file(const std::string& path) {
  if (path.empty()) {
    throw DdsError("no DDS QoS file given: set qos_file (e.g. deploy/qos/exo_qos.xml) or EXO_QOS_FILE");
  }
  std::lock_guard<std::mutex> lock(loaded_files_mutex());
  static std::set<std::string> loaded;
  if (loaded.count(path) != 0) return;
  {
    std::ifstream probe(path);
    if (!probe) {
      throw DdsError("DDS QoS file '" + path + "' does not exist or is not readable");
    }
  }
  if (fdds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(path) !=
      ReturnCode_t::RETCODE_OK) {
    throw DdsError("DDS QoS file '" + path +
                   "' is not a valid Fast DDS 2.9 XML profile file (Fast DDS logged the "
                   "offending element above)");
  }
  loaded.insert(path);
}

std::string qos_file_from_env(const std::string& fallback) {
  const char* path = std::getenv("EXO_QOS_FILE");
  return (path != nullptr && *path != '\0') ? std::string(path) : fallback;
}

std::vector<std::pair<std::string, std::string>> security_properties(const SecurityConfig& config) {
  if (!config.enabled) return {};
  namespace fs = std::filesystem;
  if (config.dir.empty()) {
    throw DdsError("DDS-Security is on but no credentials directory is given (create one with "
                   "deploy/exo-security init --dir DIR)");
  }
  if (config.role.empty()) throw DdsError("DDS-Security is on but no role is given");
  const fs::path dir(config.dir);
  // Two layouts: deploy/exo-security's (<dir>/<role>/cert.pem, ...) and a flat one
  // (<dir>/<role>-cert.pem, ...), which is what systemd's LoadCredential= gives a unit.
  std::error_code nested_ec;
  const bool nested = fs::is_directory(dir / config.role, nested_ec);
  const auto role_file = [&](const std::string& name) {
    return nested ? dir / config.role / name : dir / (config.role + "-" + name);
  };
  const std::pair<const char*, fs::path> files[] = {
      {"CA certificate", dir / "ca.pem"},
      {"signed governance", dir / "governance.p7s"},
      {"certificate", role_file("cert.pem")},
      {"private key", role_file("key.pem")},
      {"signed permissions", role_file("permissions.p7s")},
  };
  for (const auto& [what, path] : files) {
    std::error_code ec;
    if (fs::is_regular_file(path, ec) && ::access(path.c_str(), R_OK) != 0) {
      throw DdsError("DDS-Security: " + std::string(what) + " of role '" + config.role + "' " +
                     path.string() + " exists but this process (uid " + std::to_string(::getuid()) +
                     ") cannot read it");
    }
    if (!fs::is_regular_file(path, ec)) {
      throw DdsError("DDS-Security: " + std::string(what) + " of role '" + config.role + "' not found: " +
                     path.string() + " (create the credentials with deploy/exo-security init --dir " +
                     config.dir + ", or run with --insecure)");
    }
  }
  const auto file = [](const fs::path& p) { return "file://" + fs::absolute(p).string(); };
  const std::string pki = "dds.sec.auth.builtin.PKI-DH.";
  const std::string access = "dds.sec.access.builtin.Access-Permissions.";
  return {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {pki + "identity_ca", file(dir / "ca.pem")},
      {pki + "identity_certificate", file(role_file("cert.pem"))},
      {pki + "private_key", file(role_file("key.pem"))},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {access + "permissions_ca", file(dir / "ca.pem")},
      {access + "governance", file(dir / "governance.p7s")},
      {access + "permissions", file(role_file("permissions.p7s"))},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
}

DdsContext::DdsContext(const DdsContextConfig& config)
    : config_(config),
      discovery_(std::make_unique<DiscoveryRecorder>()),
      state_(std::make_shared<ParticipantState>()) {
  if (config_.domain_id > kMaxDomainId) {
    throw DdsError("DDS domain id " + std::to_string(config_.domain_id) +
                   " is out of range (0.." + std::to_string(kMaxDomainId) + ")");
  }
  if (config_.topic_prefix.empty()) {
    throw DdsError("DDS topic prefix is empty: give one (e.g. \"exo\") so clusters stay apart");
  }
  load_qos_file(config_.qos_file);

  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(config_.participant_profile, qos) !=
      ReturnCode_t::RETCODE_OK) {
    throw DdsError("DDS participant profile '" + config_.participant_profile +
                   "' is not defined in QoS file '" + config_.qos_file +
                   "' (expected exo_localhost, exo_udp_only or exo_network)");
  }
  try {
    apply_transport(config_.transport, qos);
  } catch (const std::invalid_argument& error) {
    throw DdsError(error.what());
  }
  if (!config_.participant_name.empty()) qos.name(config_.participant_name);
  for (auto& [name, value] : security_properties(config_.security)) {
    qos.properties().properties().emplace_back(name, value);
  }

  discovery_->set_secure(config_.security.enabled);
  // Mask none: the recorder only needs on_participant_discovery, which Fast DDS delivers
  // regardless of the mask; a participant-level data_on_readers status would otherwise
  // intercept the readers' on_data_available.
  auto* participant = factory->create_participant(config_.domain_id, qos, discovery_.get(),
                                                  fdds::StatusMask::none());
  if (participant == nullptr) {
    throw DdsError("cannot create the DDS participant (domain " +
                   std::to_string(config_.domain_id) + ", profile '" +
                   config_.participant_profile + "', transport " +
                   to_string(config_.transport.kind) +
                   (config_.security.enabled
                        ? ", DDS-Security role '" + config_.security.role + "' from " +
                              config_.security.dir +
                              "): check the credentials (deploy/exo-security check --dir " +
                              config_.security.dir + ") and that the whitelisted addresses exist"
                        : "): check that the whitelisted addresses exist on this host"));
  }
  auto* publisher = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  auto* subscriber = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher == nullptr || subscriber == nullptr) {
    participant->delete_contained_entities();
    factory->delete_participant(participant);
    throw DdsError("cannot create the DDS publisher/subscriber of domain " +
                   std::to_string(config_.domain_id));
  }
  std::lock_guard<std::mutex> lock(state_->mutex);
  state_->participant = participant;
  state_->publisher = publisher;
  state_->subscriber = subscriber;
  state_->alive.store(true, std::memory_order_release);
}

DdsContext::~DdsContext() {
  std::lock_guard<std::mutex> lock(state_->mutex);
  state_->alive.store(false, std::memory_order_release);
  if (state_->participant != nullptr) {
    // Deletes the remaining endpoints too; their Writer/Reader objects then see alive == false.
    state_->participant->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(state_->participant);
  }
  state_->participant = nullptr;
  state_->publisher = nullptr;
  state_->subscriber = nullptr;
}

std::string DdsContext::topic_name(const std::string& name) const {
  if (name.empty()) throw DdsError("DDS topic name is empty");
  return config_.topic_prefix + "/" + name;
}

fdds::Topic& DdsContext::topic(const std::string& name, const fdds::TypeSupport& type) {
  const std::string full_name = topic_name(name);
  std::lock_guard<std::mutex> lock(topics_mutex_);
  auto found = topics_.find(full_name);
  if (found != topics_.end()) {
    if (found->second->get_type_name() != type.get_type_name()) {
      throw DdsError("DDS topic '" + full_name + "' is already used with type " +
                     found->second->get_type_name() + ", not " + type.get_type_name());
    }
    return *found->second;
  }
  auto& dds_participant = participant();
  // Another context endpoint may have registered the type already (with its own TypeSupport
  // object, which Fast DDS would reject as a different type of the same name).
  if (dds_participant.find_type(type.get_type_name()).empty() &&
      type.register_type(&dds_participant) != ReturnCode_t::RETCODE_OK) {
    throw DdsError("cannot register DDS type " + type.get_type_name());
  }
  auto* created = dds_participant.create_topic(full_name, type.get_type_name(),
                                               fdds::TOPIC_QOS_DEFAULT);
  if (created == nullptr) {
    throw DdsError("cannot create DDS topic '" + full_name + "' of type " + type.get_type_name());
  }
  topics_.emplace(full_name, created);
  return *created;
}

fdds::DomainParticipant& DdsContext::participant() { return *state_->participant; }
fdds::Publisher& DdsContext::publisher() { return *state_->publisher; }
fdds::Subscriber& DdsContext::subscriber() { return *state_->subscriber; }

}  // namespace exo::dds
