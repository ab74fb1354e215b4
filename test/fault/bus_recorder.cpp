#include "bus_recorder.hpp"

#include <chrono>
#include <variant>

#include "rt/realtime.hpp"

namespace exo::fault_test {

CanBusRecorder::CanBusRecorder(const std::string& uri) : bus_(can::open_can_bus(uri)) {
  thread_ = std::thread([this] {
    // Arrival times are the fault tests' measure: where permitted the listener runs SCHED_FIFO,
    // below the gateway (70) and the nodes (80), so a loaded machine's SCHED_OTHER work does not
    // delay its timestamps (elsewhere it runs as before, SCHED_OTHER).
    (void)rt::set_thread_fifo(kListenerPriority);
    can_frame frame{};
    while (running_) {
      if (!bus_->receive(frame, std::chrono::milliseconds(2))) continue;
      record(frame, std::chrono::steady_clock::now().time_since_epoch().count());
    }
  });
}

CanBusRecorder::~CanBusRecorder() { stop(); }

void CanBusRecorder::stop() {
  running_ = false;
  if (thread_.joinable()) thread_.join();
}

std::vector<RecordedFrame> CanBusRecorder::frames() {
  std::lock_guard<std::mutex> lock(mutex_);
  return frames_;
}

void CanBusRecorder::record(const can_frame& frame, std::int64_t now_ns) {
  RecordedFrame f;
  f.time_ns = now_ns;
  f.frame = frame;
  f.verdict = can::decode(frame, f.decoded);
  if (f.verdict != can::Rejection::kNone) {
    ++undecodable_;
  } else if (const auto* leg = std::get_if<can::LegTorqueCommand>(&f.decoded.payload)) {
    // The gateway sends both legs' frames of a cycle, left then right, or neither.
    if (leg->leg == 0) {
      unpaired_ += pending_left_.has_value();
      pending_left_ = *leg;
    } else if (pending_left_ && pending_left_->counter == leg->counter) {
      can::JointTorqueCommand whole;
      whole.counter = leg->counter;
      for (std::size_t i = 0; i < can::kJointsPerLeg; ++i) {
        whole.torque_Nm[i] = pending_left_->torque_Nm[i];
        whole.enable[i] = pending_left_->enable[i];
        whole.torque_Nm[can::kJointsPerLeg + i] = leg->torque_Nm[i];
        whole.enable[can::kJointsPerLeg + i] = leg->enable[i];
      }
      f.command = whole;
      pending_left_.reset();
      last_command_counter_ = leg->counter;
      last_command_ns_ = f.time_ns;
    } else {
      unpaired_ += 1 + pending_left_.has_value();
      pending_left_.reset();
    }
  }
  std::lock_guard<std::mutex> lock(mutex_);
  frames_.push_back(f);
}

bool all_disabled(const can::JointTorqueCommand& command) {
  for (std::size_t j = 0; j < can::kJointCount; ++j) {
    if (command.enable[j] || command.torque_Nm[j] != 0.0) return false;
  }
  return true;
}

double SafeStateAtTheNodes::time_to_safe_ms() const {
  return first_safe_ns == 0 ? -1.0 : static_cast<double>(first_safe_ns - fault_ns) * 1e-6;
}

SafeStateAtTheNodes safe_state_after(const std::vector<RecordedFrame>& frames,
                                     std::int64_t fault_ns, std::int64_t end_ns) {
  SafeStateAtTheNodes state;
  state.fault_ns = fault_ns;
  for (const RecordedFrame& f : frames) {
    if (!f.command || f.time_ns <= fault_ns || f.time_ns >= end_ns) continue;
    const bool safe = all_disabled(*f.command);
    if (state.first_safe_ns == 0) {
      if (safe) state.first_safe_ns = f.time_ns;
      else continue;
    }
    ++(safe ? state.safe_commands : state.unsafe_after);
  }
  return state;
}

}  // namespace exo::fault_test
