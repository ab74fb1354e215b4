#include "dds/transport_config.hpp"

#include <arpa/inet.h>

#include <cstdlib>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

namespace exo::dds {
namespace {

using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;

// Same segment size as exo_shm in deploy/qos/exo_qos.xml (room for a large policy snapshot).
constexpr std::uint32_t kShmSegmentSizeBytes = 2U * 1024U * 1024U;

void require_ipv4(const std::string& address, const char* what) {
  in_addr parsed{};
  if (inet_pton(AF_INET, address.c_str(), &parsed) != 1) {
    throw std::invalid_argument(std::string("DDS transport: ") + what + " '" + address +
                                "' is not a dotted IPv4 address");
  }
}

Locator_t udp_locator(const std::string& address, std::uint32_t port) {
  Locator_t locator;
  locator.kind = LOCATOR_KIND_UDPv4;
  IPLocator::setIPv4(locator, address);
  locator.port = port;  // 0: Fast DDS fills in the well-known port(s) of the domain
  return locator;
}

// "a.b.c.d" or "a.b.c.d:port".
Locator_t parse_peer(const std::string& text) {
  const auto colon = text.find(':');
  const std::string address = text.substr(0, colon);
  std::uint32_t port = 0;
  if (colon != std::string::npos) {
    const std::string port_text = text.substr(colon + 1);
    char* end = nullptr;
    const unsigned long value = std::strtoul(port_text.c_str(), &end, 10);
    if (port_text.empty() || *end != '\0' || value == 0 || value > 65535) {
      throw std::invalid_argument("DDS transport: initial peer '" + text +
                                  "' has an invalid port (expected 1..65535)");
    }
    port = static_cast<std::uint32_t>(value);
  }
  require_ipv4(address, "initial peer");
  return udp_locator(address, port);
}

std::vector<std::string> split_commas(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    if (!item.empty()) items.push_back(item);
  }
  return items;
}

void set_udp_transport(const std::vector<std::string>& whitelist,
                       const std::vector<std::string>& peers, std::uint32_t peers_range,
                       bool shared_memory, eprosima::fastdds::dds::DomainParticipantQos& qos) {
  for (const auto& address : whitelist) require_ipv4(address, "interface address");

  auto& transport = qos.transport();
  transport.use_builtin_transports = false;
  transport.user_transports.clear();
  if (shared_memory) {
    auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
    shm->segment_size(kShmSegmentSizeBytes);
    transport.user_transports.push_back(shm);
  }
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList = whitelist;
  udp->maxInitialPeersRange = peers_range;
  transport.user_transports.push_back(udp);

  // Metatraffic unicast on the whitelisted addresses only and no multicast locator: Fast DDS
  // would add its default multicast group if both lists were empty.
  auto& builtin = qos.wire_protocol().builtin;
  builtin.metatrafficUnicastLocatorList.clear();
  builtin.metatrafficMulticastLocatorList.clear();
  for (const auto& address : whitelist) {
    builtin.metatrafficUnicastLocatorList.push_back(udp_locator(address, 0));
  }
  builtin.initialPeersList.clear();
  for (const auto& peer : peers) builtin.initialPeersList.push_back(parse_peer(peer));
  builtin.avoid_builtin_multicast = true;

  // User data: one locator per transport and whitelisted interface, chosen by Fast DDS.
  qos.wire_protocol().default_unicast_locator_list.clear();
  qos.wire_protocol().default_multicast_locator_list.clear();
}

bool uses_discovery_server(const eprosima::fastdds::dds::DomainParticipantQos& qos) {
  using eprosima::fastrtps::rtps::DiscoveryProtocol_t;
  const auto protocol = qos.wire_protocol().builtin.discovery_config.discoveryProtocol;
  return protocol == DiscoveryProtocol_t::CLIENT || protocol == DiscoveryProtocol_t::SUPER_CLIENT ||
         protocol == DiscoveryProtocol_t::SERVER || protocol == DiscoveryProtocol_t::BACKUP;
}

}  // namespace

TransportKind parse_transport_kind(const std::string& text) {
  if (text == "profile") return TransportKind::profile;
  if (text == "localhost") return TransportKind::localhost;
  if (text == "udp") return TransportKind::udp;
  throw std::invalid_argument("DDS transport '" + text +
                              "' is unknown (expected profile, localhost or udp)");
}

const char* to_string(TransportKind kind) noexcept {
  switch (kind) {
    case TransportKind::profile: return "profile";
    case TransportKind::localhost: return "localhost";
    case TransportKind::udp: return "udp";
  }
  return "?";
}

TransportConfig transport_config_from_env(TransportConfig base) {
  if (const char* kind = std::getenv("EXO_DDS_TRANSPORT")) {
    base.kind = parse_transport_kind(kind);
  }
  if (const char* interfaces = std::getenv("EXO_DDS_INTERFACES")) {
    base.interface_whitelist = split_commas(interfaces);
  }
  if (const char* peers = std::getenv("EXO_DDS_PEERS")) {
    base.initial_peers = split_commas(peers);
  }
  return base;
}

void apply_transport(const TransportConfig& config,
                     eprosima::fastdds::dds::DomainParticipantQos& qos) {
  switch (config.kind) {
    case TransportKind::profile:
      return;
    case TransportKind::localhost:
      set_udp_transport({"127.0.0.1"}, {"127.0.0.1"}, config.max_initial_peers_range,
                        /*shared_memory=*/true, qos);
      return;
    case TransportKind::udp:
      if (config.interface_whitelist.empty()) {
        throw std::invalid_argument(
            "DDS transport 'udp' needs at least one interface address (interface_whitelist or "
            "EXO_DDS_INTERFACES); refusing to listen on every interface");
      }
      // A Discovery Server client (participant profile exo_discovery_client) meets the others
      // through the servers of its profile; anything else needs peers, multicast being off.
      if (config.initial_peers.empty() && !uses_discovery_server(qos)) {
        throw std::invalid_argument(
            "DDS transport 'udp' needs at least one initial peer (initial_peers or "
            "EXO_DDS_PEERS) or a Discovery Server profile (exo_discovery_client): multicast "
            "discovery is off");
      }
      set_udp_transport(config.interface_whitelist, config.initial_peers,
                        config.max_initial_peers_range, /*shared_memory=*/false, qos);
      return;
  }
}

}  // namespace exo::dds
