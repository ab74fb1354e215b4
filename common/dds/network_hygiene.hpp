#pragma once

// Network hygiene (DESIGN.md): record every locator that discovered participants announce and
// report those that are neither loopback (127.0.0.0/8, ::1) nor shared memory.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <utility>
#include <mutex>
#include <string>
#include <vector>

#include <fastdds/dds/domain/DomainParticipantListener.hpp>

namespace exo::dds {

// One locator announced by a remote participant.
struct AnnouncedLocator {
  std::string participant_name;  // as announced (participant profile <name> / config)
  std::string participant_guid;  // GUID prefix, to tell same-named participants apart
  std::string role;       // "metatraffic unicast", "metatraffic multicast", "default unicast", ...
  std::int32_t kind = 0;  // LOCATOR_KIND_* (1 UDPv4, 2 UDPv6, 4 TCPv4, 8 TCPv6, 16 SHM)
  std::string address;    // printable address ("127.0.0.1", "SHM", ...)
  std::uint32_t port = 0;
  bool local_only = false;  // loopback or shared memory: stays on this machine

  std::string describe() const;  // one line for logs and test failure messages
};

// Listener that records announced locators. DdsContext installs one on its participant at
// creation, so no discovery is missed. Callbacks run on Fast DDS's discovery thread; the
// accessors lock and return copies, so they are safe from any thread.
class DiscoveryRecorder final : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  // Addresses outside loopback that are nevertheless expected (a test's own veth pair). They
  // are recorded but not reported by unexpected_locators().
  void allow_addresses(std::vector<std::string> addresses);

  std::vector<AnnouncedLocator> locators() const;
  // Locators that would leave the machine: not loopback, not SHM, not explicitly allowed.
  std::vector<AnnouncedLocator> unexpected_locators() const;
  // Participants discovered so far (each counted once, by GUID; removals do not decrease it).
  std::size_t participants_discovered() const;

  // DDS-Security, as seen by a secure participant (set_secure(true), done by DdsContext):
  // participants that announced themselves without security (none of our endpoints will ever
  // match theirs) and participants whose authentication failed (a certificate not of our CA,
  // a forged permissions document, ...). Each counted once by GUID prefix. A failed handshake
  // is reported by Fast DDS only on the side that detects it (the other side keeps resending
  // its request), so a participant with credentials that is still not authenticated
  // kAuthenticationGrace after its discovery counts as rejected too (unless it left before:
  // then it is not judged).
  struct SecurityCounters {
    std::size_t unauthenticated = 0;
    std::size_t rejected = 0;
    std::size_t authenticated = 0;
    std::string first_unauthenticated;  // "<name> <guid prefix>" of the first one, for a log line
    std::string first_rejected;
  };
  static constexpr double kAuthenticationGraceS = 5.0;
  void set_secure(bool secure);
  SecurityCounters security_counters() const;
  // Where the first unauthenticated and the first rejected participant are reported (one line
  // each, from the discovery thread; e.g. the service's logger). A report made before the sink
  // is set is handed to it when it is set.
  void set_security_event_sink(std::function<void(const std::string&)> sink);

  void on_participant_discovery(
      eprosima::fastdds::dds::DomainParticipant* participant,
      eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
  void onParticipantAuthentication(
      eprosima::fastdds::dds::DomainParticipant* participant,
      eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override;

 private:
  mutable std::mutex mutex_;
  std::vector<AnnouncedLocator> locators_;
  std::vector<std::string> participant_guids_;
  std::vector<std::string> allowed_addresses_;
  bool secure_ = false;
  SecurityCounters security_;
  std::vector<std::string> unauthenticated_guids_;
  std::vector<std::string> rejected_guids_;
  std::vector<std::string> authenticated_guids_;
  // Participants with credentials, by GUID prefix, and when they were discovered (steady s).
  std::vector<std::pair<std::string, double>> credentialed_;
  mutable std::vector<std::string> stuck_guids_;  // counted in security_counters()
  std::function<void(const std::string&)> sink_;
  mutable std::vector<std::string> pending_events_;
  void report(std::string event) const;  // with mutex_ held
  mutable SecurityCounters stuck_;
};

// True for UDP/TCP locators on 127.0.0.0/8 or ::1 and for shared-memory locators.
bool is_local_only(const eprosima::fastrtps::rtps::Locator_t& locator);

}  // namespace exo::dds
