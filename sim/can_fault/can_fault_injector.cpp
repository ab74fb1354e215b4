#include "can_fault/can_fault_injector.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace exo::sim {
namespace {

void check_percent(const char* name, double value) {
  if (!(value >= 0.0 && value <= 100.0)) {
    throw std::invalid_argument(std::string(name) + " must be in 0..100, got " +
                                std::to_string(value));
  }
}

constexpr std::uint64_t seconds_to_ns(double s) {
  return static_cast<std::uint64_t>(s * 1e9 + 0.5);
}

}  // namespace

void CanFaultConfig::validate() const {
  check_percent("drop_percent", drop_percent);
  check_percent("corrupt_percent", corrupt_percent);
  check_percent("wrong_dlc_percent", wrong_dlc_percent);
  check_percent("delay_percent", delay_percent);
  check_percent("reorder_percent", reorder_percent);
  check_percent("duplicate_percent", duplicate_percent);
  check_percent("stale_percent", stale_percent);
  check_percent("unknown_id_percent", unknown_id_percent);
  if (!(delay_ms >= 0.0 && delay_ms <= 10000.0)) {
    throw std::invalid_argument("delay_ms must be in 0..10000, got " + std::to_string(delay_ms));
  }
  if (delay_percent > 0.0 && delay_ms <= 0.0) {
    throw std::invalid_argument("delay_percent needs delay_ms > 0");
  }
  if (silent_node < -1 || silent_node >= static_cast<int>(can::kJointCount)) {
    throw std::invalid_argument("silent_node must be 0..3 (or -1: none), got " +
                                std::to_string(silent_node));
  }
  for (std::size_t id = 0; id < drop_ids.size(); ++id) {
    if (drop_ids.test(id) && can::frame_index(static_cast<canid_t>(id)) < 0) {
      char text[8];
      std::snprintf(text, sizeof text, "0x%03zX", id);
      throw std::invalid_argument(std::string("drop id ") + text +
                                  " is not a frame of the protocol (nothing would be dropped)");
    }
  }
  if (!(flood_fps >= 0.0 && flood_fps <= 100000.0)) {
    throw std::invalid_argument("flood_fps must be in 0..100000, got " + std::to_string(flood_fps));
  }
  if (flood_id > CAN_SFF_MASK) {
    throw std::invalid_argument("flood_id must be an 11-bit id (0..0x7FF)");
  }
  if (!(start_s >= 0.0) || !(duration_s >= 0.0)) {
    throw std::invalid_argument("start_s and duration_s must be >= 0");
  }
}

bool is_frame_of_node(canid_t id, int node) {
  if (node < 0) return false;
  const auto n = static_cast<std::size_t>(node);
  if (id == can::joint_feedback_id(n) || id == can::node_heartbeat_id(n)) return true;
  for (std::size_t leg = 0; leg < can::kLegCount; ++leg) {
    if (can::plantar_pressure_node(leg) == n && id == can::plantar_pressure_id(leg)) return true;
  }
  return false;
}

CanFaultInjector::CanFaultInjector(const CanFaultConfig& config, std::uint64_t seed)
    : config_(config), rng_(seed) {
  config_.validate();
}

bool CanFaultInjector::in_window(std::uint64_t now_ns) const {
  if (!started_) return false;
  const std::uint64_t start = first_frame_ns_ + seconds_to_ns(config_.start_s);
  if (now_ns < start) return false;
  return config_.duration_s <= 0.0 || now_ns < start + seconds_to_ns(config_.duration_s);
}

bool CanFaultInjector::hit(double percent) {
  // Drawn only for the faults configured, so one fault's pattern does not depend on the others.
  return percent > 0.0 && percent_(rng_) < percent;
}

const char* to_string(Injection injection) {
  switch (injection) {
    case Injection::kForwarded: return "forwarded";
    case Injection::kCorrupted: return "corrupted";
    case Injection::kWrongDlc: return "wrong_dlc";
    case Injection::kReordered: return "reordered";
    case Injection::kDuplicate: return "duplicate";
    case Injection::kStaleReplay: return "stale_replay";
    case Injection::kUnknownId: return "unknown_id";
    case Injection::kFlood: return "flood";
  }
  return "?";
}

void CanFaultInjector::emit(const can_frame& frame, Injection injection) {
  out_.emplace_back(frame, injection);
  ++stats_.frames_out;
}

void CanFaultInjector::remember(const can_frame& frame, int stream) {
  const auto s = static_cast<std::size_t>(stream);
  history_[s][history_count_[s] % kStaleDepth] = frame;
  ++history_count_[s];
}

void CanFaultInjector::on_frame(const can_frame& frame, std::uint64_t now_ns) {
  if (!started_) {
    started_ = true;
    first_frame_ns_ = now_ns;
    flood_next_ns_ = now_ns;
  }
  ++stats_.frames_in;
  const int stream = can::frame_index(frame.can_id & CAN_SFF_MASK);
  const bool faulted = in_window(now_ns);

  // A frame held for reordering goes out right after the next frame of its id.
  const auto release_held = [&] {
    if (stream >= 0 && reorder_held_[static_cast<std::size_t>(stream)]) {
      reorder_held_[static_cast<std::size_t>(stream)] = false;
      emit(reorder_frame_[static_cast<std::size_t>(stream)], Injection::kReordered);
    }
  };

  if (faulted) {
    if (is_frame_of_node(frame.can_id, config_.silent_node)) {
      ++stats_.silenced;
      return;
    }
    if (config_.drop_ids.test(frame.can_id & CAN_SFF_MASK)) {
      ++stats_.id_dropped;
      return;
    }
    if (hit(config_.drop_percent)) {
      ++stats_.dropped;
      return;
    }
    if (frame.len >= 1 && hit(config_.corrupt_percent)) {
      can_frame bad = frame;
      const auto bit = static_cast<unsigned>(rng_() % (8U * bad.len));
      bad.data[bit / 8] = static_cast<std::uint8_t>(bad.data[bit / 8] ^ (1U << (bit % 8)));
      ++stats_.corrupted;
      emit(bad, Injection::kCorrupted);
      release_held();
      return;
    }
    if (hit(config_.wrong_dlc_percent)) {
      can_frame bad = frame;
      bad.len = bad.len >= CAN_MAX_DLEN ? CAN_MAX_DLEN - 1 : bad.len + 1;
      for (std::size_t i = frame.len; i < CAN_MAX_DLEN; ++i) bad.data[i] = 0;
      if (bad.len >= 1) can::seal_frame(bad);
      ++stats_.wrong_dlc;
      emit(bad, Injection::kWrongDlc);
      release_held();
      return;
    }
    if (hit(config_.delay_percent)) {
      delayed_.push_back({frame, now_ns + seconds_to_ns(config_.delay_ms * 1e-3)});
      ++stats_.delayed;
      if (stream >= 0) remember(frame, stream);
      return;
    }
    if (stream >= 0 && !reorder_held_[static_cast<std::size_t>(stream)] &&
        hit(config_.reorder_percent)) {
      reorder_held_[static_cast<std::size_t>(stream)] = true;
      reorder_frame_[static_cast<std::size_t>(stream)] = frame;
      ++stats_.reordered;
      remember(frame, stream);
      return;
    }
  }
  if (!faulted && !delayed_.empty()) {
    // The window just closed: a frame behind held ones waits for them, or the end of a delay
    // would reorder what the delay kept in order.
    delayed_.push_back({frame, delayed_.back().due_ns});
    if (stream >= 0) remember(frame, stream);
    return;
  }
  emit(frame);
  release_held();
  if (faulted) {
    if (hit(config_.duplicate_percent)) {
      emit(frame, Injection::kDuplicate);
      ++stats_.duplicated;
    }
    if (stream >= 0 && history_count_[static_cast<std::size_t>(stream)] >= kStaleDepth &&
        hit(config_.stale_percent)) {
      // The slot about to be overwritten holds the frame kStaleDepth frames back.
      const auto s = static_cast<std::size_t>(stream);
      emit(history_[s][history_count_[s] % kStaleDepth], Injection::kStaleReplay);
      ++stats_.stale_injected;
    }
    if (hit(config_.unknown_id_percent)) {
      can_frame foreign = frame;
      // 0x100..0x7FF: above every protocol id (the highest is 0x063).
      foreign.can_id = 0x100 + static_cast<canid_t>(rng_() % 0x700);
      if (foreign.len >= 1) can::seal_frame(foreign);
      emit(foreign, Injection::kUnknownId);
      ++stats_.unknown_id_injected;
    }
  }
  if (stream >= 0) remember(frame, stream);
}

void CanFaultInjector::poll(std::uint64_t now_ns) {
  if (config_.flood_fps <= 0.0 || !started_) return;
  const auto period_ns = static_cast<std::uint64_t>(1e9 / config_.flood_fps);
  if (!in_window(now_ns)) {
    flood_next_ns_ = now_ns;
    return;
  }
  std::size_t burst = 0;
  while (flood_next_ns_ <= now_ns && burst < 1000) {
    can_frame flood{};
    flood.can_id = config_.flood_id;
    flood.len = CAN_MAX_DLEN;
    const std::uint64_t bits = rng_();
    for (std::size_t i = 0; i < CAN_MAX_DLEN; ++i) {
      flood.data[i] = static_cast<std::uint8_t>(bits >> (8 * i));
    }
    emit(flood, Injection::kFlood);
    ++stats_.flood_injected;
    flood_next_ns_ += period_ns;
    ++burst;
  }
  if (flood_next_ns_ <= now_ns) flood_next_ns_ = now_ns + period_ns;  // fell behind: no catch-up
}

bool CanFaultInjector::take_due(can_frame& out, std::uint64_t now_ns, Injection* injection) {
  if (!delayed_.empty() && delayed_.front().due_ns <= now_ns) {
    out = delayed_.front().frame;
    delayed_.pop_front();
    ++stats_.frames_out;
    if (injection != nullptr) *injection = Injection::kForwarded;
    return true;
  }
  if (out_.empty()) return false;
  out = out_.front().first;
  if (injection != nullptr) *injection = out_.front().second;
  out_.pop_front();
  return true;
}

std::uint64_t CanFaultInjector::next_due_ns() const {
  std::uint64_t due = 0;
  if (!delayed_.empty()) due = delayed_.front().due_ns;
  if (config_.flood_fps > 0.0 && started_ && (due == 0 || flood_next_ns_ < due)) {
    due = flood_next_ns_;
  }
  return due;
}

}  // namespace exo::sim
