// libFuzzer target: the CAN frame decoder (the gateway's and the nodes' first contact with the
// bus). Input: 4 bytes id (little endian), 1 byte DLC, up to 8 data bytes. Properties checked
// beyond "no crash, no UB" (the build adds ASan+UBSan):
//   - the stateless decode() and FrameDecoder agree on everything but the counter rules;
//   - a frame accepted by decode() encodes back to exactly the same id, DLC and bytes, so nothing
//     the decoder accepts is lost or altered on the way to the actuators.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <variant>

#include "can/frame_decoder.hpp"
#include "can/protocol.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 5) return 0;
  can_frame frame{};
  std::uint32_t id = 0;
  std::memcpy(&id, data, 4);
  frame.can_id = id;
  frame.can_dlc = data[4];
  const std::size_t n = size - 5 < 8 ? size - 5 : 8;
  std::memcpy(frame.data, data + 5, n);

  exo::can::DecodedFrame stateless;
  const exo::can::Rejection rejection = exo::can::decode(frame, stateless);
  static exo::can::FrameDecoder decoder;  // keeps counter state across inputs, as on a bus
  exo::can::DecodedFrame tracked;
  const exo::can::Rejection tracked_rejection = decoder.decode(frame, tracked);
  const bool counter_rule = tracked_rejection == exo::can::Rejection::kRepeatedCounter ||
                            tracked_rejection == exo::can::Rejection::kStaleCounter;
  if (!counter_rule && tracked_rejection != rejection) std::abort();
  if (rejection != exo::can::Rejection::kNone) return 0;

  can_frame again{};
  const auto status =
      std::visit([&](const auto& payload) { return exo::can::encode(payload, again); }, stateless.payload);
  if (status != exo::can::EncodeStatus::kOk) std::abort();  // accepted, so it is in range
  if (again.can_id != frame.can_id || again.can_dlc != frame.can_dlc ||
      std::memcmp(again.data, frame.data, frame.can_dlc) != 0) {
    std::abort();
  }
  return 0;
}
