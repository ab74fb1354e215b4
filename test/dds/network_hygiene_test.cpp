#include "dds/network_hygiene.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/rtps/builtin/data/ParticipantProxyData.h>
#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastrtps/utils/IPLocator.h>

namespace exo::dds {
namespace {

using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;
using eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
using eprosima::fastrtps::rtps::ParticipantProxyData;
using eprosima::fastrtps::rtps::RTPSParticipantAllocationAttributes;

Locator_t udp(const char* address, std::uint32_t port) {
  Locator_t locator;
  locator.kind = LOCATOR_KIND_UDPv4;
  IPLocator::setIPv4(locator, address);
  locator.port = port;
  return locator;
}

TEST(NetworkHygiene, ClassifiesLocators) {
  EXPECT_TRUE(is_local_only(udp("127.0.0.1", 7410)));
  EXPECT_TRUE(is_local_only(udp("127.12.0.3", 7410)));
  EXPECT_FALSE(is_local_only(udp("192.168.1.20", 7410)));
  EXPECT_FALSE(is_local_only(udp("239.255.0.1", 7400)));  // default discovery multicast group
  Locator_t shm;
  shm.kind = LOCATOR_KIND_SHM;
  EXPECT_TRUE(is_local_only(shm));
}

// The recorder must report what a participant on another interface would announce; the DDS
// tests can only show the negative (nothing reported) without sending off loopback.
TEST(NetworkHygiene, RecorderReportsNonLoopbackAnnouncements) {
  ParticipantProxyData proxy{RTPSParticipantAllocationAttributes()};
  proxy.m_guid.guidPrefix.value[0] = 0x42;
  proxy.m_participantName = "exo-remote";
  proxy.metatraffic_locators.add_unicast_locator(udp("127.0.0.1", 7410));
  proxy.metatraffic_locators.add_multicast_locator(udp("239.255.0.1", 7400));
  proxy.default_locators.add_unicast_locator(udp("192.0.2.7", 7411));

  DiscoveryRecorder recorder;
  ParticipantDiscoveryInfo info(proxy);
  info.status = ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT;
  recorder.on_participant_discovery(nullptr, std::move(info));

  EXPECT_EQ(recorder.participants_discovered(), 1U);
  EXPECT_EQ(recorder.locators().size(), 3U);
  auto unexpected = recorder.unexpected_locators();
  ASSERT_EQ(unexpected.size(), 2U);
  EXPECT_EQ(unexpected[0].role, "metatraffic multicast");
  EXPECT_EQ(unexpected[0].address, "239.255.0.1");
  EXPECT_EQ(unexpected[1].role, "default unicast");
  EXPECT_EQ(unexpected[1].participant_name, "exo-remote");

  // A test's own veth address can be allowed explicitly.
  recorder.allow_addresses({"192.0.2.7"});
  unexpected = recorder.unexpected_locators();
  ASSERT_EQ(unexpected.size(), 1U);
  EXPECT_EQ(unexpected[0].address, "239.255.0.1");

  // Removal does not erase the record (the check is about what was ever announced).
  ParticipantDiscoveryInfo removed(proxy);
  removed.status = ParticipantDiscoveryInfo::REMOVED_PARTICIPANT;
  recorder.on_participant_discovery(nullptr, std::move(removed));
  EXPECT_EQ(recorder.locators().size(), 3U);
}

// A participant with credentials (an identity token) that is still not authenticated
// kAuthenticationGraceS after its discovery is counted as refused; one that left before then
// was never judged and is not.
TEST(NetworkHygiene, ACredentialedParticipantThatLeftBeforeAuthenticatingIsNotCountedRefused) {
  DiscoveryRecorder recorder;
  recorder.set_secure(true);
  std::vector<std::string> events;
  recorder.set_security_event_sink([&](const std::string& e) { events.push_back(e); });
  const auto credentialed = [](std::uint8_t id, const char* name) {
    ParticipantProxyData proxy{RTPSParticipantAllocationAttributes()};
    proxy.m_guid.guidPrefix.value[0] = id;
    proxy.m_participantName = name;
    proxy.metatraffic_locators.add_unicast_locator(udp("127.0.0.1", 7410));
    proxy.identity_token_.class_id("DDS:Auth:PKI-DH:1.0");
    return proxy;
  };
  const ParticipantProxyData stays = credentialed(0x51, "exo-stays");
  const ParticipantProxyData leaves = credentialed(0x52, "exo-leaves");
  for (const auto* proxy : {&stays, &leaves}) {
    ParticipantDiscoveryInfo info(*proxy);
    info.status = ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT;
    recorder.on_participant_discovery(nullptr, std::move(info));
  }
  ParticipantDiscoveryInfo removed(leaves);
  removed.status = ParticipantDiscoveryInfo::REMOVED_PARTICIPANT;
  recorder.on_participant_discovery(nullptr, std::move(removed));
  EXPECT_EQ(recorder.security_counters().rejected, 0U) << "judged before the grace period";

  std::this_thread::sleep_for(
      std::chrono::duration<double>(DiscoveryRecorder::kAuthenticationGraceS + 0.2));
  const auto counters = recorder.security_counters();
  EXPECT_EQ(counters.rejected, 1U) << "the one that stayed, only";
  EXPECT_EQ(counters.unauthenticated, 0U);
  EXPECT_EQ(counters.first_rejected, [&] {
    std::ostringstream g;
    g << stays.m_guid.guidPrefix;
    return g.str();
  }());
  ASSERT_EQ(events.size(), 1U);
  EXPECT_NE(events[0].find("has credentials but is not authenticated"), std::string::npos)
      << events[0];
  // A verdict given stays when the participant leaves after it.
  ParticipantDiscoveryInfo stays_removed(stays);
  stays_removed.status = ParticipantDiscoveryInfo::REMOVED_PARTICIPANT;
  recorder.on_participant_discovery(nullptr, std::move(stays_removed));
  EXPECT_EQ(recorder.security_counters().rejected, 1U);
}

}  // namespace
}  // namespace exo::dds
