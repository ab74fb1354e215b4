// The udp CAN backend: several instances on one loopback multicast group behave like one bus.

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstring>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "can/can_bus.hpp"
#include "can/protocol.hpp"
#include "can/udp_can_bus.hpp"

namespace exo::can {
namespace {

using std::chrono::milliseconds;

// A port per test and process, so parallel test runs (and other users' clusters) do not mix.
std::uint16_t unique_port(unsigned test_slot) {
  return static_cast<std::uint16_t>(40000 + (::getpid() % 2000) * 8 + test_slot);
}

// A group of its own, so a running cluster on the default group (239.0.0.1) cannot mix in.
const std::string kTestGroup = "239.255.77.1";

// Generous bound for loopback delivery; it only limits how long a failing test hangs.
constexpr milliseconds kDeliveryTimeout{2000};

can_frame make_frame(canid_t id, std::uint8_t length, std::uint8_t fill) {
  can_frame frame{};
  frame.can_id = id;
  frame.len = length;
  for (std::uint8_t i = 0; i < length; ++i) {
    frame.data[i] = static_cast<std::uint8_t>(fill + i);
  }
  return frame;
}

bool same_frame(const can_frame& a, const can_frame& b) {
  return a.can_id == b.can_id && a.len == b.len && std::memcmp(a.data, b.data, a.len) == 0;
}

// Sends a raw datagram to the group from a plain socket (as a foreign or broken tool would).
void send_raw_datagram(std::uint16_t port, const void* bytes, std::size_t size) {
  const int raw = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(raw, 0);
  in_addr loopback{};
  ::inet_pton(AF_INET, "127.0.0.1", &loopback);
  ASSERT_EQ(::setsockopt(raw, IPPROTO_IP, IP_MULTICAST_IF, &loopback, sizeof(loopback)), 0);
  const int ttl = 0;
  ASSERT_EQ(::setsockopt(raw, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof(ttl)), 0);
  sockaddr_in group{};
  group.sin_family = AF_INET;
  group.sin_port = htons(port);
  ::inet_pton(AF_INET, kTestGroup.c_str(), &group.sin_addr);
  ASSERT_EQ(::sendto(raw, bytes, size, 0, reinterpret_cast<const sockaddr*>(&group), sizeof(group)),
            static_cast<ssize_t>(size));
  ::close(raw);
}

TEST(UdpCanDatagram, RoundTripsTheFixedLayout) {
  can_frame frame = make_frame(0x1234567 | CAN_EFF_FLAG, 8, 0xA0);
  frame.len8_dlc = 12;
  std::array<std::uint8_t, kUdpCanTaggedFrameSize> datagram;
  ASSERT_EQ(encode_udp_can_datagram(frame, 0x1122334455667788ULL, datagram),
            kUdpCanTaggedFrameSize);
  // The documented layout, byte by byte: little-endian id, len, len8_dlc, data, tag.
  EXPECT_EQ(datagram[0], 0x67);
  EXPECT_EQ(datagram[3], 0x81);  // 0x01 | CAN_EFF_FLAG >> 24
  EXPECT_EQ(datagram[4], 8);
  EXPECT_EQ(datagram[7], 12);
  EXPECT_EQ(datagram[8], 0xA0);
  EXPECT_EQ(datagram[16], 0x88);
  EXPECT_EQ(datagram[23], 0x11);

  can_frame back{};
  bool has_tag = false;
  std::uint64_t tag = 0;
  ASSERT_TRUE(decode_udp_can_datagram(datagram.data(), datagram.size(), back, has_tag, tag));
  EXPECT_TRUE(same_frame(frame, back));
  EXPECT_EQ(back.len8_dlc, 12);
  EXPECT_TRUE(has_tag);
  EXPECT_EQ(tag, 0x1122334455667788ULL);

  ASSERT_TRUE(decode_udp_can_datagram(datagram.data(), kUdpCanFrameSize, back, has_tag, tag));
  EXPECT_FALSE(has_tag);
  EXPECT_FALSE(decode_udp_can_datagram(datagram.data(), 17, back, has_tag, tag));
  datagram[4] = 9;
  EXPECT_FALSE(decode_udp_can_datagram(datagram.data(), 16, back, has_tag, tag));
  datagram[4] = 8;
  datagram[3] = 0x00;  // now an 11-bit frame with id 0x01234567: impossible
  EXPECT_FALSE(decode_udp_can_datagram(datagram.data(), 16, back, has_tag, tag));
}

TEST(UdpCanBus, EveryInstanceSeesEveryFrameIncludingItsOwn) {
  const std::string uri = "udp://" + kTestGroup + ":" + std::to_string(unique_port(0));
  std::vector<std::unique_ptr<CanBus>> buses;
  for (int i = 0; i < 3; ++i) {
    buses.push_back(open_can_bus(uri));
  }
  EXPECT_EQ(buses[0]->name(), uri);
  can_frame frame{};
  EXPECT_FALSE(buses[0]->receive(frame, std::chrono::nanoseconds(0)));  // nothing yet

  std::vector<can_frame> sent;
  for (std::size_t i = 0; i < buses.size(); ++i) {
    sent.push_back(make_frame(joint_feedback_id(i), 4, static_cast<std::uint8_t>(16 * i)));
    ASSERT_TRUE(buses[i]->send(sent.back()));
  }
  for (std::size_t receiver = 0; receiver < buses.size(); ++receiver) {
    std::set<canid_t> seen;
    for (std::size_t n = 0; n < sent.size(); ++n) {
      ASSERT_TRUE(buses[receiver]->receive(frame, kDeliveryTimeout)) << "receiver " << receiver;
      const canid_t index = frame.can_id - kJointFeedbackBaseId;
      ASSERT_LT(index, sent.size());
      EXPECT_TRUE(same_frame(frame, sent[index]));
      seen.insert(frame.can_id);
    }
    EXPECT_EQ(seen.size(), sent.size()) << "receiver " << receiver;
    EXPECT_FALSE(buses[receiver]->receive(frame, std::chrono::nanoseconds(0)));
    EXPECT_EQ(buses[receiver]->statistics().frames_received, sent.size());
    EXPECT_EQ(buses[receiver]->statistics().frames_sent, 1U);
  }
}

TEST(UdpCanBus, CanDropItsOwnFramesAndFilterIds) {
  const std::string port = std::to_string(unique_port(1));
  auto quiet = open_can_bus("udp://" + kTestGroup + ":" + port + "?receive_own=0");
  auto filtered = open_can_bus("udp://" + kTestGroup + ":" + port + "?ids=0x020,0x021");
  auto listener = open_can_bus("udp://" + kTestGroup + ":" + port);

  const can_frame command = make_frame(joint_torque_command_id(0), kJointTorqueCommandDlc, 1);
  const can_frame feedback = make_frame(joint_feedback_id(1), 4, 2);
  ASSERT_TRUE(quiet->send(command));
  ASSERT_TRUE(filtered->send(feedback));

  can_frame frame{};
  ASSERT_TRUE(quiet->receive(frame, kDeliveryTimeout));  // only the other's frame
  EXPECT_TRUE(same_frame(frame, feedback));
  ASSERT_TRUE(filtered->receive(frame, kDeliveryTimeout));  // the command is filtered out
  EXPECT_TRUE(same_frame(frame, feedback));
  ASSERT_TRUE(listener->receive(frame, kDeliveryTimeout));
  EXPECT_TRUE(same_frame(frame, command));
  ASSERT_TRUE(listener->receive(frame, kDeliveryTimeout));
  EXPECT_TRUE(same_frame(frame, feedback));

  EXPECT_FALSE(quiet->receive(frame, std::chrono::nanoseconds(0)));
  EXPECT_FALSE(filtered->receive(frame, std::chrono::nanoseconds(0)));
  EXPECT_EQ(quiet->statistics().own_frames_dropped, 1U);
  EXPECT_EQ(filtered->statistics().filtered_frames, 1U);
}

TEST(UdpCanBus, MalformedDatagramsAreCountedAndDropped) {
  const std::uint16_t port = unique_port(2);
  auto bus = open_can_bus("udp://" + kTestGroup + ":" + std::to_string(port));

  const char garbage[10] = "not a can";
  send_raw_datagram(port, garbage, sizeof(garbage));
  std::array<std::uint8_t, kUdpCanFrameSize> too_long{};
  too_long[4] = 9;  // len 9 on classic CAN
  send_raw_datagram(port, too_long.data(), too_long.size());
  // A valid untagged 16-byte datagram from a foreign tool is a frame.
  const can_frame foreign = make_frame(0x123, 2, 0x42);
  std::array<std::uint8_t, kUdpCanTaggedFrameSize> datagram;
  encode_udp_can_datagram(foreign, 7, datagram);
  send_raw_datagram(port, datagram.data(), kUdpCanFrameSize);

  can_frame frame{};
  ASSERT_TRUE(bus->receive(frame, kDeliveryTimeout));  // skips the two malformed ones
  EXPECT_TRUE(same_frame(frame, foreign));
  EXPECT_EQ(bus->statistics().malformed_datagrams, 2U);
  EXPECT_EQ(bus->statistics().frames_received, 1U);
}

TEST(UdpCanBus, RejectsANonMulticastGroupWithAClearError) {
  try {
    open_can_bus("udp://127.0.0.1:" + std::to_string(unique_port(3)));
    FAIL() << "a unicast address must be refused";
  } catch (const CanBusError& error) {
    EXPECT_NE(std::string(error.what()).find("not an IPv4 multicast group"), std::string::npos)
        << error.what();
  }
}

}  // namespace
}  // namespace exo::can
