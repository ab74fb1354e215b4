#pragma once
// One direction of exo-can-fault: the frames one CAN bus segment puts out, with faults injected,
// for the other segment. Pure logic (no socket, no clock): the shell passes the time of every
// event and sends what take_due() hands it.
//
// Each received frame draws its fate from a seeded RNG (std::mt19937_64), in this order, the
// first that hits wins (a test configures one fault at a time):
//   silent node   every frame of that node (feedback, heartbeat, its plantar frame) is dropped
//   dropped id    every frame of a chosen protocol id is dropped (one source stops: a foot's
//                 plantar frame, the IMU, one node's heartbeat, a leg's commands)
//   drop          the frame is lost
//   corrupt       one bit of the payload flipped, CRC left as it was (-> bad CRC at the receiver)
//   wrong DLC     one byte more (or, at 8, one less), resealed (-> wrong DLC)
//   delay         held delay_ms, then sent; frames not delayed overtake it (after the window,
//                 frames queue behind the held ones: no reordering when it closes)
//   reorder       held until the next frame of the same id, which goes out first (-> stale)
//   duplicate     sent twice (-> repeated counter)
// and, in addition to the frame itself (which is forwarded):
//   stale         a copy of the frame of the same id 8 frames ago is sent after it (-> stale)
//   unknown id    a sealed copy under an id outside the protocol is sent after it (-> unknown id)
// Independent of the traffic: a flood of flood_fps frames per second under flood_id (DLC 8,
// random payload). Faults act only inside the window [start, start + duration) counted from the
// first frame (duration 0: until the end), so the loop can start and recover around it.
// Arbitration is not modelled: a flood adds frames, it does not starve the others as a babbling
// node at a high-priority id would on a real bus (that looks like silent nodes: their own test).
#include <linux/can.h>

#include <array>
#include <bitset>
#include <cstdint>
#include <deque>
#include <random>
#include <utility>

#include "can/protocol.hpp"

namespace exo::sim {

struct CanFaultConfig {
  double drop_percent = 0.0;
  double corrupt_percent = 0.0;
  double wrong_dlc_percent = 0.0;
  double delay_percent = 0.0;
  double delay_ms = 0.0;
  double reorder_percent = 0.0;
  double duplicate_percent = 0.0;
  double stale_percent = 0.0;
  double unknown_id_percent = 0.0;
  int silent_node = -1;  // 0..3, -1: none
  // Protocol ids whose every frame is dropped (can::frame_index(id) >= 0; validate() refuses any
  // other id: nothing would be dropped).
  std::bitset<CAN_SFF_MASK + 1> drop_ids;
  double flood_fps = 0.0;
  canid_t flood_id = 0x000;  // the highest priority, not a protocol id
  double start_s = 0.0;      // fault window start, from the first frame
  double duration_s = 0.0;   // 0: until the end

  // Throws std::invalid_argument naming the bad value.
  void validate() const;
};

// What became of a frame handed to the shell (kForwarded: passed as received, or delayed).
enum class Injection : std::uint8_t {
  kForwarded, kCorrupted, kWrongDlc, kReordered, kDuplicate, kStaleReplay, kUnknownId, kFlood,
};
const char* to_string(Injection injection);

struct CanFaultStatistics {
  std::uint64_t frames_in = 0;
  std::uint64_t frames_out = 0;  // everything handed to the shell, injected frames included
  std::uint64_t dropped = 0;
  std::uint64_t silenced = 0;  // dropped as the silent node's
  std::uint64_t id_dropped = 0;  // dropped as a frame of drop_ids
  std::uint64_t corrupted = 0;
  std::uint64_t wrong_dlc = 0;
  std::uint64_t delayed = 0;
  std::uint64_t reordered = 0;
  std::uint64_t duplicated = 0;
  std::uint64_t stale_injected = 0;
  std::uint64_t unknown_id_injected = 0;
  std::uint64_t flood_injected = 0;
};

class CanFaultInjector {
 public:
  // Throws std::invalid_argument for a bad configuration.
  CanFaultInjector(const CanFaultConfig& config, std::uint64_t seed);

  void on_frame(const can_frame& frame, std::uint64_t now_ns);
  // Flood frames due by now.
  void poll(std::uint64_t now_ns);
  // The next frame to send by `now_ns`, in order, and what the injector did to it; false when
  // none is due.
  bool take_due(can_frame& out, std::uint64_t now_ns, Injection* injection = nullptr);
  // When the next held or flood frame falls due (0: nothing pending).
  std::uint64_t next_due_ns() const;

  const CanFaultStatistics& statistics() const { return stats_; }
  const CanFaultConfig& config() const { return config_; }

 private:
  bool in_window(std::uint64_t now_ns) const;
  bool hit(double percent);
  void emit(const can_frame& frame, Injection injection = Injection::kForwarded);
  void remember(const can_frame& frame, int stream);

  struct Held {
    can_frame frame;
    std::uint64_t due_ns;
  };

  CanFaultConfig config_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> percent_{0.0, 100.0};
  bool started_ = false;
  std::uint64_t first_frame_ns_ = 0;
  std::deque<std::pair<can_frame, Injection>> out_;
  std::deque<Held> delayed_;  // constant delay: due times in order
  std::array<bool, can::kFrameCount> reorder_held_{};
  std::array<can_frame, can::kFrameCount> reorder_frame_{};  // sent as kReordered
  // The last kStaleDepth frames of each protocol id (a ring), for stale replays.
  static constexpr std::size_t kStaleDepth = 8;
  std::array<std::array<can_frame, kStaleDepth>, can::kFrameCount> history_{};
  std::array<std::uint64_t, can::kFrameCount> history_count_{};
  std::uint64_t flood_next_ns_ = 0;
  CanFaultStatistics stats_;
};

// Whether `id` is a frame node `node` sends (feedback, heartbeat, the plantar frame of its leg).
bool is_frame_of_node(canid_t id, int node);

}  // namespace exo::sim
