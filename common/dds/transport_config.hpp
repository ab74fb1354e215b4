#pragma once

// Transport selection for a participant: the XML profile as is, or one built in code when the
// addresses are only known at run time (a network namespace's veth addresses).

#include <cstdint>
#include <string>
#include <vector>

namespace eprosima::fastdds::dds {
class DomainParticipantQos;
}

namespace exo::dds {

enum class TransportKind {
  profile,    // use the participant profile's transports unchanged (default)
  localhost,  // SHM + UDPv4 whitelisted to 127.0.0.1, discovery via 127.0.0.1 (= exo_localhost)
  udp,        // UDPv4 only on interface_whitelist, discovery via initial_peers (no SHM)
};

struct TransportConfig {
  TransportKind kind = TransportKind::profile;
  // udp: IPv4 addresses of this host's interfaces to use (required). Metatraffic unicast
  // locators are opened on each. localhost: ignored.
  std::vector<std::string> interface_whitelist;
  // udp: where the other participants are, "a.b.c.d" (expanded to the well-known ports of
  // participant ids 0..max_initial_peers_range-1 of the domain) or "a.b.c.d:port" (required).
  // Include 127.0.0.1 (and whitelist it) to also reach local processes. localhost: ignored.
  std::vector<std::string> initial_peers;
  std::uint32_t max_initial_peers_range = 32;  // as deploy/qos/exo_qos.xml (why: there)
};

// "profile" | "localhost" | "udp"; throws std::invalid_argument naming the accepted values.
TransportKind parse_transport_kind(const std::string& text);
const char* to_string(TransportKind kind) noexcept;

// Overrides `base` from the environment, for processes started inside a namespace by a script:
//   EXO_DDS_TRANSPORT=profile|localhost|udp
//   EXO_DDS_INTERFACES=10.77.0.2[,more]     (comma-separated)
//   EXO_DDS_PEERS=10.77.0.1[,10.77.0.1:7412] (comma-separated)
// Unset variables leave the field as it is.
TransportConfig transport_config_from_env(TransportConfig base);

// Replaces the transports and discovery locators of `qos` as `config` says (no-op for
// `profile`). Throws std::invalid_argument for an empty whitelist/peer list with `udp` or an
// address that is not dotted IPv4.
void apply_transport(const TransportConfig& config,
                     eprosima::fastdds::dds::DomainParticipantQos& qos);

}  // namespace exo::dds
