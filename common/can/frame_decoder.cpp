#include "can/frame_decoder.hpp"

#include <utility>

#include "can/bit_field.hpp"

namespace exo::can {
namespace {

RollingCounterTracker make_tracker(const FrameSpec& spec, std::uint8_t max_delta) {
  return spec.counter_bits == kCommandCounterBits
             ? RollingCounterTracker(kCommandCounterMaxDelta, 1U << kCommandCounterBits)
             : RollingCounterTracker(max_delta);
}

template <std::size_t... I>
std::array<RollingCounterTracker, sizeof...(I)> make_trackers(std::uint8_t max_delta,
                                                              std::index_sequence<I...>) {
  return {{make_tracker(kFrameTable[I], max_delta)...}};
}

bool signed_in_range(std::int64_t raw, std::int64_t max_abs) noexcept {
  return raw >= -max_abs && raw <= max_abs;
}

// Field checks per frame type; `word` is the payload, the header is already verified.
Rejection decode_payload(const FrameSpec& spec, std::uint64_t word, std::uint8_t counter,
                         FramePayload& payload) noexcept {
  switch (spec.type) {
    case FrameType::kJointTorqueCommand: {
      LegTorqueCommand command;
      command.leg = spec.source;
      command.counter = counter;
      for (std::size_t slot = 0; slot < kJointsPerLeg; ++slot) {
        const std::int64_t raw = extract_signed(word, static_cast<unsigned>(16 + 16 * slot), 16);
        command.enable[slot] = raw != kTorqueDisabledRaw;
        if (command.enable[slot] && !signed_in_range(raw, kMaxTorqueRaw)) {
          return Rejection::kOutOfRange;
        }
        command.torque_Nm[slot] =
            command.enable[slot] ? raw_to_torque(static_cast<std::int16_t>(raw)) : 0.0;
      }
      payload = command;
      return Rejection::kNone;
    }
    case FrameType::kJointFeedback: {
      JointFeedback feedback;
      feedback.node = spec.source;
      feedback.counter = counter;
      const auto status = static_cast<std::uint8_t>(extract_bits(word, 12, 3));
      if (status > kMaxNodeStatus) {
        return Rejection::kOutOfRange;
      }
      feedback.status = static_cast<NodeStatus>(status);
      if (extract_bits(word, 15 + kEncoderTickBits, 6) != 0) {
        return Rejection::kReservedBitsSet;
      }
      // 19 bits hold exactly 0..kMaxEncoderTicks: no range check needed.
      feedback.encoder_ticks = static_cast<std::uint32_t>(extract_bits(word, 15, kEncoderTickBits));
      payload = feedback;
      return Rejection::kNone;
    }
    case FrameType::kPlantarPressure: {
      if (extract_bits(word, 12, 4) != 0) {
        return Rejection::kReservedBitsSet;
      }
      PlantarPressure pressure;
      pressure.leg = spec.source;
      pressure.counter = counter;
      pressure.heel_counts = static_cast<std::uint16_t>(extract_bits(word, 16, 12));
      pressure.toe_counts = static_cast<std::uint16_t>(extract_bits(word, 28, 12));
      payload = pressure;
      return Rejection::kNone;
    }
    case FrameType::kImuAcceleration:
    case FrameType::kImuAngularRate: {
      if (extract_bits(word, 12, 4) != 0) {
        return Rejection::kReservedBitsSet;
      }
      const bool is_acceleration = spec.type == FrameType::kImuAcceleration;
      const std::int64_t max_raw = is_acceleration ? kMaxAccelerationRaw : kMaxAngularRateRaw;
      const double scale = is_acceleration ? kAccelerationScale_mps2 : kAngularRateScale_radps;
      std::array<double, 3> values{};
      for (std::size_t axis = 0; axis < 3; ++axis) {
        const std::int64_t raw = extract_signed(word, static_cast<unsigned>(16 + 16 * axis), 16);
        if (!signed_in_range(raw, max_raw)) {
          return Rejection::kOutOfRange;
        }
        values[axis] = static_cast<double>(raw) * scale;
      }
      if (is_acceleration) {
        payload = ImuAcceleration{values, counter};
      } else {
        payload = ImuAngularRate{values, counter};
      }
      return Rejection::kNone;
    }
    case FrameType::kNodeHeartbeat: {
      if (extract_bits(word, 15, 1) != 0) {
        return Rejection::kReservedBitsSet;
      }
      NodeHeartbeat heartbeat;
      heartbeat.node = spec.source;
      heartbeat.counter = counter;
      const auto status = static_cast<std::uint8_t>(extract_bits(word, 12, 3));
      const std::int64_t temperature = extract_signed(word, 24, 8);
      if (status > kMaxNodeStatus || temperature < kMinTemperature_degC ||
          temperature > kMaxTemperature_degC) {
        return Rejection::kOutOfRange;
      }
      heartbeat.status = static_cast<NodeStatus>(status);
      heartbeat.fault_flags = static_cast<std::uint8_t>(extract_bits(word, 16, 8));
      heartbeat.temperature_degC = static_cast<std::int8_t>(temperature);
      heartbeat.supply_voltage_V =
          static_cast<double>(extract_bits(word, 32, 8)) * kSupplyVoltageScale_V;
      payload = heartbeat;
      return Rejection::kNone;
    }
  }
  return Rejection::kUnknownId;
}

}  // namespace

const char* to_string(Rejection rejection) noexcept {
  switch (rejection) {
    case Rejection::kNone:
      return "none";
    case Rejection::kUnknownId:
      return "unknown id";
    case Rejection::kUnsupportedFormat:
      return "extended, remote or error frame";
    case Rejection::kWrongDlc:
      return "wrong DLC";
    case Rejection::kBadCrc:
      return "bad CRC";
    case Rejection::kReservedBitsSet:
      return "reserved bits set";
    case Rejection::kOutOfRange:
      return "value out of range";
    case Rejection::kRepeatedCounter:
      return "repeated rolling counter";
    case Rejection::kStaleCounter:
      return "stale rolling counter";
  }
  return "invalid rejection";
}

Rejection decode(const can_frame& frame, DecodedFrame& out) noexcept {
  if ((frame.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) != 0) {
    return Rejection::kUnsupportedFormat;
  }
  // A standard frame's id has 11 bits: bits above them set (without CAN_EFF_FLAG) make it no id
  // of this protocol, not the id of its low bits (found by fuzz_can_frame: 0x1822 was taken as
  // node 2's feedback 0x022).
  if ((frame.can_id & CAN_EFF_MASK & ~CAN_SFF_MASK) != 0) return Rejection::kUnknownId;
  const int index = frame_index(frame.can_id & CAN_SFF_MASK);
  if (index < 0) {
    return Rejection::kUnknownId;
  }
  const FrameSpec& spec = kFrameTable[static_cast<std::size_t>(index)];
  if (frame.len != spec.dlc) {
    return Rejection::kWrongDlc;
  }
  if (frame.data[0] != frame_crc(frame)) {
    return Rejection::kBadCrc;
  }
  const std::uint64_t word = load_word(frame) & bit_mask(8U * spec.dlc);
  const auto counter = static_cast<std::uint8_t>(extract_bits(word, 8, spec.counter_bits));
  const Rejection rejection = decode_payload(spec, word, counter, out.payload);
  if (rejection != Rejection::kNone) {
    return rejection;
  }
  out.type = spec.type;
  out.source = spec.source;
  out.stream = static_cast<std::size_t>(index);
  out.counter = counter;
  out.skipped = 0;
  return Rejection::kNone;
}

FrameDecoder::FrameDecoder(std::uint8_t max_counter_delta)
    : trackers_(make_trackers(max_counter_delta, std::make_index_sequence<kFrameCount>{})) {}

Rejection FrameDecoder::decode(const can_frame& frame, DecodedFrame& out) noexcept {
  Rejection rejection = exo::can::decode(frame, out);
  if (rejection == Rejection::kNone) {
    const RollingCounterTracker::Result result = trackers_[out.stream].check(out.counter);
    switch (result.verdict) {
      case CounterVerdict::kAccepted:
        out.skipped = result.skipped;
        break;
      case CounterVerdict::kRepeated:
        rejection = Rejection::kRepeatedCounter;
        break;
      case CounterVerdict::kStale:
        rejection = Rejection::kStaleCounter;
        break;
    }
  }
  if (rejection == Rejection::kNone) {
    ++accepted_;
  } else {
    ++rejections_[static_cast<std::size_t>(rejection)];
  }
  return rejection;
}

void FrameDecoder::reset_stream(canid_t id) noexcept {
  const int index = frame_index(id);
  if (index >= 0) {
    trackers_[static_cast<std::size_t>(index)].reset();
  }
}

std::uint64_t FrameDecoder::rejected_total() const noexcept {
  std::uint64_t total = 0;
  for (const std::uint64_t count : rejections_) {
    total += count;
  }
  return total;
}

}  // namespace exo::can
