#include "dds/transport_config.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <stdexcept>

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include "dds/network_hygiene.hpp"

namespace exo::dds {
namespace {

using eprosima::fastdds::dds::DomainParticipantQos;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;

TEST(TransportConfig, ParsesKnownKindsAndRejectsOthers) {
  EXPECT_EQ(parse_transport_kind("profile"), TransportKind::profile);
  EXPECT_EQ(parse_transport_kind("localhost"), TransportKind::localhost);
  EXPECT_EQ(parse_transport_kind("udp"), TransportKind::udp);
  EXPECT_THROW(parse_transport_kind("multicast"), std::invalid_argument);
}

TEST(TransportConfig, ProfileKindLeavesQosUntouched) {
  DomainParticipantQos qos;
  const DomainParticipantQos before = qos;
  apply_transport(TransportConfig{}, qos);
  EXPECT_TRUE(qos == before);
}

TEST(TransportConfig, UdpBuildsWhitelistedUnicastOnlyDiscovery) {
  TransportConfig config;
  config.kind = TransportKind::udp;
  config.interface_whitelist = {"10.77.0.2"};
  config.initial_peers = {"10.77.0.1", "10.77.0.1:7412"};
  DomainParticipantQos qos;
  apply_transport(config, qos);

  EXPECT_FALSE(qos.transport().use_builtin_transports);
  ASSERT_EQ(qos.transport().user_transports.size(), 1U);  // no SHM across the namespace
  auto udp = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(
      qos.transport().user_transports.front());
  ASSERT_NE(udp, nullptr);
  ASSERT_EQ(udp->interfaceWhiteList.size(), 1U);
  EXPECT_EQ(udp->interfaceWhiteList.front(), "10.77.0.2");

  const auto& builtin = qos.wire_protocol().builtin;
  EXPECT_TRUE(builtin.metatrafficMulticastLocatorList.empty());
  ASSERT_EQ(builtin.metatrafficUnicastLocatorList.size(), 1U);
  EXPECT_EQ(IPLocator::toIPv4string(*builtin.metatrafficUnicastLocatorList.begin()), "10.77.0.2");
  ASSERT_EQ(builtin.initialPeersList.size(), 2U);
  auto peer = builtin.initialPeersList.begin();
  EXPECT_EQ(peer->port, 0U);  // expanded by Fast DDS to the domain's well-known ports
  ++peer;
  EXPECT_EQ(peer->port, 7412U);
}

TEST(TransportConfig, LocalhostIsShmPlusLoopbackUdp) {
  TransportConfig config;
  config.kind = TransportKind::localhost;
  DomainParticipantQos qos;
  apply_transport(config, qos);
  ASSERT_EQ(qos.transport().user_transports.size(), 2U);
  EXPECT_NE(std::dynamic_pointer_cast<eprosima::fastdds::rtps::SharedMemTransportDescriptor>(
                qos.transport().user_transports[0]),
            nullptr);
  for (const auto& locator : qos.wire_protocol().builtin.metatrafficUnicastLocatorList) {
    EXPECT_TRUE(is_local_only(locator));
  }
  for (const auto& locator : qos.wire_protocol().builtin.initialPeersList) {
    EXPECT_TRUE(is_local_only(locator));
  }
}

TEST(TransportConfig, UdpWithoutAddressesIsRefused) {
  TransportConfig config;
  config.kind = TransportKind::udp;
  DomainParticipantQos qos;
  EXPECT_THROW(apply_transport(config, qos), std::invalid_argument);
  config.interface_whitelist = {"10.77.0.2"};
  EXPECT_THROW(apply_transport(config, qos), std::invalid_argument);  // no peers
  config.initial_peers = {"not-an-address"};
  EXPECT_THROW(apply_transport(config, qos), std::invalid_argument);
  config.initial_peers = {"10.77.0.1:99999"};
  EXPECT_THROW(apply_transport(config, qos), std::invalid_argument);
}

// A Discovery Server client needs no initial peers: its profile names the server; the
// transport still narrows it to the given interfaces and keeps the server list.
TEST(TransportConfig, UdpDiscoveryServerClientNeedsNoPeers) {
  using eprosima::fastrtps::rtps::DiscoveryProtocol_t;
  TransportConfig config;
  config.kind = TransportKind::udp;
  config.interface_whitelist = {"10.77.0.2"};
  DomainParticipantQos simple;
  EXPECT_THROW(apply_transport(config, simple), std::invalid_argument);
  DomainParticipantQos client;
  client.wire_protocol().builtin.discovery_config.discoveryProtocol = DiscoveryProtocol_t::CLIENT;
  eprosima::fastrtps::rtps::RemoteServerAttributes server;
  server.ReadguidPrefix("44.53.00.5f.45.50.52.4f.53.49.4d.41");
  Locator_t locator;
  IPLocator::setIPv4(locator, "10.77.0.1");
  locator.port = 21182;
  server.metatrafficUnicastLocatorList.push_back(locator);
  client.wire_protocol().builtin.discovery_config.m_DiscoveryServers.push_back(server);
  ASSERT_NO_THROW(apply_transport(config, client));
  EXPECT_TRUE(client.wire_protocol().builtin.initialPeersList.empty());
  EXPECT_EQ(client.wire_protocol().builtin.discovery_config.m_DiscoveryServers.size(), 1U);
  EXPECT_EQ(client.wire_protocol().builtin.metatrafficUnicastLocatorList.size(), 1U);
  EXPECT_TRUE(client.wire_protocol().builtin.metatrafficMulticastLocatorList.empty());
}

TEST(TransportConfig, EnvironmentOverridesFields) {
  setenv("EXO_DDS_TRANSPORT", "udp", 1);
  setenv("EXO_DDS_INTERFACES", "10.77.0.2,127.0.0.1", 1);
  setenv("EXO_DDS_PEERS", "10.77.0.1", 1);
  const TransportConfig config = transport_config_from_env(TransportConfig{});
  unsetenv("EXO_DDS_TRANSPORT");
  unsetenv("EXO_DDS_INTERFACES");
  unsetenv("EXO_DDS_PEERS");
  EXPECT_EQ(config.kind, TransportKind::udp);
  ASSERT_EQ(config.interface_whitelist.size(), 2U);
  EXPECT_EQ(config.interface_whitelist[1], "127.0.0.1");
  ASSERT_EQ(config.initial_peers.size(), 1U);
}

}  // namespace
}  // namespace exo::dds
