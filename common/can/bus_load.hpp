#pragma once

#include <cstdint>
#include <vector>

#include "can/protocol.hpp"

namespace exo::can {

// Worst-case length of a classic CAN data frame on the wire, in bit times, including the
// interframe space (3 bits), with the maximum number of stuff bits. For 11-bit ids the frame has
// 47 fixed bits + 8n data bits; of those, 34 + 8n (SOF through CRC) are subject to stuffing and a
// stuff bit can follow at worst every 4th bit after the first 5 (bit pattern 11111 0000 1111 ...),
// giving floor((34 + 8n - 1) / 4) stuff bits. For 29-bit ids: 67 + 8n fixed, 54 + 8n stuffed.
std::uint32_t worst_case_frame_bits(std::uint8_t dlc, bool extended_id = false);

struct PeriodicFrame {
  canid_t id = 0;
  bool extended = false;
  std::uint8_t dlc = 0;
  double rate_hz = 0.0;
};

struct BusLoad {
  double bits_per_second = 0.0;
  double load_percent = 0.0;  // of the bit rate
};

BusLoad compute_bus_load(const std::vector<PeriodicFrame>& frames, double bitrate_bps);

// The same from the codec's frame table (what the gateway actually schedules).
std::vector<PeriodicFrame> protocol_periodic_frames();

}  // namespace exo::can
