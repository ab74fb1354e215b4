#include "can/bus_load.hpp"

#include <stdexcept>
#include <string>

namespace exo::can {

std::uint32_t worst_case_frame_bits(std::uint8_t dlc, bool extended_id) {
  if (dlc > CAN_MAX_DLEN) {
    throw std::invalid_argument("classic CAN DLC must be 0..8, got " + std::to_string(dlc));
  }
  const std::uint32_t data_bits = 8U * dlc;
  const std::uint32_t fixed_bits = extended_id ? 67U : 47U;
  const std::uint32_t stuffed_bits = (extended_id ? 54U : 34U) + data_bits;
  return fixed_bits + data_bits + (stuffed_bits - 1U) / 4U;
}

BusLoad compute_bus_load(const std::vector<PeriodicFrame>& frames, double bitrate_bps) {
  if (!(bitrate_bps > 0.0)) {
    throw std::invalid_argument("bit rate must be positive");
  }
  BusLoad load;
  for (const PeriodicFrame& frame : frames) {
    load.bits_per_second += frame.rate_hz * worst_case_frame_bits(frame.dlc, frame.extended);
  }
  load.load_percent = 100.0 * load.bits_per_second / bitrate_bps;
  return load;
}

std::vector<PeriodicFrame> protocol_periodic_frames() {
  std::vector<PeriodicFrame> frames;
  for (const FrameSpec& spec : kFrameTable) {
    frames.push_back({spec.id, false, spec.dlc, 1000.0 / spec.cycle_time_ms});
  }
  return frames;
}

}  // namespace exo::can
