#pragma once
// The fault tests' one CAN bus listener (test_hostile_gateway, test_can_fault_process): a
// participant on a udp CAN group that only listens (every participant sees every frame, as on a
// bus) and records every frame with its arrival time (steady_clock, ns; the listener runs
// SCHED_FIFO where permitted), the protocol's
// stateless verdict (can::decode: id, DLC, CRC, ranges) and, on a right leg's command frame that
// completes a pair (the left frame with the same counter came just before it), the whole torque
// command of that cycle as the nodes see it. Then what the nodes were told after a fault: the
// first whole command with every joint disabled and torque 0, and any enabled one after it.
#include <linux/can.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "can/can_bus.hpp"
#include "can/frame_decoder.hpp"
#include "can/protocol.hpp"

namespace exo::fault_test {

struct RecordedFrame {
  std::int64_t time_ns = 0;  // std::chrono::steady_clock on arrival
  can_frame frame{};
  can::Rejection verdict = can::Rejection::kNone;  // can::decode's; kNone: `decoded` holds it
  can::DecodedFrame decoded;
  // The cycle's whole command (both legs), on the pair's second (right leg) frame only.
  std::optional<can::JointTorqueCommand> command;
};

class CanBusRecorder {
 public:
  static constexpr int kListenerPriority = 60;  // SCHED_FIFO, where permitted
  explicit CanBusRecorder(const std::string& uri);
  ~CanBusRecorder();
  CanBusRecorder(const CanBusRecorder&) = delete;
  CanBusRecorder& operator=(const CanBusRecorder&) = delete;

  void stop();
  std::vector<RecordedFrame> frames();
  // Frames can::decode rejected.
  std::size_t undecodable() const { return undecodable_; }
  // Command frames without their other leg's frame of the same cycle.
  std::size_t unpaired() const { return unpaired_; }
  // The counter of the last whole command seen and when (0: none yet).
  std::pair<std::uint8_t, std::int64_t> last_command() const {
    const std::int64_t at = last_command_ns_;
    return {last_command_counter_, at};
  }

 private:
  void record(const can_frame& frame, std::int64_t now_ns);

  std::unique_ptr<can::CanBus> bus_;
  std::atomic<bool> running_{true};
  std::atomic<std::size_t> undecodable_{0};
  std::atomic<std::size_t> unpaired_{0};
  std::optional<can::LegTorqueCommand> pending_left_;  // listener thread only
  std::atomic<std::uint8_t> last_command_counter_{0};
  std::atomic<std::int64_t> last_command_ns_{0};
  std::mutex mutex_;
  std::vector<RecordedFrame> frames_;
  std::thread thread_;  // last: started once every member exists
};

// Every joint disabled with torque 0: what the nodes must get in a safe state.
bool all_disabled(const can::JointTorqueCommand& command);

// What the whole commands on a bus did from `fault_ns` (the fault: the controller's last command,
// a node's last frame) to `end_ns`.
struct SafeStateAtTheNodes {
  std::int64_t first_safe_ns = 0;  // the first all-disabled whole command after the fault (0: none)
  std::size_t safe_commands = 0;   // all-disabled whole commands from it to end_ns
  std::size_t unsafe_after = 0;    // whole commands from it to end_ns with an enable bit or torque
  double time_to_safe_ms() const;  // first_safe_ns - fault_ns (-1: never safe)
  std::int64_t fault_ns = 0;
};
SafeStateAtTheNodes safe_state_after(const std::vector<RecordedFrame>& frames,
                                     std::int64_t fault_ns, std::int64_t end_ns);

}  // namespace exo::fault_test
