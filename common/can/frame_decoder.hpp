#pragma once

#include <linux/can.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <variant>

#include "can/protocol.hpp"
#include "can/rolling_counter.hpp"

namespace exo::can {

// Why a received frame was not accepted. Checked in this order.
enum class Rejection : std::uint8_t {
  kNone = 0,
  kUnknownId,          // not an id of this protocol
  kUnsupportedFormat,  // extended id, remote or error frame (the protocol uses none)
  kWrongDlc,           // length differs from the protocol's DLC for this id
  kBadCrc,             // CRC-8 over id and payload does not match byte 0
  kReservedBitsSet,    // a reserved bit is not zero
  kOutOfRange,         // a field holds a value outside its valid range
  kRepeatedCounter,    // rolling counter equal to the last accepted one
  kStaleCounter,       // rolling counter behind the last accepted one
};
constexpr std::size_t kRejectionCount = 9;

const char* to_string(Rejection rejection) noexcept;

using FramePayload = std::variant<LegTorqueCommand, JointFeedback, PlantarPressure, ImuAcceleration,
                                  ImuAngularRate, NodeHeartbeat>;

struct DecodedFrame {
  FrameType type = FrameType::kJointTorqueCommand;
  std::uint8_t source = 0;  // node or leg index (see FrameSpec)
  std::size_t stream = 0;   // index in kFrameTable
  std::uint8_t counter = 0;
  std::uint8_t skipped = 0;  // frames of this stream lost before this one (FrameDecoder only)
  FramePayload payload;
};

// Stateless decode: id, format, DLC, CRC, reserved bits and ranges; no counter tracking.
// On kNone `out` holds the frame; otherwise `out` is unspecified. No allocation, no throw.
[[nodiscard]] Rejection decode(const can_frame& frame, DecodedFrame& out) noexcept;

// The receiving side's validator: decode() plus a rolling counter tracker per stream, and
// counters of accepted and rejected frames by reason. One instance per receiver (the gateway
// for node frames, each node for command frames). Allocation-free after construction.
class FrameDecoder {
 public:
  // max_counter_delta: of the 4-bit streams; the command streams (8-bit counter) take
  // kCommandCounterMaxDelta.
  explicit FrameDecoder(std::uint8_t max_counter_delta = 7);

  [[nodiscard]] Rejection decode(const can_frame& frame, DecodedFrame& out) noexcept;

  // Forget the counter reference of a stream (e.g. after the watchdog declared its node lost).
  void reset_stream(canid_t id) noexcept;

  std::uint64_t accepted() const noexcept { return accepted_; }
  std::uint64_t rejected(Rejection reason) const noexcept {
    return rejections_[static_cast<std::size_t>(reason)];
  }
  std::uint64_t rejected_total() const noexcept;
  const RollingCounterTracker& counter_tracker(std::size_t stream) const {
    return trackers_.at(stream);
  }

 private:
  std::array<RollingCounterTracker, kFrameCount> trackers_;
  std::array<std::uint64_t, kRejectionCount> rejections_{};
  std::uint64_t accepted_ = 0;
};

}  // namespace exo::can
