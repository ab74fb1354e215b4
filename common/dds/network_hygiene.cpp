#include "dds/network_hygiene.hpp"

#include <algorithm>
#include <chrono>
#include <sstream>

#include <fastdds/rtps/builtin/data/ParticipantProxyData.h>
#include <fastdds/rtps/common/Locator.h>
#include <fastrtps/utils/IPLocator.h>

namespace exo::dds {
namespace {

double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

bool contains(const std::vector<std::string>& guids, const std::string& guid) {
  return std::find(guids.begin(), guids.end(), guid) != guids.end();
}

using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;
using eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;

std::string address_of(const Locator_t& locator) {
  switch (locator.kind) {
    case LOCATOR_KIND_UDPv4:
    case LOCATOR_KIND_TCPv4:
      return IPLocator::toIPv4string(locator);
    case LOCATOR_KIND_UDPv6:
    case LOCATOR_KIND_TCPv6:
      return IPLocator::toIPv6string(locator);
    case LOCATOR_KIND_SHM:
      return "SHM";
    default: {
      std::ostringstream text;
      text << locator;
      return text.str();
    }
  }
}

template <class Locators>
void append(const Locators& list, const std::string& role, const std::string& name,
            const std::string& guid, std::vector<AnnouncedLocator>& out) {
  for (const Locator_t& locator : list) {
    AnnouncedLocator entry;
    entry.participant_name = name;
    entry.participant_guid = guid;
    entry.role = role;
    entry.kind = locator.kind;
    entry.address = address_of(locator);
    entry.port = locator.port;
    entry.local_only = is_local_only(locator);
    out.push_back(std::move(entry));
  }
}

}  // namespace

bool is_local_only(const Locator_t& locator) {
  switch (locator.kind) {
    case LOCATOR_KIND_SHM:
      return true;
    case LOCATOR_KIND_UDPv4:
    case LOCATOR_KIND_TCPv4:
      // IPv4 sits in the last four bytes of the 16-byte address; 127.0.0.0/8 is loopback.
      return locator.address[12] == 127;
    case LOCATOR_KIND_UDPv6:
    case LOCATOR_KIND_TCPv6: {
      static const std::uint8_t kLoopbackV6[16] = {0, 0, 0, 0, 0, 0, 0, 0,
                                                   0, 0, 0, 0, 0, 0, 0, 1};
      return std::equal(std::begin(kLoopbackV6), std::end(kLoopbackV6), locator.address);
    }
    default:
      return false;
  }
}

std::string AnnouncedLocator::describe() const {
  std::ostringstream text;
  text << participant_name << " [" << participant_guid << "] " << role << ": kind " << kind
       << " " << address << ":" << port;
  return text.str();
}

void DiscoveryRecorder::allow_addresses(std::vector<std::string> addresses) {
  std::lock_guard<std::mutex> lock(mutex_);
  allowed_addresses_ = std::move(addresses);
}

std::vector<AnnouncedLocator> DiscoveryRecorder::locators() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return locators_;
}

std::vector<AnnouncedLocator> DiscoveryRecorder::unexpected_locators() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<AnnouncedLocator> unexpected;
  for (const auto& locator : locators_) {
    const bool allowed = std::find(allowed_addresses_.begin(), allowed_addresses_.end(),
                                   locator.address) != allowed_addresses_.end();
    if (!locator.local_only && !allowed) unexpected.push_back(locator);
  }
  return unexpected;
}

std::size_t DiscoveryRecorder::participants_discovered() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return participant_guids_.size();
}

void DiscoveryRecorder::on_participant_discovery(
    eprosima::fastdds::dds::DomainParticipant* /*participant*/, ParticipantDiscoveryInfo&& info) {
  const auto& proxy = info.info;
  std::ostringstream guid_text;
  guid_text << proxy.m_guid.guidPrefix;
  const std::string guid = guid_text.str();
  if (info.status == ParticipantDiscoveryInfo::REMOVED_PARTICIPANT ||
      info.status == ParticipantDiscoveryInfo::DROPPED_PARTICIPANT) {
    // One with credentials that left (or whose lease ran out) before its handshake ended was
    // neither authenticated nor refused: it is not judged after the grace period (a verdict
    // already given stays; a rediscovery starts a new grace period).
    std::lock_guard<std::mutex> lock(mutex_);
    if (!contains(authenticated_guids_, guid) && !contains(stuck_guids_, guid)) {
      credentialed_.erase(std::remove_if(credentialed_.begin(), credentialed_.end(),
                                         [&](const auto& c) { return c.first == guid; }),
                          credentialed_.end());
    }
    return;
  }
  if (info.status != ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT &&
      info.status != ParticipantDiscoveryInfo::CHANGED_QOS_PARTICIPANT) {
    return;
  }
  const std::string name = proxy.m_participantName.to_string();

  std::vector<AnnouncedLocator> found;
  append(proxy.metatraffic_locators.unicast, "metatraffic unicast", name, guid, found);
  append(proxy.metatraffic_locators.multicast, "metatraffic multicast", name, guid, found);
  append(proxy.default_locators.unicast, "default unicast", name, guid, found);
  append(proxy.default_locators.multicast, "default multicast", name, guid, found);

  std::lock_guard<std::mutex> lock(mutex_);
  if (!contains(participant_guids_, guid)) {
    participant_guids_.push_back(guid);
  }
  // A participant with credentials: authenticated or refused later (onParticipantAuthentication,
  // or security_counters() once the grace period is over).
  if (secure_ && !proxy.identity_token_.class_id().empty() &&
      std::none_of(credentialed_.begin(), credentialed_.end(),
                   [&](const auto& c) { return c.first == guid; })) {
    credentialed_.emplace_back(guid, steady_seconds());
  }
  // A participant without an identity token runs without DDS-Security: a secure participant
  // never authenticates it, so it cannot match any of our endpoints. Counted, so it is seen.
  if (secure_ && proxy.identity_token_.class_id().empty() &&
      !contains(unauthenticated_guids_, guid)) {
    unauthenticated_guids_.push_back(guid);
    ++security_.unauthenticated;
    if (security_.first_unauthenticated.empty()) {
      security_.first_unauthenticated = name + " " + guid;
      report("DDS-Security: participant '" + name + "' (" + guid +
             ") has no credentials: refused, none of its samples will be taken (further ones counted)");
    }
  }
  // A QoS change re-announces the locators: keep each (participant, role, locator) once.
  for (auto& entry : found) {
    const bool known = std::any_of(locators_.begin(), locators_.end(), [&](const auto& seen) {
      return seen.participant_guid == entry.participant_guid && seen.role == entry.role &&
             seen.kind == entry.kind && seen.address == entry.address && seen.port == entry.port;
    });
    if (!known) locators_.push_back(std::move(entry));
  }
}

void DiscoveryRecorder::set_secure(bool secure) {
  std::lock_guard<std::mutex> lock(mutex_);
  secure_ = secure;
}

DiscoveryRecorder::SecurityCounters DiscoveryRecorder::security_counters() const {
  std::lock_guard<std::mutex> lock(mutex_);
  const double now = steady_seconds();
  for (const auto& [guid, since] : credentialed_) {
    if (now - since < kAuthenticationGraceS || contains(authenticated_guids_, guid) ||
        contains(rejected_guids_, guid) || contains(stuck_guids_, guid)) {
      continue;
    }
    stuck_guids_.push_back(guid);
    if (security_.first_rejected.empty() && stuck_.first_rejected.empty()) {
      stuck_.first_rejected = guid;
      report("DDS-Security: participant " + guid + " has credentials but is not authenticated " +
             std::to_string(static_cast<int>(kAuthenticationGraceS)) +
             " s after its discovery (a certificate not of our CA?): refused");
    }
  }
  SecurityCounters counters = security_;
  // One that authenticated after all (a slow handshake) is not refused.
  for (const auto& guid : stuck_guids_)
    counters.rejected += contains(authenticated_guids_, guid) ? 0 : 1;
  if (counters.first_rejected.empty()) counters.first_rejected = stuck_.first_rejected;
  return counters;
}

void DiscoveryRecorder::onParticipantAuthentication(
    eprosima::fastdds::dds::DomainParticipant* /*participant*/,
    eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) {
  using eprosima::fastrtps::rtps::ParticipantAuthenticationInfo;
  std::ostringstream guid_text;
  guid_text << info.guid.guidPrefix;
  const std::string guid = guid_text.str();
  std::lock_guard<std::mutex> lock(mutex_);
  // A participant without credentials is reported here as unauthorized too: counted once, as
  // unauthenticated (on_participant_discovery).
  if (contains(unauthenticated_guids_, guid)) return;
  auto& seen = info.status == ParticipantAuthenticationInfo::AUTHORIZED_PARTICIPANT
                   ? authenticated_guids_
                   : rejected_guids_;
  if (contains(seen, guid)) return;
  seen.push_back(guid);
  if (info.status == ParticipantAuthenticationInfo::AUTHORIZED_PARTICIPANT) {
    ++security_.authenticated;
  } else {
    ++security_.rejected;
    if (security_.first_rejected.empty()) {
      security_.first_rejected = guid;
      report("DDS-Security: participant " + guid +
             " failed authentication or access control (a certificate not of our CA, or "
             "permissions not signed by it): refused (further ones counted)");
    }
  }
}

void DiscoveryRecorder::set_security_event_sink(std::function<void(const std::string&)> sink) {
  std::lock_guard<std::mutex> lock(mutex_);
  sink_ = std::move(sink);
  if (!sink_) return;
  for (const auto& event : pending_events_) sink_(event);
  pending_events_.clear();
}

void DiscoveryRecorder::report(std::string event) const {
  if (sink_) {
    sink_(event);
  } else if (pending_events_.size() < 8) {
    pending_events_.push_back(std::move(event));
  }
}

}  // namespace exo::dds
